"""A reader for the Java serialization stream of a .zcos file's ``dictionary/dictionary.ser``.

Xcos 6.1 stores every Scilab value of a .zcos (exprs, rpar, ipar, opar, states ...) once, in a
``ScilabList`` written with ``ObjectOutputStream``; ``content.xml`` refers to its elements by
position. This module reads that stream (the grammar of the Java Object Serialization
Specification, chapter 6) far enough for Xcos's files: class descriptors, strings, arrays of
primitives and of objects, back references, and the *externalizable* classes of
``org.scilab.modules.types`` (each writes ``version``, its fields, a variable name and a
``swaped`` flag: see ``writeExternal`` in Scilab's ``modules/types/src/java``).

No class is ever loaded or code run: the stream is data, and a class the reader does not know
is an error. The reader is bounded (objects, nesting, array lengths) so a hostile file cannot
make it allocate or recurse without limit.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass, field

import numpy as np

MAGIC = 0xACED
MAX_OBJECTS = 1_000_000       # objects and handles in one stream
MAX_DEPTH = 64                # nesting of objects inside objects
MAX_ELEMENTS = 50_000_000     # array elements in the whole stream

TC_NULL, TC_REFERENCE, TC_CLASSDESC, TC_OBJECT, TC_STRING, TC_ARRAY = 0x70, 0x71, 0x72, 0x73, 0x74, 0x75
TC_CLASS, TC_BLOCKDATA, TC_ENDBLOCKDATA, TC_RESET, TC_BLOCKDATALONG = 0x76, 0x77, 0x78, 0x79, 0x7A
TC_LONGSTRING, TC_PROXYCLASSDESC, TC_ENUM = 0x7C, 0x7D, 0x7E
SC_WRITE_METHOD, SC_SERIALIZABLE, SC_EXTERNALIZABLE, SC_BLOCK_DATA = 0x01, 0x02, 0x04, 0x08
BASE_HANDLE = 0x7E0000

_PRIM = {"B": (">b", 1), "C": (">H", 2), "D": (">d", 8), "F": (">f", 4), "I": (">i", 4),
         "J": (">q", 8), "S": (">h", 2), "Z": (">?", 1)}


class JavaStreamError(ValueError):
    """The stream is not one this reader understands (the message says where and what)."""


@dataclass
class ClassDesc:
    name: str
    flags: int
    fields: list            # (typecode, name, class name or None)
    super: "ClassDesc | None"


@dataclass
class JavaObject:
    """An object of a class the stream named: its annotations (block data bytes and objects,
    in order) for externalizable classes, its field values for serializable ones."""
    cls: ClassDesc
    fields: dict = field(default_factory=dict)
    annotations: list = field(default_factory=list)


class _Reader:
    def __init__(self, data: bytes):
        self.d = data
        self.i = 0
        self.handles: list = []
        self.elements = 0
        self.depth = 0

    # -- bytes ---------------------------------------------------------------------------
    def take(self, n: int) -> bytes:
        if n < 0 or self.i + n > len(self.d):
            raise JavaStreamError(f"truncated at byte {self.i} (wanted {n} more)")
        b = self.d[self.i:self.i + n]
        self.i += n
        return b

    def u1(self) -> int:
        return self.take(1)[0]

    def u2(self) -> int:
        return struct.unpack(">H", self.take(2))[0]

    def i4(self) -> int:
        return struct.unpack(">i", self.take(4))[0]

    def utf(self) -> str:
        return self._decode(self.take(self.u2()))

    def long_utf(self) -> str:
        n = struct.unpack(">q", self.take(8))[0]
        return self._decode(self.take(n))

    def _decode(self, b: bytes) -> str:
        # Java's "modified UTF-8": NUL as C0 80 and supplementary characters as surrogate pairs
        try:
            return b.replace(b"\xc0\x80", b"\x00").decode("utf-8", "surrogatepass")
        except UnicodeDecodeError:
            raise JavaStreamError(f"a string near byte {self.i} is not valid modified UTF-8") from None

    def new_handle(self, obj) -> int:
        if len(self.handles) >= MAX_OBJECTS:
            raise JavaStreamError(f"more than {MAX_OBJECTS} objects")
        self.handles.append(obj)
        return len(self.handles) - 1

    # -- grammar -------------------------------------------------------------------------
    def content(self):
        tc = self.u1()
        if tc == TC_NULL:
            return None
        if tc == TC_REFERENCE:
            h = self.i4() - BASE_HANDLE
            if not 0 <= h < len(self.handles):
                raise JavaStreamError(f"bad back reference at byte {self.i}")
            return self.handles[h]
        if tc == TC_STRING:
            s = self.utf()
            self.new_handle(s)
            return s
        if tc == TC_LONGSTRING:
            s = self.long_utf()
            self.new_handle(s)
            return s
        if tc == TC_ARRAY:
            return self.array()
        if tc == TC_OBJECT:
            return self.obj()
        if tc in (TC_CLASSDESC, TC_PROXYCLASSDESC):
            self.i -= 1
            return self.classdesc()
        if tc == TC_ENUM:
            cd = self.classdesc()
            h = self.new_handle(None)
            name = self.content()
            self.handles[h] = (cd.name if cd else "?", name)
            return self.handles[h]
        raise JavaStreamError(f"unsupported stream element 0x{tc:02x} at byte {self.i - 1}")

    def classdesc(self) -> ClassDesc | None:
        tc = self.u1()
        if tc == TC_NULL:
            return None
        if tc == TC_REFERENCE:
            self.i -= 1
            cd = self.content()
            if not isinstance(cd, ClassDesc):
                raise JavaStreamError(f"a class reference at byte {self.i} is not a class")
            return cd
        if tc != TC_CLASSDESC:
            raise JavaStreamError(f"expected a class description at byte {self.i - 1}")
        name = self.utf()
        self.take(8)                          # serialVersionUID
        cd = ClassDesc(name, 0, [], None)
        self.new_handle(cd)
        cd.flags = self.u1()
        for _ in range(self.u2()):
            code = chr(self.u1())
            fname = self.utf()
            cname = None
            if code in "[L":
                cname = self.content()
            cd.fields.append((code, fname, cname))
        self.skip_annotation()
        cd.super = self.classdesc()
        return cd

    def skip_annotation(self) -> list:
        out = []
        while True:
            tc = self.d[self.i] if self.i < len(self.d) else None
            if tc is None:
                raise JavaStreamError("truncated in a class annotation")
            if tc == TC_ENDBLOCKDATA:
                self.i += 1
                return out
            out.append(self.block_or_content())

    def block_or_content(self):
        tc = self.d[self.i]
        if tc == TC_BLOCKDATA:
            self.i += 1
            return self.take(self.u1())
        if tc == TC_BLOCKDATALONG:
            self.i += 1
            return self.take(self.i4())
        return self.nested()

    def nested(self):
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise JavaStreamError(f"objects nested deeper than {MAX_DEPTH}")
        try:
            return self.content()
        finally:
            self.depth -= 1

    def array(self):
        cd = self.classdesc()
        if cd is None or not cd.name.startswith("["):
            raise JavaStreamError(f"an array without an array class at byte {self.i}")
        h = self.new_handle(None)
        n = self.i4()
        if n < 0:
            raise JavaStreamError(f"negative array length at byte {self.i}")
        self.elements += n
        if self.elements > MAX_ELEMENTS:
            raise JavaStreamError(f"more than {MAX_ELEMENTS} array elements")
        code = cd.name[1]
        if code in _PRIM:
            fmt, size = _PRIM[code]
            raw = self.take(n * size)
            val = np.frombuffer(raw, dtype=np.dtype(fmt)).astype(fmt[1:] if code != "Z" else bool)
            val = val.tolist()
        else:
            val = [self.nested() for _ in range(n)]
        self.handles[h] = val
        return val

    def obj(self):
        cd = self.classdesc()
        if cd is None:
            raise JavaStreamError(f"an object without a class at byte {self.i}")
        o = JavaObject(cd)
        self.new_handle(o)
        chain = []
        c = cd
        while c is not None:
            chain.append(c)
            c = c.super
        if cd.flags & SC_EXTERNALIZABLE:
            if not cd.flags & SC_BLOCK_DATA:
                raise JavaStreamError(f"class {cd.name}: externalizable data of protocol 1")
            o.annotations = self.skip_annotation()
            return o
        for c in reversed(chain):
            for code, fname, _ in c.fields:
                if code in _PRIM:
                    fmt, size = _PRIM[code]
                    o.fields[fname] = struct.unpack(fmt, self.take(size))[0]
                else:
                    o.fields[fname] = self.nested()
            if c.flags & SC_WRITE_METHOD:
                o.annotations.extend(self.skip_annotation())
        return o


def read_stream(data: bytes):
    """The first object of a serialization stream."""
    r = _Reader(data)
    if len(data) < 4 or r.u2() != MAGIC or r.u2() != 5:
        raise JavaStreamError("not a Java serialization stream (bad magic or version)")
    return r.content()


# ---- Scilab values -----------------------------------------------------------------------
class _Ann:
    """Reads an externalizable object's annotations as its readExternal would."""

    def __init__(self, o: JavaObject):
        self.items = list(o.annotations)
        self.buf = b""
        self.name = o.cls.name

    def _bytes(self, n):
        while len(self.buf) < n:
            if not self.items or not isinstance(self.items[0], bytes):
                raise JavaStreamError(f"{self.name}: missing primitive data")
            self.buf += self.items.pop(0)
        b, self.buf = self.buf[:n], self.buf[n:]
        return b

    def int(self):
        return struct.unpack(">i", self._bytes(4))[0]

    def obj(self):
        if self.buf:
            raise JavaStreamError(f"{self.name}: unexpected primitive data")
        while self.items and isinstance(self.items[0], bytes) and not self.items[0]:
            self.items.pop(0)
        if not self.items or isinstance(self.items[0], bytes):
            raise JavaStreamError(f"{self.name}: missing object")
        return self.items.pop(0)


_T = "org.scilab.modules.types."


def _matrix(rows, kind) -> np.ndarray:
    if rows is None:
        rows = []
    if not isinstance(rows, list) or not all(isinstance(r, list) for r in rows):
        raise JavaStreamError("a Scilab matrix is not an array of rows")
    if not rows:
        return np.zeros((0, 0), dtype=kind)
    w = len(rows[0])
    if any(len(r) != w for r in rows):
        raise JavaStreamError("a Scilab matrix has rows of different lengths")
    return np.array(rows, dtype=kind).reshape(len(rows), w)


def scilab_value(o):
    """A Scilab value of the stream as Python: ``("double", ndarray)``, ``("string",
    ndarray of str)``, ``("int", ndarray)``, ``("bool", ndarray)``, ``("list", [...])``
    (also for tlist/mlist: ``("tlist", [...])``), and mxGraph's points, rectangles and
    geometries as ``("mx", {field: value})``."""
    if not isinstance(o, JavaObject):
        raise JavaStreamError(f"expected a Scilab value, found {type(o).__name__}")
    name = o.cls.name
    a = _Ann(o)
    if name == _T + "ScilabDouble":
        a.int()
        re_ = _matrix(a.obj(), float)
        return ("double", re_)
    if name == _T + "ScilabString":
        a.int()
        return ("string", _matrix(a.obj(), object))
    if name == _T + "ScilabInteger":
        a.int()
        a.int()
        return ("int", _matrix(a.obj(), np.int64))
    if name == _T + "ScilabBoolean":
        a.int()
        return ("bool", _matrix(a.obj(), bool))
    if name in (_T + "ScilabList", _T + "ScilabTList", _T + "ScilabMList"):
        a.int()
        n = a.int()
        if n < 0 or n > MAX_OBJECTS:
            raise JavaStreamError(f"{name}: bad size {n}")
        items = [scilab_value(a.obj()) for _ in range(n)]
        kind = "list" if name.endswith("ScilabList") else "tlist"
        return (kind, items)
    if name in _GEOMETRY:
        return ("mx", {k: _plain_field(v) for k, v in o.fields.items()})
    raise JavaStreamError(f"unknown class {name} in the dictionary")


#: mxGraph's serializable geometry classes, as Xcos stores link points and shapes in the
#: dictionary (format 1.0: com.mxgraph.util.mxPoint); read as their fields, never loaded
_GEOMETRY = ("com.mxgraph.util.mxPoint", "com.mxgraph.util.mxRectangle",
             "com.mxgraph.model.mxGeometry")


def _plain_field(v):
    if isinstance(v, (int, float, bool, str)) or v is None:
        return v
    if isinstance(v, JavaObject) and v.cls.name in _GEOMETRY:
        return {k: _plain_field(x) for k, x in v.fields.items()}
    return None
