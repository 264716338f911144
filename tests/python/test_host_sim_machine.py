"""The machine is data: machines/quadruped.json describes it (geometry, masses, joint limits,
actuator speeds, h-bit angles, legs and their placement); host_sim has it built in and reads
another with --machine FILE.  These tests check that the file is what the simulator runs, that
a changed description changes the machine (and nothing else is needed for it), that the leg
count comes from the description, and that a bad description gets an error naming the file
and the field."""

from __future__ import annotations

import copy
import json
import subprocess
from pathlib import Path
from typing import Any

import pytest

from tests.python.host_sim_binary import built

ROOT = Path(__file__).resolve().parents[2]
HOST_SIM = ROOT / "host_sim" / "host_sim"
QUADRUPED = ROOT / "machines" / "quadruped.json"

#: unit suffixes of the description's numeric keys (SI; docs/simulator.md)
UNITS = (
    "_m",
    "_kg",
    "_s",
    "_rad",
    "_radps",
    "_radps2",
    "_nm",
    "_n_per_m",
    "_ns_per_m",
    "_per_s",
)
#: dimensionless numbers: no suffix but their symbol (a count of legs: its noun)
DIMENSIONLESS = {"foot.friction_mu", "min_support_legs"}


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(built()), "--no-progress", *args],
        capture_output=True,
        text=True,
        check=False,
        timeout=300,
    )


def quadruped() -> dict[str, Any]:
    data: dict[str, Any] = json.loads(QUADRUPED.read_text())
    return data


def write(tmp_path: Path, data: object, name: str = "m.json") -> Path:
    p = tmp_path / name
    p.write_text(json.dumps(data, indent=2))
    return p


def numeric_keys(obj: Any, path: str = "") -> list[tuple[str, float]]:
    out: list[tuple[str, float]] = []
    if isinstance(obj, dict):
        for k, v in obj.items():
            out += numeric_keys(v, f"{path}.{k}" if path else k)
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            out += numeric_keys(v, f"{path}[{i}]")
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
        out.append((path, float(obj)))
    return out


def test_the_description_is_plain_json_with_si_units_in_every_numeric_key() -> None:
    data = quadruped()
    keys = numeric_keys(data)
    assert len(keys) > 40
    for path, _ in keys:
        assert path.endswith(UNITS) or path in DIMENSIONLESS, (
            f"{path}: no SI unit suffix"
        )
    # four legs, mounted symmetrically: left/right mirror, fore/hind mirror
    legs = data["legs"]
    assert [leg["name"] for leg in legs] == ["LF", "RF", "LH", "RH"]
    assert [(leg["hip_x_m"], leg["hip_y_m"]) for leg in legs] == [
        (0.25, 0.30),
        (0.25, -0.30),
        (-0.25, 0.30),
        (-0.25, -0.30),
    ]


def test_the_built_in_machine_is_the_file(tmp_path: Path) -> None:
    # the same log byte for byte from the built-in description and from the file itself
    a, b = tmp_path / "a.log", tmp_path / "b.log"
    ra = run("--duration", "5", "--json", "--log", str(a))
    rb = run("--duration", "5", "--json", "--log", str(b), "--machine", str(QUADRUPED))
    assert ra.returncode == 0 and rb.returncode == 0, ra.stderr + rb.stderr
    assert a.read_bytes() == b.read_bytes()
    sa, sb = json.loads(ra.stdout), json.loads(rb.stdout)
    assert sa["machine"] == sb["machine"] == "quadruped"
    assert sa["machine_file"] == "machines/quadruped.json"
    assert sb["machine_file"] == str(QUADRUPED)
    assert sa["distance_m"] == sb["distance_m"]


def test_the_stride_follows_the_descriptions_leg_length_and_h_bit_angles(
    tmp_path: Path,
) -> None:
    # stride = L (tan h3 - tan h1) with L = thigh + shank (docs/simulator.md)
    import math

    data = quadruped()
    data["thigh"]["length_m"] = 0.30
    data["hip"]["h3_rad"] = 0.35
    s = json.loads(
        run("--duration", "1", "--json", "--machine", str(write(tmp_path, data))).stdout
    )
    assert s["stride_m"] == pytest.approx(
        0.55 * (math.tan(0.35) - math.tan(-0.40)), rel=1e-12
    )
    default = json.loads(run("--duration", "1", "--json").stdout)
    assert default["stride_m"] == pytest.approx(
        0.5 * (math.tan(0.40) - math.tan(-0.40))
    )


def test_a_heavier_torso_changes_the_walk_but_not_the_commanded_gait(
    tmp_path: Path,
) -> None:
    data = quadruped()
    data["torso"]["mass_kg"] = 4.0
    p = write(tmp_path, data)
    s = json.loads(run("--duration", "6", "--json", "--machine", str(p)).stdout)
    d = json.loads(run("--duration", "6", "--json").stdout)
    assert s["commanded_matrix"] == d["commanded_matrix"]
    assert s["distance_m"] != d["distance_m"]


def test_the_leg_count_is_the_descriptions(tmp_path: Path) -> None:
    # a six-legged description: two more legs mid-body; the catalog's gaits have four legs,
    # so host_sim says so (the machine is read, its leg count used)
    data = quadruped()
    data["name"] = "hexapod_sketch"
    data["legs"] = [
        {"name": "L1", "hip_x_m": 0.25, "hip_y_m": 0.30},
        {"name": "R1", "hip_x_m": 0.25, "hip_y_m": -0.30},
        {"name": "L2", "hip_x_m": 0.0, "hip_y_m": 0.30},
        {"name": "R2", "hip_x_m": 0.0, "hip_y_m": -0.30},
        {"name": "L3", "hip_x_m": -0.25, "hip_y_m": 0.30},
        {"name": "R3", "hip_x_m": -0.25, "hip_y_m": -0.30},
    ]
    hexapod = write(tmp_path, data, "hexapod.json")
    proc = run("--duration", "1", "--machine", str(hexapod), "--gait", "crawl")
    assert proc.returncode == 2
    assert (
        f"gait 'crawl' has 4 legs; the machine 'hexapod_sketch' has 6 (host_sim --list-gaits "
        f"--machine {hexapod} lists the catalog gaits it walks)" in proc.stderr
    )
    # with a six-legged gait it walks, and nothing but the two files says "six": a wave gait
    # lifting one leg at a time (L3 L2 L1 R3 R2 R1), beta = 11/12
    rows = []
    for leg in (4, 2, 0, 5, 3, 1):
        rows += ["000000", "".join("1" if i == leg else "0" for i in range(6))]
    gait = write(tmp_path, {"matrix": rows, "durations": [1] * 12}, "wave.json")
    s = json.loads(
        run(
            "--json",
            "--machine",
            str(hexapod),
            "--gait-file",
            str(gait),
            "--controller",
            "async",
            "--duration",
            "20",
        ).stdout
    )
    assert s["machine"] == "hexapod_sketch" and s["legs"] == 6
    assert s["hip_speed_scale"] == [1.0] * 6
    assert s["faults"] == [] and s["fell"] is False
    assert s["min_stability_margin_m"] > 0.05  # five feet down at any time
    # the canonical form of the same table (Definition 4), walked as commanded
    assert sorted(s["commanded_matrix"]) == sorted(rows)
    assert s["observed_matrix"] == s["commanded_matrix"]
    assert s["observed_matches_commanded"] is True
    assert s["distance_m"] > 1.0
    # --hip-speed-scale names legs of the machine: leg 6 exists on it, not on the quadruped
    proc = run("--hip-speed-scale", "6:1.1", "--duration", "1")
    assert proc.returncode == 2 and "leg '6' is not 1..4" in proc.stderr


def _without(data: dict[str, Any], group: str, key: str) -> dict[str, Any]:
    d = copy.deepcopy(data)
    del d[group][key]
    return d


def _without_top(data: dict[str, Any], key: str) -> dict[str, Any]:
    d = copy.deepcopy(data)
    del d[key]
    return d


def _with(
    data: dict[str, Any], group: str | None, key: str, value: object
) -> dict[str, Any]:
    d = copy.deepcopy(data)
    (d[group] if group else d)[key] = value
    return d


BAD: list[tuple[str, Any, str]] = [
    ("missing", lambda q: _without(q, "hip", "h1_rad"), "field 'hip.h1_rad': missing"),
    (
        "string",
        lambda q: _with(q, "knee", "speed_radps", "12"),
        "field 'knee.speed_radps': expected a number",
    ),
    (
        "negative",
        lambda q: _with(q, "torso", "mass_kg", -3),
        "field 'torso.mass_kg': -3 must be > 0",
    ),
    (
        "typo",
        lambda q: _with(q, "foot", "radius_mm", 25),
        "field 'foot.radius_mm': unknown field",
    ),
    ("top typo", lambda q: _with(q, None, "hold_gain", 1), "unknown field 'hold_gain'"),
    (
        "order",
        lambda q: _with(q, "hip", "h1_rad", 0.5),
        "forward_limit_rad < swing_rest_rad < h1_rad < h3_rad",
    ),
    (
        "no legs",
        lambda q: _with(q, None, "legs", []),
        "field 'legs': 0 legs; a machine has 1..8",
    ),
    (
        "leg field",
        lambda q: _with(q, None, "legs", [{"name": "LF", "hip_x_m": 0.25}]),
        "field 'legs[0].hip_y_m': missing",
    ),
    ("group", lambda q: _with(q, None, "cam", 3), "field 'cam': expected an object"),
    (
        "support fraction",
        lambda q: _with(q, None, "min_support_legs", 2.5),
        "field 'min_support_legs': 2.5 must be a whole number of legs, 0..4",
    ),
    (
        "support over legs",
        lambda q: _with(q, None, "min_support_legs", 5),
        "field 'min_support_legs': 5 must be a whole number of legs, 0..4",
    ),
    (
        "support missing",
        lambda q: _without_top(q, "min_support_legs"),
        "field 'min_support_legs': missing",
    ),
]


@pytest.mark.parametrize(("case", "edit", "expected"), BAD, ids=[b[0] for b in BAD])
def test_a_bad_description_exits_2_naming_the_file_and_the_field(
    tmp_path: Path, case: str, edit: Any, expected: str
) -> None:
    p = write(tmp_path, edit(quadruped()))
    proc = run("--machine", str(p), "--duration", "1")
    assert proc.returncode == 2, proc.stderr
    assert f"--machine {p}: " in proc.stderr
    assert expected in proc.stderr


def test_invalid_json_and_a_missing_file_are_named(tmp_path: Path) -> None:
    p = tmp_path / "broken.json"
    p.write_text('{\n  "name": "x",\n  "legs": [,\n}')
    proc = run("--machine", str(p))
    assert proc.returncode == 2
    assert f"--machine {p}: line 3: not valid JSON" in proc.stderr
    proc = run("--machine", "/nonexistent/robot.json")
    assert proc.returncode == 2
    assert "--machine /nonexistent/robot.json: cannot open" in proc.stderr


def test_a_repeated_key_a_nul_byte_and_a_huge_file_are_named(tmp_path: Path) -> None:
    # The same reader as gait files (sim_jsonfile.c): cJSON would keep both members of a
    # repeated key and use the first, silently.
    text = (ROOT / "machines" / "quadruped.json").read_text()
    p = tmp_path / "twice.json"
    p.write_text(
        text.replace('"torque_nm": 6.0', '"torque_nm": 6.0, "torque_nm": 1.0', 1)
    )
    proc = run("--machine", str(p))
    assert proc.returncode == 2
    assert f"--machine {p}: key 'torque_nm' appears more than once" in proc.stderr
    p.write_bytes(b'{"name": "x\x00"}')
    proc = run("--machine", str(p))
    assert proc.returncode == 2
    assert f"--machine {p}: contains a NUL byte" in proc.stderr
    p.write_bytes(b" " * (1 << 20) + b"{}")
    proc = run("--machine", str(p))
    assert proc.returncode == 2
    assert (
        f"--machine {p}: larger than 1048576 bytes: not a machine description"
        in proc.stderr
    )


def test_a_machine_error_under_json_is_a_json_error_object(tmp_path: Path) -> None:
    p = write(tmp_path, _without(quadruped(), "knee", "torque_nm"))
    proc = run("--json", "--machine", str(p))
    assert proc.returncode == 2
    err = json.loads(proc.stdout)
    assert err["error"] == f"--machine {p}: field 'knee.torque_nm': missing"
    assert err["error"] in proc.stderr


def test_min_support_legs_is_what_the_machine_stands_on(tmp_path: Path) -> None:
    # 3 (both machines): the trot's rows have two feet down: refused before the walk, naming
    # the row; the crawl's worst row has three: it walks
    proc = run("--gait", "trot", "--duration", "1")
    assert proc.returncode == 2
    assert (
        "gait 'trot' refused: row 0 0110 has 2 feet down; the machine 'quadruped' walks "
        "statically and stands on at least 3"
    ) in proc.stderr
    listed = json.loads(run("--list-gaits", "--json").stdout)
    by_name = {g["name"]: g for g in listed}
    assert by_name["crawl"]["controllers"] == ["sync", "async", "async_robust"]
    assert by_name["trot"]["controllers"] == []
    assert "2 feet down" in by_name["trot"]["refused"]["sync"]
    # 4 refuses the crawl too (one leg up at a time leaves three)
    data = quadruped()
    data["min_support_legs"] = 4
    proc = run("--duration", "1", "--machine", str(write(tmp_path, data, "four.json")))
    assert proc.returncode == 2 and "row 1 0001 has 3 feet down" in proc.stderr
    # 0 checks nothing: the controller node takes the trot (and the machine, which has no
    # dynamic balance, falls: what min_support_legs = 3 is there to prevent)
    data["min_support_legs"] = 0
    s = json.loads(
        run(
            "--gait",
            "trot",
            "--duration",
            "4",
            "--json",
            "--machine",
            str(write(tmp_path, data, "zero.json")),
        ).stdout
    )
    assert s["gait"] == "trot" and s["fell"] is True
