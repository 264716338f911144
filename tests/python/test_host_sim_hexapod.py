"""host_sim's hexapod (issue 11): the built-in machines (`--machine quadruped|hexapod`), the
geometry docs/simulator.md derives for it, `--list-gaits --machine`, and the refusals a
controller makes before the walk, with the firmware's own reasons (lm_comb_why, lm_async_init).

The five hexapod gaits of issue 11 are written here as gait files (the matrices that
`locomata theory convert` gives for them), so the tests do not depend on the catalog ids."""

from __future__ import annotations

import itertools
import json
import math
import subprocess
from functools import cache
from pathlib import Path
from typing import Any

import pytest

from tests.python.host_sim_binary import built

ROOT = Path(__file__).resolve().parents[2]

#: issue 11's gaits (legs 1 L1, 2 R1, 3 L2, 4 R2, 5 L3, 6 R3; leg 1 leftmost), canonical
#: matrices from `locomata theory convert --beta B,... --phi ... --json`
HEXAPOD_GAITS: dict[str, list[str]] = {
    "wave": [
        "000000",
        "000001",
        "000000",
        "000100",
        "000000",
        "010000",
        "000000",
        "000010",
        "000000",
        "001000",
        "000000",
        "100000",
    ],
    "wave_singular": ["000001", "000100", "010000", "000010", "001000", "100000"],
    "ripple": [
        "000100",
        "000110",
        "000010",
        "010010",
        "010000",
        "011000",
        "001000",
        "001001",
        "000001",
        "100001",
        "100000",
        "100100",
    ],
    "tetrapod": ["000110", "011000", "100001"],
    "tripod": ["011001", "100110"],
}


def run(
    *args: str, cwd: Path = ROOT, timeout: float = 300
) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(built()), "--no-progress", *args],
        check=False,
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def gait_file(tmp: Path, name: str) -> Path:
    rows = HEXAPOD_GAITS[name]
    p = tmp / f"{name}.json"
    p.write_text(json.dumps({"matrix": rows, "durations": [1] * len(rows)}))
    return p


@cache
def machine(name: str) -> dict[str, Any]:
    data = json.loads((ROOT / "machines" / f"{name}.json").read_text())
    assert isinstance(data, dict)
    return data


# ---- the machine and its geometry -----------------------------------------------------


def test_hexapod_legs_are_numbered_front_to_back_odd_left() -> None:
    legs = machine("hexapod")["legs"]
    assert [leg["name"] for leg in legs] == ["L1", "R1", "L2", "R2", "L3", "R3"]
    for i, leg in enumerate(legs):
        # odd leg numbers (i even) on the left
        assert (leg["hip_y_m"] > 0) == (i % 2 == 0)
    xs = [leg["hip_x_m"] for leg in legs]
    assert xs[0] == xs[1] > xs[2] == xs[3] > xs[4] == xs[5]


def stride_reach(m: dict[str, Any]) -> tuple[float, float, float]:
    """(forward, rearward) horizontal reach of a foot from its hip over the support stroke
    h1..h3 on the level cam path (L tan theta), and the same at the mechanical stops."""
    length = m["thigh"]["length_m"] + m["shank"]["length_m"]
    fwd = length * math.tan(-m["hip"]["h1_rad"])
    rear = length * math.tan(m["hip"]["h3_rad"])
    stops = length * (
        math.tan(-m["hip"]["forward_limit_rad"]) + math.tan(m["hip"]["rear_limit_rad"])
    )
    return fwd, rear, stops


def test_neighbouring_feet_never_meet_even_at_the_stops() -> None:
    # docs/simulator.md "The hexapod": hips 0.65 m apart; a foot reaches 0.211 m ahead and
    # behind its hip over the stroke, 0.223 / 0.261 m at the stops; feet are 25 mm spheres
    m = machine("hexapod")
    fwd, rear, stops = stride_reach(m)
    r = m["foot"]["radius_m"]
    spacing = m["legs"][0]["hip_x_m"] - m["legs"][2]["hip_x_m"]
    assert spacing == pytest.approx(m["legs"][2]["hip_x_m"] - m["legs"][4]["hip_x_m"])
    assert spacing - (fwd + rear) - 2 * r == pytest.approx(0.1772, abs=5e-4)
    assert spacing - stops - 2 * r == pytest.approx(0.1164, abs=5e-4)


def tripod_margin(m: dict[str, Any], d: float) -> float:
    """Static margin of the centre of the hips' rectangle in the tripod's triangle L1 R2 L3,
    its three feet at d forward of their hips (they move together)."""
    legs = m["legs"]
    pts = [(legs[i]["hip_x_m"] + d, legs[i]["hip_y_m"]) for i in (0, 3, 4)]
    best = math.inf
    for (ax, ay), (bx, by) in zip(pts, pts[1:] + pts[:1], strict=True):
        # distance from (0, 0) to the line through a and b
        best = min(best, abs(ax * by - ay * bx) / math.hypot(bx - ax, by - ay))
    return best


def test_the_tripods_triangle_holds_the_centre_of_mass_by_77_mm() -> None:
    # the worst point of the stride is either end (d = +-0.211 m); the margin there is the
    # gap between the strokes times w / sqrt(s^2 + 4 w^2): 227 mm x 0.3 / 0.885
    m = machine("hexapod")
    fwd, rear, _ = stride_reach(m)
    worst = min(
        tripod_margin(m, d)
        for d in [fwd * k / 50 - rear * (50 - k) / 50 for k in range(51)]
    )
    assert worst == pytest.approx(0.0771, abs=5e-4)
    # mid-stroke the diagonals are furthest: w s / sqrt(s^2 + 4 w^2) = 0.220 m
    assert tripod_margin(m, 0.0) == pytest.approx(0.2204, abs=5e-4)


def test_the_hexapod_shares_the_quadrupeds_legs() -> None:
    q, h = machine("quadruped"), machine("hexapod")
    for group in ("thigh", "shank", "foot", "hip"):
        assert h[group] == q[group], group
    # but its locked knees hold with a 5 N*m brake: the tripod's middle leg carries half the
    # weight, 3.0 N*m on its knee at the end of the stroke (docs/simulator.md, "The hexapod")
    assert {k: v for k, v in h["knee"].items() if k != "hold_torque_nm"} == {
        k: v for k, v in q["knee"].items() if k != "hold_torque_nm"
    }
    assert q["knee"]["hold_torque_nm"] == q["knee"]["torque_nm"] == 2.5
    assert h["knee"]["hold_torque_nm"] == 5.0
    weight = 9.81 * (
        h["torso"]["mass_kg"]
        + 6 * sum(h[g]["mass_kg"] for g in ("thigh", "shank", "foot"))
    )
    reach = h["shank"]["length_m"] + (
        h["thigh"]["length_m"] + h["shank"]["length_m"]
    ) * (1 / math.cos(0.4) - 1)
    middle_knee_nm = weight / 2 * reach * math.sin(0.4)
    assert middle_knee_nm == pytest.approx(3.0, abs=0.05)
    assert h["knee"]["torque_nm"] < middle_knee_nm < h["knee"]["hold_torque_nm"]
    # and the foot's lift fades over 30 mrad, not 10: three feet land at once at up to 1.8x
    # the crawl's support speed (docs/simulator.md, "The hexapod")
    assert {k: v for k, v in h["cam"].items() if k != "lift_fade_hip_rad"} == {
        k: v for k, v in q["cam"].items() if k != "lift_fade_hip_rad"
    }
    assert (q["cam"]["lift_fade_hip_rad"], h["cam"]["lift_fade_hip_rad"]) == (
        0.01,
        0.03,
    )
    assert h["hold_gain_per_s"] == q["hold_gain_per_s"]
    assert h["torso"]["length_m"] == 1.4 and h["torso"]["mass_kg"] == 4.5


# ---- --machine NAME -------------------------------------------------------------------


def test_machine_names_are_built_in_and_the_same_as_their_files(tmp_path: Path) -> None:
    g = gait_file(tmp_path, "ripple")
    logs = {}
    for arg, cwd in (("hexapod", Path("/")), ("machines/hexapod.json", ROOT)):
        log = tmp_path / f"{arg.replace('/', '_')}.log"
        proc = run(
            "--machine", arg, "--gait-file", str(g), "--duration", "2", "--json",
            "--log", str(log), cwd=cwd,
        )  # fmt: skip
        assert proc.returncode == 0, proc.stderr
        s = json.loads(proc.stdout)
        assert s["machine"] == "hexapod" and s["legs"] == 6
        assert s["machine_file"] == "machines/hexapod.json" or arg != "hexapod"
        logs[arg] = log.read_bytes()
    assert logs["hexapod"] == logs["machines/hexapod.json"]


def test_machine_quadruped_is_the_default(tmp_path: Path) -> None:
    a, b = tmp_path / "a.log", tmp_path / "b.log"
    pa = run("--duration", "3", "--log", str(a), "--json")
    pb = run("--machine", "quadruped", "--duration", "3", "--log", str(b), "--json")
    assert pa.returncode == pb.returncode == 0
    assert a.read_bytes() == b.read_bytes()
    for p in (pa, pb):
        s = json.loads(p.stdout)
        assert (
            s["machine"] == "quadruped"
            and s["machine_file"] == "machines/quadruped.json"
        )


def test_an_unknown_machine_name_lists_the_built_in_ones() -> None:
    proc = run("--machine", "octopod", "--duration", "1")
    assert proc.returncode == 2
    assert proc.stderr.strip() == (
        "host_sim: --machine octopod: cannot open: No such file or directory "
        "(not a built-in machine either: quadruped, hexapod)"
    )


def test_a_catalog_gait_with_another_leg_count_names_both() -> None:
    proc = run("--machine", "hexapod", "--gait", "crawl", "--duration", "1")
    assert proc.returncode == 2
    assert (
        "gait 'crawl' has 4 legs; the machine 'hexapod' has 6 (host_sim --list-gaits "
        "--machine hexapod lists the catalog gaits it walks)" in proc.stderr
    )


def test_a_gait_file_with_another_leg_count_names_both(tmp_path: Path) -> None:
    g = gait_file(tmp_path, "tripod")
    proc = run("--gait-file", str(g), "--duration", "1")
    assert proc.returncode == 2
    # the file's table is the catalog's tripod, and host_sim names it so
    assert (
        "gait 'hexapod_tripod' has 6 legs; the machine 'quadruped' has 4" in proc.stderr
    )
    p = tmp_path / "other.json"
    p.write_text(json.dumps({"matrix": ["011001", "100110"], "durations": [1, 2]}))
    proc = run("--gait-file", str(p), "--duration", "1")
    assert proc.returncode == 2
    assert f"gait '{p}' has 6 legs; the machine 'quadruped' has 4" in proc.stderr


# ---- --list-gaits --machine -----------------------------------------------------------


def list_gaits(*args: str) -> list[dict[str, Any]]:
    proc = run("--list-gaits", "--json", *args)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert isinstance(data, list)
    return data


def test_list_gaits_lists_only_the_machines_leg_count() -> None:
    quad = list_gaits()
    assert quad == list_gaits("--machine", "quadruped")
    assert quad and all(g["legs"] == 4 for g in quad)
    hexa = list_gaits("--machine", "hexapod")
    assert all(g["legs"] == 6 for g in hexa)
    assert not {g["name"] for g in quad} & {g["name"] for g in hexa}
    # the text form says which machine and lists the same gaits
    text = run("--list-gaits", "--machine", "hexapod").stdout.splitlines()
    assert text[0] == "gaits of the 6-legged machine 'hexapod'"
    assert len(text) == 2 + len(hexa)


def dynamic_quadruped(tmp: Path) -> Path:
    """The quadruped with min_support_legs 0: it stands on any row, so what remains are the
    controllers' own refusals (the real one refuses rows of fewer than three feet down)."""
    data = dict(machine("quadruped"), min_support_legs=0)
    p = tmp / "dynamic.json"
    p.write_text(json.dumps(data))
    return p


def test_list_gaits_says_which_controllers_take_each_gait_and_why_not(
    tmp_path: Path,
) -> None:
    real = {g["name"]: g for g in list_gaits()}
    # the quadruped stands on three feet at least: no controller for the trot or the walk
    assert real["trot"]["controllers"] == real["walk"]["controllers"] == []
    assert "0110 has 2 feet down" in real["trot"]["refused"]["sync"]
    by_name = {
        g["name"]: g for g in list_gaits("--machine", str(dynamic_quadruped(tmp_path)))
    }
    crawl, trot, walk = by_name["crawl"], by_name["trot"], by_name["walk"]
    # the crawl: connected, not Markov (Fig. 1; the paper's sentence on the combinational
    # controller); the trot (6): Markov, singular; Muybridge's walk: connected and Markov
    assert (crawl["connected"], crawl["markov"]) == (True, False)
    assert crawl["controllers"] == ["sync", "async", "async_robust"]
    assert crawl["refused"]["combinational"].startswith(
        "it is not Markov (Definition 15): state 0000 has two predecessors, 1000 and 0001"
    )
    assert (trot["connected"], trot["markov"]) == (False, True)
    assert trot["controllers"] == ["sync", "combinational"]
    assert set(trot["refused"]) == {"async", "async_robust"}
    assert "it is not connected (Definition 14)" in trot["refused"]["async"]
    assert walk["controllers"] == ["sync", "combinational", "async", "async_robust"]
    assert walk["refused"] == {}


# ---- refusals before the walk ---------------------------------------------------------


def test_async_refuses_a_singular_gait_naming_the_simultaneous_event(
    tmp_path: Path,
) -> None:
    g = gait_file(tmp_path, "tripod")
    for ctrl in ("async", "async_robust"):
        proc = run("--machine", "hexapod", "--gait-file", str(g), "--controller", ctrl)
        assert proc.returncode == 2 and proc.stdout == ""
        assert proc.stderr.strip() == (
            f"host_sim: --controller {ctrl} refuses gait 'hexapod_tripod': it is not connected "
            "(Definition 14): row 1 100110 follows row 0 011001 with 6 legs changing at once, "
            "a simultaneous event (a singular gait, Theorem 4) that no sequence of single "
            "h-bit events produces"
        )


def test_combinational_refuses_the_non_markov_wave() -> None:
    proc = run(
        "--machine", "hexapod", "--gait", "hexapod_wave", "--controller", "combinational"
    )  # fmt: skip
    assert proc.returncode == 2
    assert (
        "refuses gait 'hexapod_wave': it is not Markov (Definition 15): state 000000 has "
        "two predecessors, 100000 and 000001" in proc.stderr
    )


def test_async_refuses_a_gait_with_no_sensor_position(tmp_path: Path) -> None:
    # leg 1 lands, lifts again, and only then leg 2 lands: the leg that landed before leg 2
    # (leg 1) is in the air, so no h2 can mark leg 2's landing (LM_E_ASYNC_NO_SENSOR)
    p = tmp_path / "nosensor.json"
    rows = ["0100", "1100", "1000", "1010", "1000", "1001", "1000", "1100"]
    p.write_text(json.dumps({"matrix": rows, "durations": [1] * 8}))
    proc = run(
        "--gait-file",
        str(p),
        "--controller",
        "async",
        "--json",
        "--machine",
        str(dynamic_quadruped(tmp_path)),  # a row has 2 feet down
    )
    assert proc.returncode == 2
    msg = (
        f"--controller async refuses gait '{p}': no sensor position: when leg 2 lands (at the "
        "end of row 1 1100) the leg that landed before it is raised, so no h2 switch can mark "
        "the landing"
    )
    assert json.loads(proc.stdout)["error"] == msg
    assert proc.stderr.strip() == "host_sim: " + msg


def test_the_refusal_comes_first_in_every_role() -> None:
    # --role controller and --role plant refuse the same way, before they open the bus
    for role in ("controller", "plant"):
        proc = run(
            "--role", role, "--can", "nosuchcan0", "--controller", "combinational"
        )
        assert proc.returncode == 2
        assert "--controller combinational refuses gait 'crawl'" in proc.stderr


# ---- every hexapod gait walks under every controller its properties allow -------------

#: gait -> the controllers that take it (connected: async, async_robust; Markov:
#: combinational; every gait: sync), from the theory: issue 11's list of properties
CONTROLLERS: dict[str, tuple[str, ...]] = {
    "wave": ("sync", "async", "async_robust"),
    "wave_singular": ("sync", "combinational"),
    "ripple": ("sync", "combinational", "async", "async_robust"),
    "tetrapod": ("sync", "combinational"),
    "tripod": ("sync", "combinational"),
}

WALK_S = "50"  # at least 5 steady cycles (the asynchronous ones last about 6.9 s)


@cache
def walk(tmp: str, name: str, controller: str) -> dict[str, Any]:
    g = gait_file(Path(tmp), name)
    proc = run(
        "--machine", "hexapod", "--gait-file", str(g), "--controller", controller,
        "--duration", WALK_S, "--json",
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert isinstance(data, dict)
    return data


def assert_walks(s: dict[str, Any]) -> None:
    """Issue 11's "walks": not fallen, minimum static margin > 0, the observed matrix the
    commanded one in >= 90 % of the steady cycles, distance >= 80 % of the prediction."""
    assert s["fell"] is False
    assert s["faults"] == []
    assert s["min_stability_margin_m"] > 0
    assert s["steady_cycles"] >= 4
    assert s["matching_cycles"] >= 0.9 * s["steady_cycles"]
    assert s["observed_matrix"] == s["commanded_matrix"]
    assert s["distance_ratio"] >= 0.8


@pytest.mark.parametrize(
    ("name", "controller"),
    [(g, c) for g, cs in CONTROLLERS.items() for c in cs],
)
def test_every_hexapod_gait_walks_under_each_controller_that_takes_it(
    name: str, controller: str, tmp_path_factory: pytest.TempPathFactory
) -> None:
    s = walk(str(tmp_path_factory.getbasetemp()), name, controller)
    assert s["machine"] == "hexapod" and s["controller"] == controller
    assert s["commanded_matrix"] == HEXAPOD_GAITS[name]
    assert_walks(s)
    # the kinematic prediction is stride / beta a cycle; every gait walks it within 25 %
    # (asynchronous: the wave 1.21, the ripple 1.17; synchronous 1.00 ... 1.03)
    assert s["beta"] == pytest.approx(
        {"wave": 11 / 12, "wave_singular": 5 / 6, "ripple": 3 / 4}.get(
            name, {"tetrapod": 2 / 3, "tripod": 1 / 2}.get(name)
        )
    )
    assert s["distance_ratio"] == pytest.approx(1.0, abs=0.25)


# ---- the 0.5 ms reference step (issue 12) ---------------------------------------------


def reference_tripod(machine_arg: str, duration: str) -> dict[str, Any]:
    proc = run(
        "--machine", machine_arg, "--gait", "hexapod_tripod", "--step", "0.0005",
        "--duration", duration, "--json",
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert isinstance(data, dict)
    return data


def test_the_tripod_walks_at_the_half_millisecond_reference_step() -> None:
    """Issue 12 measures every gait against a 0.5 ms direct-solver run, so the tripod must
    walk at 0.5 ms too (with the quadruped's knee it stopped at 6.5 s: the next test)."""
    s = reference_tripod("hexapod", "20")
    assert s["step_s"] == 0.0005 and s["iterations"] == 0
    assert s["faults"] == [] and s["fell"] is False
    assert s["observed_matrix"] == s["commanded_matrix"] == HEXAPOD_GAITS["tripod"]
    # the static margin is 77 mm at the ends of the stroke; the walk keeps most of it
    assert s["min_stability_margin_m"] > 0.05
    assert s["distance_ratio"] == pytest.approx(1.0, abs=0.1)


def test_without_the_knee_brake_the_reference_tripod_touches_a_raised_foot(
    tmp_path: Path,
) -> None:
    """The hexapod with the quadruped's knee (a locked knee holds only with the motor's
    2.5 N*m): the support knees yield under the tripod's load, the front of the machine
    sinks, a landing knee locks bent and the raised foot of L1 touches the ground."""
    m = json.loads(json.dumps(machine("hexapod")))
    m["knee"]["hold_torque_nm"] = m["knee"]["torque_nm"]
    p = tmp_path / "hexapod_no_brake.json"
    p.write_text(json.dumps(m))
    s = reference_tripod(str(p), "8")
    first = s["faults"][0]
    # 14 CONTACT, detail 1 << 12 | ms: a foot at its raised limit reports contact
    assert (first["name"], first["leg"], first["detail"] >> 12) == ("contact", 1, 1)
    assert first["t_s"] == pytest.approx(6.47, abs=0.05)


def test_the_other_controllers_are_refused_for_each_hexapod_gait(
    tmp_path: Path,
) -> None:
    for name, ok in CONTROLLERS.items():
        g = gait_file(tmp_path, name)
        for c in ("sync", "combinational", "async", "async_robust"):
            if c in ok:
                continue
            proc = run("--machine", "hexapod", "--gait-file", str(g), "--controller", c)
            assert proc.returncode == 2, (name, c)
            assert (
                f"--controller {c} refuses gait 'hexapod_{name}': it is not "
                in proc.stderr
            )


def test_a_singular_gait_walked_make_before_break_is_observed_as_commanded(
    tmp_path: Path,
) -> None:
    # the tripod under the shift register: at each event the trace (the raw foot switches)
    # shows every foot down for a moment (the landings made, the 120 ms settle, the lifts),
    # never a row with both tripods' feet up; the summary takes those passages (< 0.2 s) as
    # the simultaneous event they realize
    g = gait_file(tmp_path, "tripod")
    trace = tmp_path / "t.csv"
    proc = run(
        "--machine", "hexapod", "--gait-file", str(g), "--duration", "40", "--json",
        "--trace", str(trace),
    )  # fmt: skip
    s = json.loads(proc.stdout)
    assert s["simultaneous_s"] == 0.2
    assert s["observed_matrix"] == ["011001", "100110"]
    assert s["matching_cycles"] == s["steady_cycles"] >= 3
    rows: list[tuple[float, str]] = []
    for line in trace.read_text().splitlines()[1:]:
        f = line.split(",")
        t, contacts = float(f[0]), f[4]
        if not rows or rows[-1][1] != contacts:
            rows.append((t, contacts))
    passages = []
    for (t0, c), (t1, _) in itertools.pairwise(rows):
        assert c.count("1") >= 3, (t0, c)  # never fewer than three feet down
        if t1 - t0 < 0.2:
            passages.append((t1 - t0, c))
        else:
            assert c in ("100110", "011001"), (t0, c)  # contacts: 1 = foot down
    all_down = [d for d, c in passages if c == "111111"]
    assert len(all_down) >= 8  # one at each event after the first
    assert max(all_down) < 0.2 and sorted(all_down)[len(all_down) // 2] > 0.12


def test_the_tolerance_is_half_the_shortest_row_when_that_is_less_and_0_if_connected(
    tmp_path: Path,
) -> None:
    # wave of beta 5/6 at tau = 1.8 s: rows of 0.3 s, tolerance 0.15 s; a connected gait has
    # no simultaneous events: 0 (the crawl's rows are all kept as they were)
    g = gait_file(tmp_path, "wave_singular")
    proc = run(
        "--machine", "hexapod", "--gait-file", str(g), "--cycle-time", "1.8",
        "--duration", "3", "--json",
    )  # fmt: skip
    assert json.loads(proc.stdout)["simultaneous_s"] == pytest.approx(0.15)
    crawl = json.loads(run("--duration", "1", "--json").stdout)
    assert crawl["simultaneous_s"] == 0


def test_the_hexapods_default_gait_is_the_ripple_which_every_controller_takes() -> None:
    for ctrl in ("sync", "combinational", "async", "async_robust"):
        proc = run(
            "--machine", "hexapod", "--controller", ctrl, "--duration", "1", "--json"
        )
        assert proc.returncode == 0, proc.stderr
        s = json.loads(proc.stdout)
        assert (s["gait"], s["gait_id"]) == ("hexapod_ripple", 23)
        assert s["commanded_matrix"] == HEXAPOD_GAITS["ripple"]
    # the quadruped's stays the crawl
    assert json.loads(run("--duration", "1", "--json").stdout)["gait"] == "crawl"
    ids = {g["name"]: g["id"] for g in list_gaits("--machine", "hexapod")}
    assert ids == {
        "hexapod_wave": 21,
        "hexapod_wave_singular": 22,
        "hexapod_ripple": 23,
        "hexapod_tetrapod": 24,
        "hexapod_tripod": 25,
    }


#: hexapod gaits of other phase arrangements (not in the catalog: loaded as the controller
#: node's custom gait), from `locomata theory convert --beta B,... --phi ...`:
#: a tetrapod with phi = 1/3, 1/3, 2/3, 2/3, 0 (R1+L2, R2+L3, L1+R3 lift together) and a
#: ripple with phi = 1/2, 1/3, 5/6, 2/3, 1/6 (connected and Markov)
FILE_GAITS = {
    "tetrapod_b": (["011000", "000110", "100001"], ("sync", "combinational")),
    "ripple_b": (
        [
            "000001", "001001", "001000", "011000", "010000", "010010",
            "000010", "000110", "000100", "100100", "100000", "100001",
        ],
        ("sync", "async_robust"),
    ),
}  # fmt: skip


@pytest.mark.parametrize(
    ("name", "controller"),
    [(g, c) for g, (_, cs) in FILE_GAITS.items() for c in cs],
)
def test_hexapod_gaits_of_other_phases_from_files_walk_too(
    name: str, controller: str, tmp_path: Path
) -> None:
    rows = FILE_GAITS[name][0]
    p = tmp_path / f"{name}.json"
    p.write_text(json.dumps({"matrix": rows, "durations": [1] * len(rows)}))
    proc = run(
        "--machine", "hexapod", "--gait-file", str(p), "--controller", controller,
        "--duration", WALK_S, "--json",
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    s = json.loads(proc.stdout)
    assert s["gait"] == str(p) and s["gait_id"] == 255  # the node's custom gait
    assert s["commanded_matrix"] == rows
    assert_walks(s)
