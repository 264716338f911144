"""The DBC (tools/locomata/data/locomata.dbc) against the C headers and the shared vectors.

The same vectors (tests/vectors/can.json) are decoded by the C codec in
tests/unit/test_can_codec.c; here they go through cantools with the DBC, so the two
decoders agree bit for bit.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import cantools
import pytest
from locomata import dbc

from tests.python.firmware_defs import CAN_VECTORS, INCLUDE, header_defines

ROOT = Path(__file__).resolve().parents[2]
VECTORS = CAN_VECTORS


def header_enum(name: str, prefix: str) -> dict[str, int]:
    """Enumerators ``PREFIXNAME = value`` of a firmware header, keyed without the prefix."""
    text = (INCLUDE / name).read_text(encoding="utf-8")
    return {
        m[1]: int(m[2]) for m in re.finditer(rf"\b{prefix}(\w+)\s*=\s*(-?\d+)", text)
    }


def table(message: str, signal: str) -> dict[int, str]:
    sig = dbc.database().get_message_by_name(message).get_signal_by_name(signal)
    assert sig.choices is not None, f"{message}.{signal} has no value table"
    return {int(k): str(v) for k, v in sig.choices.items()}


# --------------------------------------------------------------------------------------
# The DBC itself


def test_dbc_loads_with_strict_checking_from_package_data() -> None:
    db = dbc.database()
    assert len(db.messages) == 36
    # and straight from the file, as `cantools dump` would
    again = cantools.database.load_file(
        str(ROOT / "tools/locomata/data/locomata.dbc"), strict=True
    )
    assert [m.frame_id for m in again.messages] == [m.frame_id for m in db.messages]


def test_the_dbc_version_is_the_package_version() -> None:
    import tomllib

    import locomata

    meta = tomllib.loads((ROOT / "tools/pyproject.toml").read_text())["project"]
    assert meta["version"] == locomata.__version__
    assert dbc.database().version == f"locomata {locomata.__version__}"


def test_dbc_node_list_is_controller_eight_legs_and_the_operator() -> None:
    names = [n.name for n in dbc.database().nodes]
    assert names == ["CONTROLLER"] + [f"LEG_{i}" for i in range(1, 9)] + ["OPERATOR"]


def test_every_message_signal_and_node_has_a_comment() -> None:
    db = dbc.database()
    for node in db.nodes:
        assert node.comment, node.name
    for msg in db.messages:
        assert msg.comment, msg.name
        for sig in msg.signals:
            assert sig.comment, f"{msg.name}.{sig.name}"


def test_every_message_names_sender_and_receivers_as_the_frame_table_says() -> None:
    legs = {f"LEG_{i}" for i in range(1, 9)}
    everyone = {"CONTROLLER", "OPERATOR"} | legs
    for info in dbc.all_frames():
        msg = dbc.database().get_message_by_frame_id(info.frame_id)
        node_name = "CONTROLLER" if info.node == 0 else f"LEG_{info.node}"
        receivers = set().union(*(s.receivers for s in msg.signals))
        if info.kind == "CTRL_CMD":
            assert msg.senders == ["OPERATOR"] and receivers == {"CONTROLLER"}
        elif info.kind == "LEG_FB":
            assert msg.senders == [node_name] and receivers == {"CONTROLLER"}
        elif info.kind == "ACT_CMD":
            assert msg.senders == ["CONTROLLER"] and receivers == {node_name}
        else:  # FAULT, CTRL_STATUS, HEARTBEAT: to all
            assert msg.senders == [node_name]
            assert receivers == everyone - {node_name}, msg.name


def test_per_node_copies_of_a_message_have_identical_signals() -> None:
    by_kind: dict[str, list[Any]] = {}
    for msg in dbc.database().messages:
        kind = dbc.frame_info(msg.frame_id)
        assert kind is not None
        layout = [
            (
                s.name,
                s.start,
                s.length,
                s.is_signed,
                s.minimum,
                s.maximum,
                s.unit,
                s.choices,
            )
            for s in msg.signals
        ]
        by_kind.setdefault(kind.kind, []).append(layout)
    counts = {k: len(v) for k, v in by_kind.items()}
    assert counts == {
        "CTRL_CMD": 1,
        "FAULT": 9,
        "CTRL_STATUS": 1,
        "LEG_FB": 8,
        "ACT_CMD": 8,
        "HEARTBEAT": 9,
    }
    for kind, layouts in by_kind.items():
        assert all(layout == layouts[0] for layout in layouts), kind


def test_every_signal_is_little_endian_unscaled_and_has_a_range_or_a_table() -> None:
    for msg in dbc.database().messages:
        for sig in msg.signals:
            assert sig.byte_order == "little_endian", sig.name
            assert (sig.scale, sig.offset) == (1, 0), sig.name
            assert sig.choices or sig.maximum is not None, f"{msg.name}.{sig.name}"
            if sig.name.startswith("reserved"):
                assert sig.choices == {0: "ZERO"}, f"{msg.name}.{sig.name}"


def test_every_frame_bit_is_covered_by_exactly_one_signal() -> None:
    for msg in dbc.database().messages:
        bits = [b for s in msg.signals for b in range(s.start, s.start + s.length)]
        assert sorted(bits) == list(range(8 * msg.length)), msg.name


def test_angle_and_time_signals_carry_their_units() -> None:
    fb = dbc.database().get_message_by_name("LEG_FB_1")
    assert fb.get_signal_by_name("hip_mrad").unit == "mrad"
    assert fb.get_signal_by_name("knee_mrad").unit == "mrad"
    assert fb.get_signal_by_name("hip_mrad").is_signed
    cmd = dbc.database().get_message_by_name("CTRL_CMD")
    assert cmd.get_signal_by_name("cycle_time_ms").unit == "ms"


# --------------------------------------------------------------------------------------
# The DBC agrees with the C headers


def test_ids_and_dlcs_agree_with_can_proto_h() -> None:
    d = header_defines("can_proto.h")
    legs = range(1, d["LM_CAN_NODE_LEG_MAX"] + 1)
    expected: dict[int, tuple[str, int]] = {
        d["LM_CAN_ID_CTRL_CMD"]: ("CTRL_CMD", d["LM_CAN_DLC_CTRL_CMD"]),
        d["LM_CAN_ID_CTRL_STATUS"]: ("CTRL_STATUS", d["LM_CAN_DLC_CTRL_STATUS"]),
        d["LM_CAN_ID_FAULT_BASE"]: ("FAULT_CTRL", d["LM_CAN_DLC_FAULT"]),
        d["LM_CAN_ID_HEARTBEAT_BASE"]: ("HEARTBEAT_CTRL", d["LM_CAN_DLC_HEARTBEAT"]),
    }
    for n in legs:
        expected[d["LM_CAN_ID_FAULT_BASE"] + n] = (f"FAULT_{n}", d["LM_CAN_DLC_FAULT"])
        expected[d["LM_CAN_ID_LEG_FB_BASE"] + n] = (
            f"LEG_FB_{n}",
            d["LM_CAN_DLC_LEG_FB"],
        )
        expected[d["LM_CAN_ID_ACT_CMD_BASE"] + n] = (
            f"ACT_CMD_{n}",
            d["LM_CAN_DLC_ACT_CMD"],
        )
        expected[d["LM_CAN_ID_HEARTBEAT_BASE"] + n] = (
            f"HEARTBEAT_{n}",
            d["LM_CAN_DLC_HEARTBEAT"],
        )
    actual = {m.frame_id: (m.name, m.length) for m in dbc.database().messages}
    assert actual == expected


def test_cycle_times_agree_with_the_header_periods() -> None:
    d = header_defines("can_proto.h")
    periods_ms = {
        "LEG_FB": d["LM_CAN_LEG_FB_PERIOD_US"] // 1000,
        "ACT_CMD": d["LM_CAN_ACT_CMD_PERIOD_US"] // 1000,
        "CTRL_STATUS": d["LM_CAN_CTRL_STATUS_PERIOD_US"] // 1000,
        "HEARTBEAT": d["LM_CAN_HEARTBEAT_PERIOD_US"] // 1000,
    }
    for info in dbc.all_frames():
        msg = dbc.database().get_message_by_frame_id(info.frame_id)
        assert msg.cycle_time == periods_ms.get(info.kind), msg.name


def test_fault_code_table_and_valid_mask_agree_with_faults_h() -> None:
    codes = header_enum("faults.h", "LM_FAULT_")
    count = codes.pop("COUNT")
    codes.pop("NONE")
    assert table("FAULT_CTRL", "code") == {v: k for k, v in codes.items()}
    assert sorted(codes.values()) == list(range(1, count))
    mask = (1 << count) - 2
    assert header_defines("faults.h")["LM_FEEDBACK_TIMEOUT_US"] == 100000
    for name in ("FAULT_CTRL", "HEARTBEAT_3"):
        sig = (
            dbc.database().get_message_by_name(name).get_signal_by_name("active_faults")
        )
        assert sig.dbc is not None
        assert sig.dbc.attributes["LmValidMask"].value == mask
        assert sig.maximum == mask


def test_enum_value_tables_agree_with_the_c_enums() -> None:
    joint = header_enum("leg.h", "LM_JOINT_")
    assert table("ACT_CMD_1", "hip") == {v: k for k, v in joint.items()}
    assert table("LEG_FB_1", "knee_state") == {v: k for k, v in joint.items()}
    kinds = header_enum("controller.h", "LM_CTRL_")
    assert table("CTRL_CMD", "controller") == {v: k for k, v in kinds.items()}
    commands = header_enum("can_proto.h", "LM_CAN_CMD_")
    assert table("CTRL_CMD", "command") == {v: k for k, v in commands.items()}
    states = header_enum("can_proto.h", "LM_CAN_CTRL_")
    assert table("CTRL_STATUS", "state") == {v: k for k, v in states.items()}
    nodes = header_enum("can_proto.h", "LM_CAN_NODE_")
    nodes = {
        k: v
        for k, v in nodes.items()
        if k in ("BOOT", "OPERATIONAL", "STOPPED", "SAFE")
    }
    assert table("HEARTBEAT_CTRL", "state") == {v: k for k, v in nodes.items()}
    assert table("FAULT_4", "node_state") == {v: k for k, v in nodes.items()}


# --------------------------------------------------------------------------------------
# The shared vectors


def vector_id(v: dict[str, Any]) -> str:
    return str(v["name"])


@pytest.mark.parametrize("vec", VECTORS["frames"], ids=vector_id)
def test_vector_decodes_through_cantools_to_its_listed_signals(
    vec: dict[str, Any],
) -> None:
    frame_id = int(vec["id"], 16)
    data = bytes.fromhex(vec["data"])
    assert len(data) == vec["dlc"]
    decoded = dbc.decode_frame(frame_id, data)
    assert decoded.info.message == vec["message"]
    assert decoded.info.node == vec["node"]
    assert decoded.signals == vec["signals"]
    # the same through plain cantools, without this module's checks
    raw = dbc.database().decode_message(frame_id, data, decode_choices=False)
    assert raw == vec["signals"]


@pytest.mark.parametrize("vec", VECTORS["frames"], ids=vector_id)
def test_vector_signals_encode_through_cantools_to_its_bytes(
    vec: dict[str, Any],
) -> None:
    msg = dbc.database().get_message_by_name(vec["message"])
    assert msg.encode(vec["signals"], strict=True).hex() == vec["data"]
    frame_id, data = dbc.encode_frame(vec["message"], vec["signals"])
    assert (frame_id, data.hex()) == (int(vec["id"], 16), vec["data"])


@pytest.mark.parametrize("vec", VECTORS["rejected"], ids=vector_id)
def test_rejected_vector_is_rejected_with_its_cause(vec: dict[str, Any]) -> None:
    with pytest.raises(dbc.FrameRejected) as err:
        dbc.decode_frame(int(vec["id"], 16), bytes.fromhex(vec["data"]))
    assert err.value.cause == vec["cause"]
    assert err.value.signal == vec.get("field")
    assert f"0x{int(vec['id'], 16):03X}" in str(err.value)


def test_vectors_cover_every_message_kind_and_every_cause() -> None:
    kinds = {dbc._parse_name(v["message"])[0] for v in VECTORS["frames"]}
    assert kinds == set(dbc.KINDS)
    assert {v["cause"] for v in VECTORS["rejected"]} == {
        "length",
        "unknown_id",
        "range",
    }
    names = [v["name"] for v in VECTORS["frames"] + VECTORS["rejected"]]
    assert len(names) == len(set(names))


# --------------------------------------------------------------------------------------
# Helpers for the other tools


def test_frame_info_maps_ids_to_message_kind_and_leg() -> None:
    info = dbc.frame_info(0x183)
    assert info is not None
    assert (info.message, info.kind, info.node, info.leg, info.dlc) == (
        "LEG_FB_3",
        "LEG_FB",
        3,
        3,
        8,
    )
    hb = dbc.frame_info(0x700)
    assert hb is not None
    assert (hb.message, hb.kind, hb.node, hb.leg) == (
        "HEARTBEAT_CTRL",
        "HEARTBEAT",
        0,
        None,
    )
    act = dbc.frame_info(0x208)
    assert act is not None and (act.kind, act.leg, act.dlc) == ("ACT_CMD", 8, 2)
    status = dbc.frame_info(0x180)
    assert status is not None and status.kind == "CTRL_STATUS"
    for unknown in (0x000, 0x189, 0x200, 0x209, 0x7FF, 0x800):
        assert dbc.frame_info(unknown) is None
    assert dbc.message_info("FAULT", 0).frame_id == 0x080
    assert dbc.message_info("ACT_CMD", 4).frame_id == 0x204
    with pytest.raises(ValueError, match="no LEG_FB message for node 0"):
        dbc.message_info("LEG_FB", 0)


def test_decoded_frame_names_enum_values_from_the_value_tables() -> None:
    frame = dbc.decode_frame(0x183, bytes.fromhex("0f015e012003ff00"))
    assert frame.choice("hip_state") == "FORWARD"
    assert frame.choice("h1") is None  # no table for a plain bit
    assert dbc.choice_name("FAULT_CTRL", "code", 11) == "COMMAND_TIMEOUT"


def test_encode_frame_fills_reserved_signals_and_validates_like_decode() -> None:
    assert dbc.encode_frame("ACT_CMD_3", {"hip": 1, "knee": 1, "seq": 9}) == (
        0x203,
        b"\x05\x09",
    )
    with pytest.raises(dbc.FrameRejected, match="signal hip = 3") as err:
        dbc.encode_frame("ACT_CMD_3", {"hip": 3, "knee": 1, "seq": 9})
    assert (err.value.cause, err.value.signal) == ("range", "hip")
    with pytest.raises(dbc.FrameRejected, match="cycle_time_ms = 0 in SET_CYCLE"):
        dbc.encode_frame(
            "CTRL_CMD",
            {"command": 5, "gait_id": 0, "controller": 0, "cycle_time_ms": 0},
        )
    with pytest.raises(ValueError, match="missing signal"):
        dbc.encode_frame("ACT_CMD_3", {"hip": 1})
    with pytest.raises(ValueError, match="unknown signal"):
        dbc.encode_frame("ACT_CMD_3", {"hip": 1, "knee": 1, "seq": 9, "speed": 2})


def test_decode_frame_error_names_frame_and_dlc() -> None:
    with pytest.raises(
        dbc.FrameRejected, match=r"frame 0x201: ACT_CMD_1 needs dlc 2, got 3"
    ):
        dbc.decode_frame(0x201, b"\x02\x00\x00")
    with pytest.raises(dbc.FrameRejected, match=r"frame 0x800: identifier not in"):
        dbc.decode_frame(0x800, b"")


# --------------------------------------------------------------------------------------
# docs/can_protocol.md shows only frames the vectors check


def test_every_candump_example_in_the_docs_is_a_shared_vector() -> None:
    text = (ROOT / "docs" / "can_protocol.md").read_text(encoding="utf-8")
    valid = {(v["id"].upper(), v["data"]) for v in VECTORS["frames"]}
    rejected = {(v["id"].upper(), v["data"]): v["cause"] for v in VECTORS["rejected"]}
    # Lines of `cantools decode` output (" :: ") are an example's output: test_docs.py checks
    # them against a real run of cantools on tests/data/crawl_small.log.
    logged = re.findall(
        r"^\(\d+\.\d+\) vcan0 ([0-9A-F]{3})#([0-9a-f]*)\s(?!.*::)", text, re.MULTILINE
    )
    assert len(logged) >= 20
    for frame_id, data in logged:
        assert (f"0X{frame_id}", data) in valid, f"{frame_id}#{data}"
        dbc.decode_frame(int(frame_id, 16), bytes.fromhex(data))
    shown_bad = re.findall(
        r"^vcan0 ([0-9A-F]{3})#([0-9a-f]*)\s.*-> (\w+)", text, re.MULTILINE
    )
    assert len(shown_bad) >= 5
    for frame_id, data, cause in shown_bad:
        assert rejected.get((f"0X{frame_id}", data)) == cause, f"{frame_id}#{data}"


# --------------------------------------------------------------------------------------
# scripts/gen_can_vectors.py: what the C side is built from


def run_generator(path: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "gen_can_vectors.py"), str(path)],
        capture_output=True,
        text=True,
        check=False,
    )


def test_generator_turns_every_vector_into_a_c_initializer() -> None:
    out = run_generator(ROOT / "tests" / "vectors" / "can.json")
    assert out.returncode == 0, out.stderr
    for vec in VECTORS["frames"] + VECTORS["rejected"]:
        assert f'"{vec["name"]}"' in out.stdout
    assert ".hip_mrad = INT16_MIN" in out.stdout


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"data": "3302"}, "data has 2 bytes but dlc is 8"),
        ({"id": "0x182"}, "id 0x182 is not the id of LEG_FB_1"),
        ({"signals": {"h1": 1}}, "signals missing"),
        ({"message": "LEG_FB_9"}, "unknown message 'LEG_FB_9'"),
    ],
)
def test_generator_names_the_vector_and_field_of_a_bad_entry(
    tmp_path: Path, change: dict[str, Any], message: str
) -> None:
    doc = json.loads(json.dumps(VECTORS))
    entry = next(v for v in doc["frames"] if v["name"] == "leg_fb_1_support")
    entry.update(change)
    path = tmp_path / "can.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    out = run_generator(path)
    assert out.returncode == 1
    assert "leg_fb_1_support" in out.stderr
    assert message in out.stderr
