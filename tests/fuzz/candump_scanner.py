#!/usr/bin/env python3
"""Fuzz the compiled candump scanner against its numpy oracle (``make scanner-asan``).

Run by ``scripts/check-scanner-asan.sh`` with the C scanner built under AddressSanitizer and
UndefinedBehaviorSanitizer and ``PYTHONMALLOC=malloc``, so a read past the end of the text
or any undefined behaviour aborts the run.  Lines are mutations of strict candump lines
(any byte replaced, deleted, inserted, or the line cut short: truncated fields at the end of
the text are the risky case) joined by every line break python-can knows; each text is an
exact-size copy.  The compiled scanner and the numpy one (``candump_numpy.py``, beside this
file) must agree on every array the reader uses.
"""

from __future__ import annotations

import argparse
import importlib.util
import random
import sys

import numpy as np


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("module", help="path of the compiled locomata._candump to test")
    ap.add_argument("--texts", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=5)
    args = ap.parse_args()
    spec = importlib.util.spec_from_file_location("locomata._candump", args.module)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    sys.modules["locomata._candump"] = mod
    from locomata.readers import candump

    from tests.fuzz import candump_numpy

    assert candump.AVAILABLE
    rng = random.Random(args.seed)
    base = [
        b"(1700000000.000000) vcan0 181#2001000000000000 R",
        b"(1.000000) c 7FF#",
        b"(3999999999.999999) abcdefghijklmnop 1A2#C0FFEE t",
    ]
    every_byte = bytes(range(256))
    wanted = np.ones(4096, dtype=bool)
    strict = 0
    for _ in range(args.texts):
        parts = []
        for _ in range(rng.randrange(1, 6)):
            line = bytearray(rng.choice(base))
            for _ in range(rng.randrange(4)):
                k = rng.randrange(len(line) + 1)
                op = rng.randrange(4)
                if op == 0 and k < len(line):
                    line[k] = rng.choice(every_byte)
                elif op == 1 and k < len(line):
                    del line[k]
                elif op == 2:
                    line.insert(k, rng.choice(every_byte))
                else:
                    del line[k:]
            parts.append(bytes(line) + rng.choice([b"\n", b"\r\n", b"\r", b""]))
        text = np.frombuffer(b"".join(parts), dtype=np.uint8).copy()
        a = candump.scan_c(text, wanted)
        b = candump_numpy.scan(text, wanted)
        where = bytes(text[:120])
        assert a.lines == b.lines, where
        assert (a.lineno is None) == (b.lineno is None), where
        for k in ("s", "e", "ok", "want", "counts"):
            assert np.array_equal(getattr(a, k), getattr(b, k)), (k, where)
        for k in ("fid", "nbytes", "t_us", "word"):
            assert np.array_equal(getattr(a, k)[a.want], getattr(b, k)[b.want]), (
                k,
                where,
            )
        strict += int(a.ok.sum())
    print(
        f"scanner fuzz: {args.texts} texts, {strict} strict lines, C = numpy everywhere"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
