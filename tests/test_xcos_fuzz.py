"""Careless and hostile Xcos files: mutations of the real ones (bytes flipped or cut in the
.xcos text, in the .zcos archive, in its content.xml and its Java dictionary, attributes and
values replaced) never escape as an exception: `blocksim validate` exits 0, 1 or 2, and a
non-zero exit prints an `error:` line naming the file. Seeded, so a failure replays."""
from __future__ import annotations

import io
import random
import zipfile
from pathlib import Path

import pytest

from blocksim.cli import main

HERE = Path(__file__).parent / "xcos_files"
SOURCES = sorted(HERE.glob("*.xcos"))[:6] + [HERE / "shared" / "superblock.xcos"]
ZSOURCES = [HERE / "shared" / "context.zcos", HERE / "superblocks.zcos", HERE / "events.zcos"]

JUNK = ["", "-1", "1e309", "nan", "[", "]]", "%pi", "(" * 300, "a'", "1:3", "x" * 20000,
        "0:2:0", "SUPER_f", "CLOCK_c", "TOWS_c", "999999999", "-0", "\x00"]


def _mutate_text(rng: random.Random, text: str) -> str:
    kind = rng.randrange(5)
    if kind == 0:                                   # cut
        return text[:rng.randrange(len(text))]
    if kind == 1:                                   # an attribute value replaced
        idx = [i for i in range(len(text)) if text.startswith('="', i)]
        if not idx:
            return text + "x"
        i = rng.choice(idx) + 2
        j = text.find('"', i)
        j = len(text) if j < 0 else j
        return text[:i] + rng.choice(JUNK).replace('"', "") + text[j:]
    if kind == 2:                                   # an element dropped
        idx = [i for i in range(len(text))
               if text.startswith("<", i) and text[i + 1:i + 2] != "/"]
        if not idx:
            return text[:-1]
        i = rng.choice(idx)
        j = text.find(">", i)
        return text[:i] + text[j + 1:]
    if kind == 3:                                   # a span duplicated
        i = rng.randrange(len(text))
        return text[:i] + text[i:i + rng.randrange(1, 400)] + text[i:]
    b = bytearray(text.encode())                    # bytes flipped
    for _ in range(rng.randrange(1, 6)):
        b[rng.randrange(len(b))] = rng.randrange(256)
    return b.decode("utf-8", "replace")


def _check(path: Path, capsys):
    code = main(["validate", str(path)])
    out = capsys.readouterr()
    assert code in (0, 1, 2), code
    assert "Traceback" not in out.err
    if code:
        errors = [ln for ln in out.err.splitlines() if ln.startswith("error: ")]
        assert errors and all(path.name in ln for ln in errors), out.err[:300]


@pytest.mark.parametrize("seed", range(120))
def test_mutated_xcos_files_are_handled(seed, tmp_path, capsys):
    rng = random.Random(seed)
    src = rng.choice(SOURCES)
    text = src.read_text()
    for _ in range(rng.randrange(1, 3)):
        text = _mutate_text(rng, text)
    f = tmp_path / "m.xcos"
    f.write_text(text, encoding="utf-8", errors="replace")
    _check(f, capsys)


@pytest.mark.parametrize("seed", range(80))
def test_mutated_zcos_archives_are_handled(seed, tmp_path, capsys):
    rng = random.Random(1000 + seed)
    src = rng.choice(ZSOURCES)
    with zipfile.ZipFile(src) as z:
        members = {n: z.read(n) for n in z.namelist()}
    target = rng.choice(["content.xml", "dictionary/dictionary.ser", "archive"])
    if target == "content.xml":
        members[target] = _mutate_text(rng, members[target].decode()).encode()
    elif target == "dictionary/dictionary.ser":
        b = bytearray(members[target])
        if rng.random() < 0.3:
            b = b[:rng.randrange(len(b))]
        else:
            for _ in range(rng.randrange(1, 8)):
                b[rng.randrange(len(b))] = rng.randrange(256)
        members[target] = bytes(b)
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for n, data in members.items():
            z.writestr(n, data)
    data = bytearray(buf.getvalue())
    if target == "archive":
        for _ in range(rng.randrange(1, 6)):
            data[rng.randrange(len(data))] = rng.randrange(256)
    f = tmp_path / "m.zcos"
    f.write_bytes(bytes(data))
    _check(f, capsys)
