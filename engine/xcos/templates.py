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
    for name in sorted(os.listdir(folder)):
        if not name.endswith(".xcos"):
            continue
        root = ET.parse(os.path.join(folder, name)).getroot()
        cells = list(root.find("mxGraphModel").find("root"))
        for i, el in enumerate(cells):
            gui = el.get("interfaceFunctionName")
            if gui is None or gui in seen or el.get("parent") != "0:2:0":
                continue
            seen.add(gui)
            t = ET.SubElement(out, "Template", gui=gui)
            t.append(copy.deepcopy(el))
            for p in cells[i + 1:]:
                if p.tag in PORTS and p.get("parent") == el.get("id"):
                    t.append(copy.deepcopy(p))
                elif p.get("interfaceFunctionName") is not None or p.tag.endswith("Link"):
                    break
    return out


def load() -> dict[str, ET.Element]:
    """gui -> its <Template> (a block element followed by its port elements)."""
    root = ET.parse(TEMPLATES).getroot()
    return {t.get("gui"): t for t in root}


if __name__ == "__main__":
    tree = ET.ElementTree(build(sys.argv[1]))
    ET.indent(tree)
    tree.write(TEMPLATES, encoding="utf-8", xml_declaration=True)
    print(f"wrote {TEMPLATES}: {len(tree.getroot())} templates")
