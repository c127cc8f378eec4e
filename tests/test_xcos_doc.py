"""docs/xcos.md's block mapping table is the code's (regenerate it with
`python -m blocksim.engine.xcos.doc --write docs/xcos.md`)."""
from pathlib import Path

from blocksim.engine.xcos.doc import replaced

DOC = Path(__file__).resolve().parents[1] / "docs" / "xcos.md"


def test_the_mapping_table_in_docs_is_current():
    text = DOC.read_text(encoding="utf-8")
    assert replaced(text) == text, "run: python -m blocksim.engine.xcos.doc --write docs/xcos.md"
