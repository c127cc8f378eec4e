"""Reading an Xcos 6.1 file (``.xcos``: XML; ``.zcos``: a zip of XML and a Java dictionary)
into a plain description: blocks with their interface function, parameters and ports, and
links between ports. Nothing here knows what a block means (``engine/xcos/mapping.py`` does).

A file is untrusted input. The XML is parsed by defusedxml's parser (the standard library's
expat, set to refuse any document type declaration, entity declaration or external reference:
no "billion laughs", no external entity), at most MAX_XML_DEPTH elements deep; the zip is read member by member with a cap on every member's
uncompressed size and on the ratio to its compressed size (a "zip bomb" stops at the cap, whatever
its header claims); the Java dictionary is read by :mod:`engine.xcos.javaser`, which loads no
class. Past any limit the reader stops with :class:`XcosError`, one line naming the file.
"""
from __future__ import annotations

import os
import re
import xml.etree.ElementTree as ET
import zipfile
import zlib
from dataclasses import dataclass, field

import numpy as np
from defusedxml import DTDForbidden, EntitiesForbidden, ExternalReferenceForbidden
from defusedxml.ElementTree import DefusedXMLParser

from blocksim.engine.xcos.javaser import JavaStreamError, read_stream, scilab_value

MAX_FILE_BYTES = 64 * 1024 * 1024          # an .xcos file, or a .zcos archive
MAX_MEMBER_BYTES = 256 * 1024 * 1024       # one member of a .zcos, uncompressed
MAX_RATIO = 200                            # uncompressed / compressed size of a member
MAX_BLOCKS = 100_000                       # blocks in a file, all levels
MAX_NESTING = 32                           # superblocks inside superblocks
MAX_XML_DEPTH = 1000                       # XML elements inside elements


class XcosError(Exception):
    """A file that cannot be read as an Xcos diagram (the message names the file)."""


@dataclass
class XPort:
    id: str
    kind: str               # "in", "out", "evin", "evout"
    ordering: int
    initial: float | None   # CommandPort: the initial firing time (-1: none)
    implicit: bool = False  # an Implicit (Modelica) port
    size: int | None = None  # dataLines: rows (negative: a size variable shared by ports)


@dataclass
class XBlock:
    id: str
    gui: str
    sim: str
    exprs: list | None      # list of str (column), or None when exprs is not a string matrix
    values: dict            # rpar, ipar, opar, state, dState, ... as Scilab values
    label: str
    style: str
    ports: list = field(default_factory=list)
    child: "XDiagram | None" = None

    def port_list(self, kind: str) -> list:
        return sorted((p for p in self.ports if p.kind == kind), key=lambda p: p.ordering)

    def real(self, key: str) -> np.ndarray:
        """A double parameter as a flat array (column-major, as Scilab stores it)."""
        v = self.values.get(key)
        if v is None or v[0] != "double":
            return np.zeros(0)
        return np.asarray(v[1], dtype=float).flatten(order="F")

    def ints(self, key: str) -> np.ndarray:
        v = self.values.get(key)
        if v is None or v[0] not in ("int", "double"):
            return np.zeros(0, dtype=np.int64)
        return np.asarray(v[1]).flatten(order="F").astype(np.int64)


@dataclass
class XLink:
    kind: str               # "data" or "event"
    source: str             # port id
    target: str             # port id


@dataclass
class XDiagram:
    title: str
    context: list           # lines of Scilab
    props: dict             # finalIntegrationTime, tolerances, solver (XcosDiagram attributes)
    blocks: list
    links: list
    notes: list = field(default_factory=list)


_PORT_KINDS = {"ExplicitInputPort": "in", "ImplicitInputPort": "in",
               "ExplicitOutputPort": "out", "ImplicitOutputPort": "out",
               "ControlPort": "evin", "CommandPort": "evout"}
_LINK_KINDS = {"ExplicitLink": "data", "ImplicitLink": "data", "CommandControlLink": "event"}


def read(path: str) -> XDiagram:
    """Read ``path`` (``.xcos`` or ``.zcos``)."""
    ext = os.path.splitext(path)[1].lower()
    try:
        size = os.path.getsize(path)
    except OSError as exc:
        raise XcosError(f"{path}: cannot read the file: {exc.strerror}") from None
    if size > MAX_FILE_BYTES:
        raise XcosError(f"{path}: the file has {size} bytes; blocksim reads Xcos files of at "
                        f"most {MAX_FILE_BYTES} bytes")
    try:
        if ext == ".zcos":
            xml_bytes, dictionary = _read_zcos(path)
        else:
            with open(path, "rb") as fh:
                xml_bytes, dictionary = fh.read(), None
    except OSError as exc:
        raise XcosError(f"{path}: cannot read the file: {exc.strerror}") from None
    root = _parse_xml(path, xml_bytes)
    if root.tag != "XcosDiagram":
        raise XcosError(f"{path}: not an Xcos diagram (the document is <{root.tag}>, "
                        "expected <XcosDiagram>)")
    return _Builder(path, dictionary).diagram(root, 0)


def _read_member(z: zipfile.ZipFile, info: zipfile.ZipInfo, path: str) -> bytes:
    cap = min(MAX_MEMBER_BYTES, max(1, info.compress_size) * MAX_RATIO + 65536)
    out = bytearray()
    with z.open(info) as fh:
        while True:
            chunk = fh.read(1 << 20)
            if not chunk:
                break
            out += chunk
            if len(out) > cap:
                raise XcosError(f"{path}: member '{info.filename}' expands past {cap} bytes "
                                f"(compressed {info.compress_size}): refused as a zip bomb")
    return bytes(out)


def _read_zcos(path: str):
    try:
        with zipfile.ZipFile(path) as z:
            infos = {i.filename: i for i in z.infolist()}
            if "content.xml" not in infos:
                raise XcosError(f"{path}: not an Xcos .zcos archive (no content.xml)")
            content = _read_member(z, infos["content.xml"], path)
            d = infos.get("dictionary/dictionary.ser")
            ser = _read_member(z, d, path) if d is not None else None
    except zipfile.BadZipFile as exc:
        raise XcosError(f"{path}: not a valid .zcos (zip) file: {exc}") from None
    except (RuntimeError, NotImplementedError, EOFError, zlib.error, ValueError) as exc:
        # encrypted, an unknown compression, corrupt deflate data, a bad header
        raise XcosError(f"{path}: cannot read the archive: {exc}") from None
    dictionary = None
    if ser is not None:
        try:
            v = scilab_value(read_stream(ser))
        except JavaStreamError as exc:
            raise XcosError(f"{path}: dictionary/dictionary.ser: {exc}") from None
        if v[0] != "list":
            raise XcosError(f"{path}: dictionary/dictionary.ser is not a Scilab list")
        dictionary = v[1]
    return content, dictionary


class _DepthLimited(ET.TreeBuilder):
    """A tree builder that stops past MAX_XML_DEPTH nested elements."""

    def __init__(self):
        super().__init__()
        self.depth = 0

    def start(self, tag, attrs):
        self.depth += 1
        if self.depth > MAX_XML_DEPTH:
            raise _TooDeep()
        return super().start(tag, attrs)

    def end(self, tag):
        self.depth -= 1
        return super().end(tag)


class _TooDeep(Exception):
    pass


def _parse_xml(path: str, data: bytes) -> ET.Element:
    """The document, parsed by defusedxml (expat refusing any document type declaration,
    entity declaration or external reference), at most MAX_XML_DEPTH elements deep."""
    try:
        data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise XcosError(f"{path}: not UTF-8 XML (byte 0x{data[exc.start]:02x} at "
                        f"position {exc.start})") from None
    parser = DefusedXMLParser(target=_DepthLimited(), forbid_dtd=True, forbid_entities=True,
                              forbid_external=True)
    try:
        parser.feed(data)
        return parser.close()
    except (DTDForbidden, EntitiesForbidden, ExternalReferenceForbidden):
        raise XcosError(f"{path}: the XML declares a document type or entities; Xcos never "
                        "writes one, and blocksim refuses them (entity expansion)") from None
    except _TooDeep:
        raise XcosError(f"{path}: the XML nests elements more than {MAX_XML_DEPTH} deep; "
                        "blocksim reads at most that many") from None
    except ET.ParseError as exc:
        raise XcosError(f"{path}: XML syntax error: {exc}") from None


class _Builder:
    def __init__(self, path, dictionary):
        self.path = path
        self.dictionary = dictionary
        self.n_blocks = 0

    def fail(self, msg):
        raise XcosError(f"{self.path}: {msg}")

    # -- values ------------------------------------------------------------------------------
    def value(self, el: ET.Element):
        if el.get("binary") == "true":
            if self.dictionary is None:
                self.fail(f"<{el.tag} as='{el.get('as')}'> refers to a dictionary the file lacks")
            try:
                pos = int(el.get("position", ""))
            except ValueError:
                self.fail(f"<{el.tag}> has a bad dictionary position")
            if not 0 <= pos < len(self.dictionary):
                self.fail(f"dictionary position {pos} out of range")
            return self.dictionary[pos]
        tag = el.tag
        if tag == "Array":
            cls = el.get("scilabClass", "")
            if cls == "String[]":
                return ("string", np.array([[a.get("value", "")] for a in el if a.tag == "add"],
                                           dtype=object).reshape(-1, 1))
            return ("list", [self.value(c) for c in el if c.tag != "add"])
        if tag in ("ScilabDouble", "ScilabString", "ScilabInteger", "ScilabBoolean"):
            h, w = self._dims(el)
            kind = {"ScilabDouble": float, "ScilabString": object,
                    "ScilabInteger": np.int64, "ScilabBoolean": bool}[tag]
            m = np.zeros((h, w), dtype=kind) if kind is not object else np.full((h, w), "",
                                                                                  dtype=object)
            for d in el:
                if d.tag != "data":
                    continue
                try:
                    i, j = int(d.get("line", "")), int(d.get("column", ""))
                except ValueError:
                    self.fail(f"<{tag}> has a <data> without line/column")
                if not (0 <= i < h and 0 <= j < w):
                    self.fail(f"<{tag}> element ({i}, {j}) outside its {h}x{w} size")
                try:
                    if tag == "ScilabDouble":
                        m[i, j] = float(d.get("realPart", "0"))
                    elif tag == "ScilabString":
                        m[i, j] = d.get("value", "")
                    elif tag == "ScilabInteger":
                        m[i, j] = int(d.get("value", "0"))
                    else:
                        m[i, j] = d.get("value", "false") == "true"
                except ValueError:
                    self.fail(f"<{tag}> element ({i}, {j}) is not a number")
            kind_name = {"ScilabDouble": "double", "ScilabString": "string",
                         "ScilabInteger": "int", "ScilabBoolean": "bool"}[tag]
            return (kind_name, m)
        if tag in ("ScilabList", "ScilabTList", "ScilabMList"):
            return ("list" if tag == "ScilabList" else "tlist", [self.value(c) for c in el])
        return ("other", None)

    def _dims(self, el):
        try:
            h, w = int(el.get("height", "0")), int(el.get("width", "0"))
        except ValueError:
            self.fail(f"<{el.tag}> has a bad height/width")
        if h < 0 or w < 0 or h * w > 10_000_000:
            self.fail(f"<{el.tag}> has an impossible size {h}x{w}")
        return h, w

    # -- structure ---------------------------------------------------------------------------
    def diagram(self, el: ET.Element, depth: int) -> XDiagram:
        if depth > MAX_NESTING:
            self.fail(f"superblocks nested deeper than {MAX_NESTING}")
        context = []
        model = None
        for c in el:
            if c.get("as") == "context":
                context = _context_lines(self.value(c))
            elif c.tag == "mxGraphModel":
                model = c
        if model is None:
            self.fail("a diagram without an <mxGraphModel>")
        root = model.find("root")
        if root is None:
            self.fail("a diagram without a <root>")
        blocks, links, by_id, dropped = [], [], {}, []
        ports: dict[str, ET.Element] = {}
        for c in root:
            if _is_block(c):
                self.count_block()
                b = self.block(c, depth)
                blocks.append(b)
                by_id[b.id] = b
            elif c.tag in _PORT_KINDS:
                ports.setdefault(c.get("id"), c)
            elif c.tag in _LINK_KINDS:
                # the ends: attributes (Xcos 6), or the port elements inside the link (5.x)
                src, dst = c.get("source"), c.get("target")
                for end in c:
                    if end.tag in _PORT_KINDS and end.get("as") in ("source", "target"):
                        ports.setdefault(end.get("id"), end)
                        if end.get("as") == "source" and src is None:
                            src = end.get("id")
                        elif end.get("as") == "target" and dst is None:
                            dst = end.get("id")
                if src is None or dst is None:
                    # Xcos writes a link it could not attach ("<!--Invalid source-->") and
                    # drops it when it loads the file
                    dropped.append(c.get("id") or "?")
                    continue
                links.append(XLink(_LINK_KINDS[c.tag], src, dst))
        seen: dict[tuple, int] = {}
        for p in ports.values():
            b = by_id.get(p.get("parent"))
            if b is None:
                continue            # a port of no block at this level: links to it are reported
            kind = _PORT_KINDS[p.tag]
            try:
                order = int(p.get("ordering", "0"))
            except ValueError:
                self.fail(f"port {p.get('id')} has a bad ordering")
            seen[(b.id, kind)] = seen.get((b.id, kind), 0) + 1
            if order <= 0:
                order = seen[(b.id, kind)]          # no ordering: the document's order
            init = p.get("initialState")
            try:
                init = float(init) if init is not None else None
            except ValueError:
                init = None
            try:
                size = int(float(p.get("dataLines"))) if p.get("dataLines") else None
            except ValueError:
                size = None
            b.ports.append(XPort(p.get("id"), kind, order, init, p.tag.startswith("Implicit"),
                                 size))
        for b in blocks:
            if b.gui == "SPLIT_f" and any(p.implicit for p in b.ports):
                b.gui = "IMPSPLIT_f"
            elif b.gui == "SPLIT_f" and any(p.kind.startswith("ev") for p in b.ports):
                b.gui = "CLKSPLIT_f"
        props = {k: v for k, v in el.attrib.items()}
        notes = [f"link {d} has no source or no target (Xcos drops it too): ignored"
                 for d in dropped]
        return XDiagram(el.get("title", ""), context, props, blocks, links, notes)

    def count_block(self):
        self.n_blocks += 1
        if self.n_blocks > MAX_BLOCKS:
            self.fail(f"more than {MAX_BLOCKS} blocks")

    def block(self, el: ET.Element, depth: int) -> XBlock:
        values, child = {}, None
        for c in el:
            key = c.get("as")
            if c.tag == "SuperBlockDiagram":
                child = self.diagram(c, depth + 1)
            elif key and c.tag not in ("mxGeometry", "mxCell"):
                values[key] = self.value(c)
        rpar = values.get("realParameters")
        if child is None and _is_scs_diagram(rpar):
            # format 1.0: a csuper block (CLOCK_c, ...) keeps its diagram in its rpar
            child = _ScsReader(self).diagram(rpar, depth + 1)
        exprs = values.get("exprs")
        ex = None
        if exprs is not None and exprs[0] == "string":
            ex = [str(s) for s in np.asarray(exprs[1]).flatten(order="F")]
        return XBlock(el.get("id", ""), _gui_of(el), el.get("simulationFunctionName", ""), ex,
                      values, el.get("value", "") or "", el.get("style", "") or "", [], child)


#: the interface function of a block element that does not name one (format 1.0)
_TAG_GUI = {"SuperBlock": "SUPER_f", "ExplicitInBlock": "IN_f", "ExplicitOutBlock": "OUT_f",
            "EventInBlock": "CLKINV_f", "EventOutBlock": "CLKOUTV_f",
            "ImplicitInBlock": "INIMPL_f", "ImplicitOutBlock": "OUTIMPL_f",
            "TextBlock": "TEXT_f", "SplitBlock": "SPLIT_f", "GroundBlock": "Ground",
            "VoltageSensorBlock": "VoltageSensor", "AfficheBlock": "AFFICH_m",
            "BigSom": "BIGSOM_f", "Summation": "SUMMATION", "Product": "PRODUCT",
            "RoundBlock": "SUM_f"}
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _is_block(el: ET.Element) -> bool:
    return el.get("interfaceFunctionName") is not None or (
        el.tag.endswith("Block") and el.tag not in ("SuperBlockDiagram",))


def _gui_of(el: ET.Element) -> str:
    gui = el.get("interfaceFunctionName")
    if gui:
        return gui
    first = (el.get("style") or "").split(";", 1)[0].strip()
    if _IDENT.fullmatch(first) and first not in ("blockWithLabel", "noLabel"):
        return first
    return _TAG_GUI.get(el.tag, el.tag)


def _context_lines(v) -> list[str]:
    if v[0] == "string":
        return [str(s) for s in np.asarray(v[1]).flatten(order="F")]
    return []


def _is_scs_diagram(v) -> bool:
    return (isinstance(v, tuple) and len(v) == 2 and v[0] == "tlist" and v[1]
            and v[1][0][0] == "string" and v[1][0][1].size and v[1][0][1].flat[0] == "diagram")


class _ScsReader:
    """A Scilab ``diagram`` structure (scs_m: ``props``, ``objs`` of Block, Link, Text) as an
    XDiagram; Xcos 5.x files keep a csuper block's inner diagram so, in its rpar."""

    def __init__(self, builder: "_Builder"):
        self.b = builder

    @staticmethod
    def fields(v) -> dict:
        if not (isinstance(v, tuple) and v[0] == "tlist" and v[1] and v[1][0][0] == "string"):
            return {}
        names = [str(x) for x in np.asarray(v[1][0][1]).flatten()]
        return dict(zip(names[1:], v[1][1:]))

    def diagram(self, v, depth: int) -> XDiagram:
        if depth > MAX_NESTING:
            self.b.fail(f"superblocks nested deeper than {MAX_NESTING}")
        f = self.fields(v)
        props = self.fields(f.get("props"))
        objs = f.get("objs")
        objs = objs[1] if isinstance(objs, tuple) and objs[0] == "list" else []
        blocks, links = [], []
        prefix = f"scs{id(v):x}:"
        for k, o in enumerate(objs):
            kind = self.kind(o)
            if kind in ("Block", "Text"):
                self.b.count_block()
                blocks.append(self.block(o, f"{prefix}{k + 1}", kind, depth))
            elif kind == "Link":
                ln = self.link(o, prefix)
                if ln is not None:
                    links.append(ln)
        title = props.get("title")
        title = str(np.asarray(title[1]).flat[0]) if title and title[0] == "string" and \
            np.asarray(title[1]).size else ""
        ctx = _context_lines(props["context"]) if "context" in props else []
        return XDiagram(title, ctx, {}, blocks, links)

    def kind(self, o) -> str:
        if isinstance(o, tuple) and o[0] == "tlist" and o[1] and o[1][0][0] == "string" and \
                np.asarray(o[1][0][1]).size:
            return str(np.asarray(o[1][0][1]).flat[0])
        return ""

    def block(self, o, bid: str, kind: str, depth: int) -> XBlock:
        f = self.fields(o)
        g, m = self.fields(f.get("graphics")), self.fields(f.get("model"))
        gui = f.get("gui")
        gui = str(np.asarray(gui[1]).flat[0]) if gui and gui[0] == "string" else \
            ("TEXT_f" if kind == "Text" else "")
        values = {}
        for key, name in (("exprs", "exprs"), ("realParameters", "rpar"),
                          ("integerParameters", "ipar"), ("objectsParameters", "opar"),
                          ("state", "state"), ("dState", "dstate"),
                          ("nbZerosCrossing", "nzcross"), ("nmode", "nmode")):
            src = g if name == "exprs" else m
            if name in src:
                values[key] = src[name]
        ex = values.get("exprs")
        ex = [str(x) for x in np.asarray(ex[1]).flatten(order="F")] if ex and ex[0] == "string" \
            else None
        label = ""
        for src, name in ((g, "id"), (m, "label")):
            v = src.get(name)
            if v and v[0] == "string" and np.asarray(v[1]).size and not label:
                label = str(np.asarray(v[1]).flat[0])
        sim = m.get("sim")
        if sim and sim[0] == "list" and sim[1]:
            sim = sim[1][0]
        sim = str(np.asarray(sim[1]).flat[0]) if sim and sim[0] == "string" and \
            np.asarray(sim[1]).size else ""
        child = None
        if _is_scs_diagram(values.get("realParameters")):
            child = self.diagram(values["realParameters"], depth + 1)
        b = XBlock(bid, gui, sim, ex, values, label, "", [], child)
        firing = self.vec(m.get("firing"))
        for kind_, name in (("in", "in"), ("out", "out"), ("evin", "evtin"),
                            ("evout", "evtout")):
            n = self.vec(m.get(name)).size
            imp = self.implicit(g, "in_implicit" if kind_ == "in" else "out_implicit") \
                if kind_ in ("in", "out") else []
            sizes = self.vec(m.get(name))
            for k in range(n):
                init = float(firing[k]) if kind_ == "evout" and k < firing.size else None
                b.ports.append(XPort(f"{bid}:{kind_}{k + 1}", kind_, k + 1, init,
                                     k < len(imp) and imp[k] == "I",
                                     int(sizes[k]) if kind_ in ("in", "out") else None))
        return b

    @staticmethod
    def vec(v) -> np.ndarray:
        if v and v[0] in ("double", "int", "bool"):
            return np.asarray(v[1], dtype=float).flatten(order="F")
        return np.zeros(0)

    @staticmethod
    def implicit(g, name) -> list:
        v = g.get(name)
        if v and v[0] == "string":
            return [str(x) for x in np.asarray(v[1]).flatten(order="F")]
        return []

    def link(self, o, prefix) -> XLink | None:
        f = self.fields(o)
        ct, frm, to = self.vec(f.get("ct")), self.vec(f.get("from")), self.vec(f.get("to"))
        if ct.size < 2 or frm.size < 2 or to.size < 2:
            return None
        event = ct[1] == -1

        def pid(end):
            side = "in" if end.size > 2 and end[2] == 1 else "out"
            kind = ("ev" + side) if event else side
            return f"{prefix}{int(end[0])}:{kind}{int(end[1])}"
        return XLink("event" if event else "data", pid(frm), pid(to))
