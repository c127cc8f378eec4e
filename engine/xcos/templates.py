"""Templates of Xcos blocks for the export (``templates.xml``): one element per interface
function as Scilab 6.1.1's Xcos wrote it (its simulation function, block type, model fields),
with its ports, taken from the generated files of tests/xcos_files.

``python -m blocksim.engine.xcos.templates tests/xcos_files`` rebuilds ``templates.xml``. The
export copies a template, gives it fresh ids, and sets its dialog values (``exprs``);
``scicos_simulate`` re-evaluates every block's model from its ``exprs`` (``do_eval``), so the
other fields only need to be those of a valid block of that kind.
"""
from __future__ import annotations

import copy
import os
import sys
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
TEMPLATES = os.path.join(HERE, "templates.xml")
PORTS = ("ExplicitInputPort", "ExplicitOutputPort", "ControlPort", "CommandPort")


def build(folder: str) -> ET.Element:
    out = ET.Element("XcosTemplates")
    seen = set()
    docs = [ET.parse(os.path.join(folder, name)).getroot()
            for name in sorted(os.listdir(folder)) if name.endswith(".xcos")]
    for doc in docs:                     # the top levels first, then inside superblocks
        _collect(out, list(doc.find("mxGraphModel").find("root")), seen, top=True)
    for doc in docs:                     # (IN_f, OUT_f, CLKINV_f, CLKOUTV_f live only there)
        for d in doc.iter("SuperBlockDiagram"):
            _collect(out, list(d.find("mxGraphModel").find("root")), seen, top=False)
    return out


def _collect(out, cells, seen, top):
    if True:
        for i, el in enumerate(cells):
            gui = el.get("interfaceFunctionName")
            if gui is None or gui in seen or (top and el.get("parent") != "0:2:0"):
                continue
            seen.add(gui)
            t = ET.SubElement(out, "Template", gui=gui)
            t.append(copy.deepcopy(el))
            for p in cells[i + 1:]:
                if p.tag in PORTS and p.get("parent") == el.get("id"):
                    t.append(copy.deepcopy(p))
                elif p.get("interfaceFunctionName") is not None or p.tag.endswith("Link"):
                    break


def load() -> dict[str, ET.Element]:
    """gui -> its <Template> (a block element followed by its port elements)."""
    root = ET.parse(TEMPLATES).getroot()
    return {t.get("gui"): t for t in root}


if __name__ == "__main__":
    tree = ET.ElementTree(build(sys.argv[1]))
    ET.indent(tree)
    tree.write(TEMPLATES, encoding="utf-8", xml_declaration=True)
    print(f"wrote {TEMPLATES}: {len(tree.getroot())} templates")
