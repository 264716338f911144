#!/usr/bin/env python3
"""Write the fuzzers' seed corpora, tests/fuzz/corpus/NAME/ (docs/fuzzing.md).

Small and meaningful, from the project's own data: the CAN vectors (tests/vectors/can.json,
accepted and rejected frames) and the distinct frames of a real crawl log
(tests/data/crawl_small.log), the catalog gaits (tools/locomata/data/catalog.json) in both
gait-file forms, and pieces of the crawl log for the candump scanner.  The node harnesses'
seeds are operation scripts in their input language (tests/fuzz/c/fuzz_ctrlnode.c,
fuzz_legnode.c): boot, START, walk, faults.  Deterministic: rerunning rewrites the same files.
Usage: scripts/gen_fuzz_seeds.py [OUTDIR]   (default tests/fuzz/corpus)
"""

from __future__ import annotations

import hashlib
import json
import struct
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def log_frames(limit: int = 60) -> list[tuple[int, bytes]]:
    """Frames of the crawl log that differ in id or in their first two bytes (the LEG_FB
    binary fields, the ACT_CMD joints, the states), in first-seen order, at most ``limit``."""
    seen: dict[tuple[int, bytes], bytes] = {}
    for line in (ROOT / "tests/data/crawl_small.log").read_text().splitlines():
        ident, data = line.split()[2].split("#")
        raw = bytes.fromhex(data)
        seen.setdefault((int(ident, 16), raw[:2]), raw)
    return [(k[0], v) for k, v in seen.items()][:limit]


def vector_frames() -> list[tuple[int, int, bytes]]:
    doc = json.loads((ROOT / "tests/vectors/can.json").read_text())
    return [
        (int(v["id"], 16), int(v["dlc"]), bytes.fromhex(v["data"]))
        for v in doc["frames"] + doc["rejected"]
    ]


def frame_bytes(ident: int, dlc: int, data: bytes) -> bytes:
    return struct.pack("<HB", ident, dlc) + data.ljust(8, b"\0")[:8]


def codec_seeds() -> list[bytes]:
    out = [b"\0" + frame_bytes(i, d, data) for i, d, data in vector_frames()]
    out += [b"\0" + frame_bytes(i, len(data), data) for i, data in log_frames()]
    # message-first: one of each kind with plausible fields
    out += [bytes([1, k, 1]) + bytes(range(1, 12)) for k in range(6)]
    return out


# ---- controller node scripts (fuzz_ctrlnode.c) -------------------------------------------
OP_RAW, OP_MSG, OP_CMD, OP_STEP, OP_WALK, OP_REFUSE, OP_MUTE, OP_STUCK, OP_SLOW = range(
    9
)
START, STOP, CLEAR, SELECT, SET_CYCLE = range(5)  # command byte % 5 + 1


def walk(n_ops: int, steps: int = 63, dt_ms: int = 10) -> bytes:
    return bytes([OP_WALK, steps, dt_ms - 1]) * n_ops


def ctrlnode_seeds() -> list[bytes]:
    boot = {kind: bytes([kind, 0]) + struct.pack("<I", 1_000_000) for kind in range(3)}
    out = []
    for b in boot.values():
        out.append(b + bytes([OP_CMD, START]) + walk(14))  # about 8.8 s: 7 crawl cycles
        # walking, then a leg goes silent, then recover: CLEAR_FAULT, START
        out.append(
            b
            + bytes([OP_CMD, START])
            + walk(4)
            + bytes([OP_MUTE, 0x02])
            + walk(1)
            + bytes([OP_MUTE, 0x00])
            + walk(1)
            + bytes([OP_CMD, CLEAR, OP_CMD, START])
            + walk(3)
        )
        # a stuck h3 (leg 1 bit 2 at 0), then a jammed hip (leg 2)
        out.append(
            b + bytes([OP_CMD, START]) + walk(2) + bytes([OP_STUCK, 0x08]) + walk(8)
        )
        out.append(
            b + bytes([OP_CMD, START]) + walk(2) + bytes([OP_SLOW, 0x01]) + walk(8)
        )
        # the bus refuses sends for a while
        out.append(
            b
            + bytes([OP_CMD, START])
            + walk(2)
            + bytes([OP_REFUSE, 1])
            + walk(1)
            + bytes([OP_REFUSE, 0])
            + walk(2)
        )
        # STOP, SELECT trot under the combinational controller, START
        out.append(
            b
            + bytes([OP_CMD, STOP])
            + walk(1)
            + bytes([OP_CMD, CLEAR])
            + bytes([OP_CMD, SELECT, 1, 1, 0])
            + bytes([OP_CMD, START])
            + walk(6)
        )
        out.append(
            b
            + bytes([OP_CMD, START])
            + walk(2)
            + bytes([OP_CMD, SET_CYCLE, 0, 0, 1])
            + struct.pack("<H", 2400)
            + walk(4)
        )
    # the crawl log's frames replayed into an idle and a running node
    raw = b"".join(
        bytes([OP_RAW]) + frame_bytes(i, len(d), d) + bytes([OP_STEP, 1, 10])
        for i, d in log_frames()
    )
    out.append(boot[0] + raw)
    out.append(boot[1] + bytes([OP_CMD, START]) + raw)
    # every CAN vector, each followed by a step
    out.append(
        boot[0]
        + b"".join(
            bytes([OP_RAW]) + frame_bytes(i, d, data) + bytes([OP_STEP, 0])
            for i, d, data in vector_frames()
        )
    )
    # a clock jump across the wrap
    out.append(
        boot[2]
        + bytes([OP_CMD, START])
        + walk(2)
        + bytes([OP_STEP, 3])
        + struct.pack("<I", 0xFFFF0000)
        + walk(2)
    )
    return out


# ---- leg node scripts (fuzz_legnode.c) ----------------------------------------------------
L_RAW, L_ACT, L_MSG, L_STEP, L_BURST, L_REFUSE = range(6)


def legnode_seeds() -> list[bytes]:
    out = []
    for leg in (0, 3, 7):
        b = bytes([leg]) + struct.pack("<I", 5_000_000)
        # ACT_CMD hip forward, knee rearward (0x09) refreshed every 10 ms; then silence: hold
        follow = bytes([L_BURST, 63, 9, 0x09]) * 3
        out.append(b + follow + bytes([L_STEP, 1, 150, 0x21]) + follow)
        out.append(
            b
            + bytes([L_ACT, 0x06, L_STEP, 1, 5, 0x31])
            + bytes([L_STEP, 2])
            + struct.pack("<H", 60000)
            + bytes([0x01])
            + bytes([L_ACT, 0x0F, L_STEP, 0, 0])
        )
        out.append(
            b
            + follow
            + bytes([L_REFUSE, 1])
            + bytes([L_BURST, 10, 9, 0x05])
            + bytes([L_REFUSE, 0])
            + follow
        )
        out.append(
            b
            + bytes([L_ACT, 0xC0 | 0x10, 0x01, L_STEP, 1, 20, 0x7F])
            + struct.pack("<hh", 250, 400)
            + bytes([L_MSG, 0x33, L_STEP, 3])
            + struct.pack("<I", 0xFFFFFF00)
            + bytes([0])
        )
    # the crawl log's frames, each followed by a step
    out.append(
        bytes([0])
        + struct.pack("<I", 0)
        + b"".join(
            bytes([L_RAW]) + frame_bytes(i, len(d), d) + bytes([L_STEP, 1, 10, 0x31])
            for i, d in log_frames()
        )
    )
    return out


# ---- gait files (fuzz_gaitfile.c) ---------------------------------------------------------
def gaitfile_seeds() -> list[bytes]:
    cat = json.loads((ROOT / "tools/locomata/data/catalog.json").read_text())
    out = []
    for g in cat["gaits"]:
        out.append(
            json.dumps({"matrix": g["matrix"], "durations": g["durations"]}).encode()
        )
        out.append(
            json.dumps(
                {"beta": g["beta"], "phi": g["phi"], "tau": g["tau"]}, indent=2
            ).encode()
        )
    out += [
        (
            b'{"beta": ["11/12", "11/12", "11/12", "11/12", "11/12", "11/12"],'
            b' "phi": ["1/2", "1/6", "2/3", "1/3", "5/6"]}'
        ),
        b'{"matrix": ["0001", "0000"], "durations": ["1/2", 3]}',
        b'{"matrix": ["01", "10"], "durations": [1, 0]}',
        b'{"beta": ["1/2"], "phi": [], "tau": "7/3"}',
        b'{"matrix": ["0000"], "durations": [1], "beta": ["1/2"]}',
        b'{"matrix": ["0001", "0000"], "matrix": ["0010", "0000"], "durations": [1, 1]}',
        b'{"durations": [1,\n 2]\n',
        b"[]",
    ]
    return out


# ---- candump text (fuzz_candump.c) --------------------------------------------------------
def candump_seeds() -> list[bytes]:
    lines = (ROOT / "tests/data/crawl_small.log").read_bytes().splitlines(keepends=True)
    out = [b"".join(lines[:12]), b"".join(lines[100:140])]
    out.append(b"".join(x.rstrip(b"\n") + b"\r\n" for x in lines[:6]))
    out.append(b"".join(x.rstrip(b"\n") + b"\r" for x in lines[6:12]))
    out += [
        b"(1700000000.000000) vcan0 181#2001000000000000 R\n\n(1.000000) c 7FF#",
        b"(3999999999.999999) abcdefghijklmnop 1A2#C0FFEE t\n",
        b"(1700000000.000000) vcan0 12345678#00\n(1700000000.000000) vcan0 123##0011\n",
        b"(1700000000.000000) vcan0 181#R\n(1700000000.100000) can1 701#0100\xff\n",
    ]
    return out


def main() -> int:
    outdir = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "tests/fuzz/corpus"
    sets = {
        "can_codec": codec_seeds(),
        "ctrlnode": ctrlnode_seeds(),
        "legnode": legnode_seeds(),
        "gaitfile": gaitfile_seeds(),
        "candump": candump_seeds(),
    }
    for name, seeds in sets.items():
        d = outdir / name
        d.mkdir(parents=True, exist_ok=True)
        for old in d.iterdir():
            old.unlink()
        for s in dict.fromkeys(seeds):
            (d / ("seed-" + hashlib.sha1(s).hexdigest()[:16])).write_bytes(s)
        print(f"{d}: {len(list(d.iterdir()))} seeds")
    return 0


if __name__ == "__main__":
    sys.exit(main())
