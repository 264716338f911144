#!/usr/bin/env python3
"""Turn tests/vectors/can.json into a C header for tests/unit/test_can_codec.c.

Usage: gen_can_vectors.py tests/vectors/can.json > build/gen/can_vectors.h

The header defines two tables, CAN_VEC_FRAMES (valid frames with the lm_msg the C codec
must decode them into) and CAN_VEC_REJECTED (frames the codec must reject, with the cause).
The JSON names fields by their DBC signal names; the table SIGNALS below binds each one to
its C struct member, so a signal the C side does not know is an error, not a silent skip.
Only the standard library is used (the Makefile runs this with the system python3).
"""

from __future__ import annotations

import json
import re
import sys
from typing import Any

#: message kind -> (lm_msg_kind enumerator, union member, dlc)
KINDS: dict[str, tuple[str, str, int]] = {
    "CTRL_CMD": ("LM_MSG_CTRL_CMD", "ctrl_cmd", 8),
    "FAULT": ("LM_MSG_FAULT", "fault", 8),
    "CTRL_STATUS": ("LM_MSG_CTRL_STATUS", "ctrl_status", 8),
    "LEG_FB": ("LM_MSG_LEG_FB", "leg_fb", 8),
    "ACT_CMD": ("LM_MSG_ACT_CMD", "act_cmd", 2),
    "HEARTBEAT": ("LM_MSG_HEARTBEAT", "heartbeat", 4),
}

#: id of node 0 of each kind (LEG_FB and ACT_CMD have no node 0)
BASE_ID: dict[str, int] = {
    "CTRL_CMD": 0x010,
    "FAULT": 0x080,
    "CTRL_STATUS": 0x180,
    "LEG_FB": 0x180,
    "ACT_CMD": 0x200,
    "HEARTBEAT": 0x700,
}

#: kind -> DBC signal -> (member path below the union member, C type, lo, hi).
#: C type "res" marks a reserved signal: it has no member and must be 0.
SIGNALS: dict[str, dict[str, tuple[str, str, int, int]]] = {
    "CTRL_CMD": {
        "command": ("command", "lm_can_command", 1, 5),
        "gait_id": ("gait_id", "uint8_t", 0, 255),
        "controller": ("controller", "lm_ctrl_kind", 0, 3),
        "cycle_time_ms": ("cycle_time_ms", "uint16_t", 0, 65535),
        "reserved": ("", "res", 0, 0),
    },
    "FAULT": {
        "code": ("code", "lm_fault_code", 1, 15),
        "leg": ("leg", "uint8_t", 0, 8),
        "detail": ("detail", "uint16_t", 0, 65535),
        "active_faults": ("active", "uint16_t", 0, 65535),
        "node_state": ("node_state", "lm_can_node_state", 0, 3),
        "seq": ("seq", "uint8_t", 0, 255),
    },
    "CTRL_STATUS": {
        "state": ("state", "lm_can_ctrl_state", 0, 2),
        "controller": ("controller", "lm_ctrl_kind", 0, 3),
        "gait_id": ("gait_id", "uint8_t", 0, 255),
        "stage": ("stage", "uint8_t", 0, 255),
        "legs": ("legs", "lm_row", 0, 255),
        "cycle_count": ("cycle_count", "uint16_t", 0, 65535),
        "seq": ("seq", "uint8_t", 0, 255),
    },
    "LEG_FB": {
        "h1": ("fb.h1", "bool", 0, 1),
        "h2": ("fb.h2", "bool", 0, 1),
        "h3": ("fb.h3", "bool", 0, 1),
        "knee_raised": ("fb.knee_raised", "bool", 0, 1),
        "knee_lowered": ("fb.knee_lowered", "bool", 0, 1),
        "contact": ("fb.contact", "bool", 0, 1),
        "reserved0": ("", "res", 0, 0),
        "hip_state": ("hip_state", "lm_joint_cmd", 0, 2),
        "knee_state": ("knee_state", "lm_joint_cmd", 0, 2),
        "holding": ("holding", "bool", 0, 1),
        "reserved1": ("", "res", 0, 0),
        "hip_mrad": ("fb.hip_mrad", "int16_t", -32768, 32767),
        "knee_mrad": ("fb.knee_mrad", "int16_t", -32768, 32767),
        "seq": ("seq", "uint8_t", 0, 255),
        "reserved2": ("", "res", 0, 0),
    },
    "ACT_CMD": {
        "hip": ("cmd.hip", "lm_joint_cmd", 0, 2),
        "knee": ("cmd.knee", "lm_joint_cmd", 0, 2),
        "reserved": ("", "res", 0, 0),
        "seq": ("seq", "uint8_t", 0, 255),
    },
    "HEARTBEAT": {
        "state": ("state", "lm_can_node_state", 0, 3),
        "seq": ("seq", "uint8_t", 0, 255),
        "active_faults": ("active", "uint16_t", 0, 65535),
    },
}

CAUSES = {"length": "LM_CAN_REJECT_LENGTH", "unknown_id": "LM_CAN_REJECT_UNKNOWN_ID",
          "range": "LM_CAN_REJECT_RANGE"}  # fmt: skip

MESSAGE_RE = re.compile(r"^(?P<kind>[A-Z_]+?)(?:_(?P<node>[1-8]|CTRL))?$")
NAME_RE = re.compile(r"^[a-z0-9_]+$")


class VectorError(Exception):
    """A malformed vector; the message names the file, the entry and the field."""


def c_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def parse_message(where: str, name: str) -> tuple[str, int]:
    """DBC message name -> (kind, node): LEG_FB_3 -> (LEG_FB, 3), FAULT_CTRL -> (FAULT, 0)."""
    m = MESSAGE_RE.match(name)
    if m is None or m.group("kind") not in KINDS:
        raise VectorError(f"{where}: unknown message {name!r}")
    kind = m.group("kind")
    node_text = m.group("node")
    node = 0 if node_text in (None, "CTRL") else int(node_text)
    per_node = kind in ("FAULT", "LEG_FB", "ACT_CMD", "HEARTBEAT")
    if per_node and node_text is None:
        raise VectorError(f"{where}: message {name!r} needs a node suffix")
    if kind in ("LEG_FB", "ACT_CMD") and node == 0:
        raise VectorError(f"{where}: message {name!r} has no controller variant")
    return kind, node


def parse_frame(where: str, entry: dict[str, Any]) -> tuple[int, int, bytes]:
    """Common id/dlc/data fields of any vector."""
    for key in ("id", "dlc", "data"):
        if key not in entry:
            raise VectorError(f"{where}: missing {key!r}")
    id_text = entry["id"]
    if not isinstance(id_text, str) or not re.fullmatch(r"0x[0-9A-Fa-f]{1,3}", id_text):
        raise VectorError(
            f"{where}: id must be a hex string like '0x181', got {id_text!r}"
        )
    frame_id = int(id_text, 16)
    if frame_id > 0x7FF:
        raise VectorError(f"{where}: id {id_text} is not an 11-bit identifier")
    dlc = entry["dlc"]
    if not isinstance(dlc, int) or isinstance(dlc, bool) or not 0 <= dlc <= 8:
        raise VectorError(f"{where}: dlc must be an integer 0..8, got {dlc!r}")
    data_text = entry["data"]
    if not isinstance(data_text, str) or not re.fullmatch(r"([0-9a-f]{2})*", data_text):
        raise VectorError(
            f"{where}: data must be lowercase hex bytes, got {data_text!r}"
        )
    data = bytes.fromhex(data_text)
    if len(data) != dlc:
        raise VectorError(f"{where}: data has {len(data)} bytes but dlc is {dlc}")
    return frame_id, dlc, data


def c_frame(frame_id: int, dlc: int, data: bytes) -> str:
    body = ", ".join(f"0x{b:02X}" for b in data.ljust(8, b"\0"))
    return f"{{.id = 0x{frame_id:03X}u, .dlc = {dlc}u, .data = {{{body}}}}}"


def c_value(ctype: str, value: int) -> str:
    if ctype == "bool":
        return "true" if value else "false"
    if ctype == "int16_t":
        return "INT16_MIN" if value == -32768 else str(value)
    if ctype in ("uint8_t", "uint16_t", "lm_row"):
        return f"{value}u"
    return f"({ctype}){value}"


def c_initializer(tree: dict[str, Any]) -> str:
    parts = []
    for key, val in tree.items():
        text = c_initializer(val) if isinstance(val, dict) else val
        parts.append(f".{key} = {text}")
    return "{" + ", ".join(parts) + "}"


def valid_entry(where: str, entry: dict[str, Any]) -> str:
    frame_id, dlc, data = parse_frame(where, entry)
    message = entry.get("message")
    if not isinstance(message, str):
        raise VectorError(f"{where}: missing 'message' (DBC message name)")
    kind, node = parse_message(where, message)
    enum, member, kind_dlc = KINDS[kind]
    if entry.get("node") != node:
        raise VectorError(
            f"{where}: node {entry.get('node')!r} disagrees with {message}"
        )
    if frame_id != BASE_ID[kind] + node:
        raise VectorError(f"{where}: id 0x{frame_id:03X} is not the id of {message}")
    if dlc != kind_dlc:
        raise VectorError(
            f"{where}: dlc {dlc} is not the dlc of {message} ({kind_dlc})"
        )
    signals = entry.get("signals")
    if not isinstance(signals, dict):
        raise VectorError(f"{where}: missing 'signals'")
    spec = SIGNALS[kind]
    if set(signals) != set(spec):
        missing = sorted(set(spec) - set(signals))
        extra = sorted(set(signals) - set(spec))
        raise VectorError(f"{where}: signals missing {missing}, unknown {extra}")
    tree: dict[str, Any] = {}
    for sig, (path, ctype, lo, hi) in spec.items():
        value = signals[sig]
        if (
            not isinstance(value, int)
            or isinstance(value, bool)
            or not lo <= value <= hi
        ):
            raise VectorError(f"{where}: signal {sig} = {value!r} outside {lo}..{hi}")
        if ctype == "res":
            continue
        node_tree = tree
        *parents, leaf = path.split(".")
        for p in parents:
            node_tree = node_tree.setdefault(p, {})
        node_tree[leaf] = c_value(ctype, value)
    msg = c_initializer({"kind": enum, "node": f"{node}u", member: tree})
    return (
        f"    {{{c_string(entry['name'])},\n"
        f"     {c_frame(frame_id, dlc, data)},\n"
        f"     {msg}}},\n"
    )


def rejected_entry(where: str, entry: dict[str, Any]) -> str:
    frame_id, dlc, data = parse_frame(where, entry)
    cause = entry.get("cause")
    if cause not in CAUSES:
        raise VectorError(
            f"{where}: cause must be one of {sorted(CAUSES)}, got {cause!r}"
        )
    return f"    {{{c_string(entry['name'])}, {c_frame(frame_id, dlc, data)}, {CAUSES[cause]}}},\n"


def generate(path: str) -> str:
    try:
        with open(path, encoding="utf-8") as fh:
            doc = json.load(fh)
    except (OSError, json.JSONDecodeError) as exc:
        raise VectorError(f"{path}: {exc}") from exc
    if not isinstance(doc, dict) or "frames" not in doc or "rejected" not in doc:
        raise VectorError(f"{path}: expected an object with 'frames' and 'rejected'")
    seen: set[str] = set()
    out = [
        f"/* Generated by scripts/gen_can_vectors.py from {path}. Do not edit. */\n",
        "#ifndef LOCOMATA_CAN_VECTORS_H\n#define LOCOMATA_CAN_VECTORS_H\n\n",
        "#include <stdbool.h>\n#include <stddef.h>\n#include <stdint.h>\n\n",
        '#include "locomata/can_proto.h"\n\n',
        (
            "typedef struct {\n    const char *name;\n    lm_can_frame frame;\n"
            "    lm_msg msg;\n} can_vec_frame;\n\n"
        ),
        (
            "typedef struct {\n    const char *name;\n    lm_can_frame frame;\n"
            "    lm_can_reject cause;\n} can_vec_rejected;\n\n"
        ),
    ]
    for table, ctype, fn in (
        ("frames", "can_vec_frame", valid_entry),
        ("rejected", "can_vec_rejected", rejected_entry),
    ):
        entries = doc[table]
        if not isinstance(entries, list) or not entries:
            raise VectorError(f"{path}: '{table}' must be a non-empty list")
        cname = "CAN_VEC_" + table.upper()
        out.append(f"static const {ctype} {cname}[] = {{\n")
        for i, entry in enumerate(entries):
            where = f"{path}: {table}[{i}]"
            if not isinstance(entry, dict):
                raise VectorError(f"{where}: not an object")
            name = entry.get("name")
            if not isinstance(name, str) or not NAME_RE.match(name):
                raise VectorError(
                    f"{where}: name must be lower_snake_case, got {name!r}"
                )
            if name in seen:
                raise VectorError(f"{where}: duplicate name {name!r}")
            seen.add(name)
            out.append(fn(f"{where} ({name})", entry))
        out.append("};\n")
        out.append(f"#define {cname}_COUNT (sizeof {cname} / sizeof {cname}[0])\n\n")
    out.append("#endif /* LOCOMATA_CAN_VECTORS_H */\n")
    return "".join(out)


def main(argv: list[str]) -> int:
    if len(argv) != 2 or argv[1] in ("-h", "--help"):
        print(__doc__.strip(), file=sys.stderr)
        return 2
    try:
        sys.stdout.write(generate(argv[1]))
    except VectorError as exc:
        print(f"gen_can_vectors: error: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
