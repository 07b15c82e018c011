"""Shared helpers of the Python package's tests."""

import os
import re
import struct
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture
def exe() -> Path:
    """The `hydropitch` command line the CLI comparisons run (HYDROPITCH_EXE, else the
    repository's target/release or target/debug build)."""
    env = os.environ.get("HYDROPITCH_EXE")
    cands = [Path(env)] if env else [REPO / "target/release/hydropitch", REPO / "target/debug/hydropitch"]
    for c in cands:
        if c.is_file():
            return c
    pytest.fail(f"no hydropitch executable (tried {', '.join(map(str, cands))}); build it or set HYDROPITCH_EXE")


def outb_scaling(path):
    """(ColScl, ColOff) of a FileFmtID 4 .outb, read from its header."""
    b = Path(path).read_bytes()
    fid, = struct.unpack_from("<h", b, 0)
    assert fid == 4, fid
    n, = struct.unpack_from("<i", b, 4)
    scl = np.array(struct.unpack_from(f"<{n}f", b, 28), dtype=float)
    off = np.array(struct.unpack_from(f"<{n}f", b, 28 + 4 * n), dtype=float)
    return scl, off


_NUM = re.compile(r"^[+-]?(\d+)(?:\.(\d*))?(?:[eE]([+-]?\d+))?$")


def text_half_ulps(path):
    """Half a unit in the last printed digit of every number of a text .out's rows (the text's
    precision), as a (rows, channels) array."""
    lines = Path(path).read_text().splitlines()
    i = next(k for k, l in enumerate(lines) if l.split()[:1] == ["Time"])
    out = []
    for l in lines[i + 2:]:
        if not l.strip():
            continue
        row = []
        for w in l.split():
            m = _NUM.match(w)
            assert m, w
            dec = len(m.group(2) or "")
            exp = int(m.group(3) or 0)
            row.append(0.5 * 10.0 ** (exp - dec))
        out.append(row)
    return np.array(out)
