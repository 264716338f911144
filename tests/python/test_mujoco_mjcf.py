"""bench/mujoco: the MJCF generator against the machine descriptions, the drive law against
host_sim's, the command stream read from a --trace; and, where the MuJoCo wheel is installed
(``make bench-mujoco`` puts it in build/mujoco-venv), that each machine's model compiles and
stands.  Nothing here needs MuJoCo in the project's venv: those tests skip cleanly without it.

Expected values are computed here from the JSON files and from first principles (numerical
integration of the inertias, the crawl's and the tripod's postures worked out by hand), not
through the generator's own helpers.
"""

from __future__ import annotations

import importlib.util
import json
import math
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from bench.mujoco import drive, mjcf, run

ROOT = Path(__file__).resolve().parents[2]
MACHINES = ("quadruped", "hexapod")
BENCH_PY = ROOT / "build" / "mujoco-venv" / "bin" / "python"


def doc(name: str) -> dict[str, Any]:
    d: dict[str, Any] = json.loads((ROOT / "machines" / f"{name}.json").read_text())
    return d


def standing_plan(m: mjcf.Machine) -> mjcf.Plan:
    return mjcf.make_plan(m, ["0" * len(m.legs)], [1.0], 1.0)


def model_xml(name: str, **kw: Any) -> ET.Element:
    m = mjcf.load_machine(ROOT / "machines" / f"{name}.json")
    return ET.fromstring(mjcf.mjcf(m, standing_plan(m), **kw))


def floats(s: str | None) -> list[float]:
    assert s is not None
    return [float(x) for x in s.split()]


def machine_bodies(root: ET.Element) -> list[ET.Element]:
    torso = root.find("./worldbody/body[@name='torso']")
    assert torso is not None
    return list(torso.iter("body"))  # the torso itself and every body under it


# ---- masses, positions, ranges, limits ------------------------------------------------------


@pytest.mark.parametrize("name", MACHINES)
def test_masses_are_the_descriptions(name: str) -> None:
    d = doc(name)
    legs = len(d["legs"])
    root = model_xml(name)
    bodies = {str(b.get("name")): b for b in machine_bodies(root)}
    assert len(bodies) == 1 + 3 * legs  # torso + thigh, shank, foot per leg

    def mass(body: str) -> float:
        inertial = bodies[body].find("inertial")
        assert inertial is not None
        return float(inertial.get("mass", "nan"))

    assert mass("torso") == d["torso"]["mass_kg"]
    for leg in d["legs"]:
        assert mass(f"{leg['name']}_thigh") == d["thigh"]["mass_kg"]
        assert mass(f"{leg['name']}_shank") == d["shank"]["mass_kg"]
        assert mass(f"{leg['name']}_foot") == d["foot"]["mass_kg"]
    total = sum(mass(b) for b in bodies)
    per_leg = d["thigh"]["mass_kg"] + d["shank"]["mass_kg"] + d["foot"]["mass_kg"]
    assert total == pytest.approx(d["torso"]["mass_kg"] + legs * per_leg, rel=1e-12)
    assert total == pytest.approx({"quadruped": 3.6, "hexapod": 5.4}[name], rel=1e-12)


@pytest.mark.parametrize("name", MACHINES)
def test_hips_knees_feet_sit_where_the_description_puts_them(name: str) -> None:
    d = doc(name)
    root = model_xml(name)
    torso = root.find("./worldbody/body[@name='torso']")
    assert torso is not None
    reach = d["thigh"]["length_m"] + d["shank"]["length_m"] + d["foot"]["radius_m"]
    assert floats(torso.get("pos")) == pytest.approx([0, 0, reach + 0.003])
    assert floats(torso.find("geom").get("size")) == pytest.approx(  # type: ignore[union-attr]
        [
            d["torso"]["length_m"] / 2,
            d["torso"]["width_m"] / 2,
            d["torso"]["height_m"] / 2,
        ]
    )
    for leg in d["legs"]:
        nm = leg["name"]
        thigh = torso.find(f"body[@name='{nm}_thigh']")
        assert thigh is not None
        # the hips' midpoint is com_ahead_of_hips_m behind the torso's centre (its CoM)
        want = [leg["hip_x_m"] - d["torso"]["com_ahead_of_hips_m"], leg["hip_y_m"], 0.0]
        assert floats(thigh.get("pos")) == pytest.approx(want, abs=1e-12)
        shank = thigh.find(f"body[@name='{nm}_shank']")
        assert shank is not None
        assert floats(shank.get("pos")) == pytest.approx(
            [0, 0, -d["thigh"]["length_m"]]
        )
        foot = shank.find(f"body[@name='{nm}_foot']")
        assert foot is not None
        assert floats(foot.get("pos")) == pytest.approx([0, 0, -d["shank"]["length_m"]])
        sphere = foot.find("geom")
        assert sphere is not None and sphere.get("type") == "sphere"
        assert floats(sphere.get("size")) == [d["foot"]["radius_m"]]
        for body, part in ((thigh, "thigh"), (shank, "shank")):
            g = body.find("geom")
            assert g is not None and g.get("type") == "capsule"
            assert floats(g.get("size")) == [d[part]["radius_m"]]
            assert floats(g.get("fromto")) == pytest.approx(
                [0, 0, 0, 0, 0, -d[part]["length_m"]]
            )


@pytest.mark.parametrize("name", MACHINES)
def test_joint_ranges_torque_limits_friction(name: str) -> None:
    d = doc(name)
    for actuator in ("motor", "velocity"):
        root = model_xml(name, actuator=actuator)
        joints = {j.get("name"): j for j in root.iter("joint")}
        for leg in d["legs"]:
            nm = leg["name"]
            hip, knee, cam = (
                joints[f"{nm}_hip"],
                joints[f"{nm}_knee"],
                joints[f"{nm}_cam"],
            )
            assert floats(hip.get("axis")) == floats(knee.get("axis")) == [0, 1, 0]
            assert floats(hip.get("range")) == [
                d["hip"]["forward_limit_rad"],
                d["hip"]["rear_limit_rad"],
            ]
            assert floats(knee.get("range")) == [
                -d["knee"]["overtravel_rad"],
                d["knee"]["raised_rad"],
            ]
            assert cam.get("type") == "slide" and floats(cam.get("axis")) == [0, 0, -1]
            if actuator == "velocity":
                acts = {a.get("joint"): a for a in root.iter("velocity")}
                assert floats(acts[f"{nm}_hip"].get("forcerange")) == [
                    -d["hip"]["torque_nm"],
                    d["hip"]["torque_nm"],
                ]
                assert floats(acts[f"{nm}_knee"].get("forcerange")) == [
                    -d["knee"]["torque_nm"],
                    d["knee"]["torque_nm"],
                ]
            else:
                tendons = {t.get("name"): t for t in root.iter("fixed")}
                for j, limit in (
                    ("hip", d["hip"]["torque_nm"]),
                    ("knee", d["knee"]["torque_nm"]),
                ):
                    t = tendons[f"{nm}_{j}_motor"]
                    assert floats(t.get("frictionloss")) == [limit]
                    coef = {e.get("joint"): float(e.get("coef", "nan")) for e in t}
                    assert coef == {f"{nm}_{j}": 1.0, f"{nm}_{j}_ref": -1.0}
        mu = d["foot"]["friction_mu"]
        for g in root.iter("geom"):
            if g.get("name") == "ground":
                assert floats(g.get("friction"))[0] == mu
        pad = root.find("./default/default[@class='pad']/geom")
        assert pad is not None and floats(pad.get("friction"))[0] == mu


def test_step_is_the_option_timestep() -> None:
    for step in (0.004, 0.0005, 0.008):
        opt = model_xml("quadruped", step_s=step).find("option")
        assert opt is not None and floats(opt.get("timestep")) == [step]


# ---- inertias against numerical integration ---------------------------------------------------


def grid_inertia(inside: Any, half: tuple[float, float, float], n: int) -> np.ndarray:
    """Principal moments about the origin of a unit-mass uniform solid given by `inside`, by
    midpoint sampling of its bounding box."""
    axes = [(np.arange(n) + 0.5) / n * 2 * h - h for h in half]
    x, y, z = np.meshgrid(*axes, indexing="ij")
    keep = inside(x, y, z)
    x, y, z = x[keep], y[keep], z[keep]
    return np.array(
        [np.mean(y * y + z * z), np.mean(x * x + z * z), np.mean(x * x + y * y)]
    )


@pytest.mark.parametrize(("r", "length"), [(0.1, 0.3), (0.015, 0.25)])
def test_capsule_inertia_is_the_solid_capsules(r: float, length: float) -> None:
    def inside(x: Any, y: Any, z: Any) -> Any:
        zc = np.clip(z, -length / 2, length / 2)
        return x * x + y * y + (z - zc) ** 2 <= r * r

    half = (r, r, length / 2 + r)
    n = 120 if r > 0.05 else 60
    got = np.array(mjcf.capsule_inertia(1.0, r, length))
    want = grid_inertia(inside, half, n)
    assert got == pytest.approx(want, rel=0.02)
    # and the limits: a sphere (length 0) and a thin rod (radius -> 0)
    assert mjcf.capsule_inertia(2.0, 0.1, 0.0) == pytest.approx((0.008, 0.008, 0.008))
    assert mjcf.capsule_inertia(1.0, 1e-6, 1.0)[0] == pytest.approx(1 / 12, rel=1e-4)


def test_box_and_sphere_inertia() -> None:
    half = (0.3, 0.27, 0.03)
    want = grid_inertia(lambda x, y, z: np.ones_like(x, dtype=bool), half, 40)
    assert np.array(mjcf.box_inertia(1.0, 0.6, 0.54, 0.06)) == pytest.approx(
        want, rel=0.01
    )
    ball = grid_inertia(lambda x, y, z: x * x + y * y + z * z <= 1.0, (1, 1, 1), 80)
    assert np.array(mjcf.sphere_inertia(1.0, 1.0)) == pytest.approx(ball, rel=0.01)


# ---- the gait's posture and speeds, the cam -------------------------------------------------


def test_crawl_plan_worked_by_hand() -> None:
    # McGhee's crawl, tau 6 s: each leg raised 0.5 s in 6 (beta 11/12, support 5.5 s); support
    # stroke h3 - rest = 0.40 + 0.401 rad; legs touch down at 0 (LF), 3 (RF), 4.5 (LH),
    # 1.5 s (RH) and at t = 0 have pushed (6 - touchdown) mod 6 s since
    m = mjcf.load_machine(ROOT / "machines" / "quadruped.json")
    matrix = ["0000", "0001", "0000", "0100", "0000", "0010", "0000", "1000"]
    plan = mjcf.make_plan(m, matrix, [2, 1, 2, 1, 2, 1, 2, 1], 6.0)
    speed = 0.801 / 5.5
    assert plan.hip_rear_speed_radps == pytest.approx((speed,) * 4)
    assert plan.hip_fwd_speed_radps == (3.5,) * 4
    # LF has just landed: at the rest angle -0.401, moved clear past h1 (-0.40) to -0.395
    want = (-0.395, -0.401 + 3.0 * speed, -0.401 + 1.5 * speed, -0.401 + 4.5 * speed)
    assert plan.init_hip_rad == pytest.approx(want)
    # the posture host_sim's --trace shows after the settle (hips held): -0.395 0.036 -0.183 0.254
    assert [round(x, 3) for x in plan.init_hip_rad] == [-0.395, 0.036, -0.183, 0.254]
    scaled = mjcf.make_plan(m, matrix, [2, 1, 2, 1, 2, 1, 2, 1], 6.0, [1, 2, 1, 1])
    assert scaled.hip_rear_speed_radps[1] == pytest.approx(2 * speed)
    assert scaled.hip_fwd_speed_radps[1] == 7.0


def test_tripod_plan_worked_by_hand() -> None:
    # the hexapod tripod, tau 6: beta 1/2; legs 1, 4, 5 land at t = 0 (just landed: -0.395),
    # legs 2, 3, 6 are raised at t = 0 (at the rest angle, -0.401)
    m = mjcf.load_machine(ROOT / "machines" / "hexapod.json")
    plan = mjcf.make_plan(m, ["011001", "100110"], [1, 1], 6.0)
    assert plan.init_hip_rad == pytest.approx(
        (-0.395, -0.401, -0.401, -0.395, -0.395, -0.401)
    )
    assert plan.hip_rear_speed_radps == pytest.approx((0.801 / 3.0,) * 6)


def test_plan_refuses_a_mismatched_gait() -> None:
    m = mjcf.load_machine(ROOT / "machines" / "quadruped.json")
    with pytest.raises(ValueError, match="4 legs"):
        mjcf.make_plan(m, ["000000"], [1], 6.0)
    with pytest.raises(ValueError, match="durations"):
        mjcf.make_plan(m, ["0000", "0001"], [1], 6.0)


def test_cam_keeps_the_foot_at_one_depth() -> None:
    m = mjcf.load_machine(ROOT / "machines" / "quadruped.json")
    for th in (-0.42, -0.2, 0.0, 0.3, 0.48):
        ext = mjcf.cam_extension(m, th, 0.0)
        assert (0.5 + ext) * math.cos(th) == pytest.approx(
            0.5
        )  # thigh + shank + extension
        lifted = mjcf.cam_extension(m, th, 0.018)
        assert (0.5 + lifted) * math.cos(th) == pytest.approx(0.5 - 0.018)
    # the lift: full while latched, fading to none over lift_fade_hip_rad (0.01) once released
    assert mjcf.lift_m(m, True, 0.0, 5.0) == 0.018
    assert mjcf.lift_m(m, False, -0.401, -0.401) == pytest.approx(0.018)
    assert mjcf.lift_m(m, False, -0.401, -0.396) == pytest.approx(0.009)
    assert mjcf.lift_m(m, False, -0.401, -0.3) == 0.0


def test_start_pose() -> None:
    m = mjcf.load_machine(ROOT / "machines" / "quadruped.json")
    plan = mjcf.Plan((-0.401, -0.395, 0.2, 0.4), (3.5,) * 4, (0.1,) * 4)
    q = mjcf.initial_qpos(m, plan)
    assert q[:7] == pytest.approx([0, 0, 0.528, 1, 0, 0, 0])
    hips, knees, cams = q[7::3], q[8::3], q[9::3]
    assert hips == list(plan.init_hip_rad) and knees == [0.0] * 4
    # a leg at the rest angle is raised (full lift); the others are down, at full depth
    assert (0.5 + cams[0]) * math.cos(-0.401) == pytest.approx(0.5 - 0.018)
    for th, ext in zip(hips[1:], cams[1:], strict=True):
        assert (0.5 + ext) * math.cos(th) == pytest.approx(0.5)


def test_pad_mapping() -> None:
    # direct format: the pad's k and c times the contact's inverse mass
    assert mjcf.pad_solref(6000.0, 100.0, 26.5) == pytest.approx((-159000.0, -2650.0))
    assert mjcf.pad_solimp(0.01)[:2] == (0.01, 0.01)
    with pytest.raises(ValueError):
        mjcf.pad_solref(6000.0, 100.0, 0.0)
    root = model_xml("quadruped", pad_inv_mass_per_kg=10.0)
    pad = root.find("./default/default[@class='pad']/geom")
    assert pad is not None and floats(pad.get("solref")) == [-60000.0, -1000.0]


# ---- the drive law --------------------------------------------------------------------------


def test_approach_like_host_sims() -> None:
    h = 0.004
    # far from the target: the commanded speed
    assert drive.approach(0.0, 1.0, 3.5, 100.0, h) == 3.5
    # near it: no faster than can still stop at 100 rad/s^2: sqrt(2 * 100 * 0.01)
    assert drive.approach(0.99, 1.0, 3.5, 100.0, h) == pytest.approx(math.sqrt(2.0))
    # within a step of it: no faster than reaches it in this step
    assert drive.approach(0.9999, 1.0, 3.5, 1e6, h) == pytest.approx(0.0001 / h)
    # past it (or turning away from it): holds still
    assert drive.approach(1.1, 1.0, 3.5, 100.0, h) == 0.0
    assert drive.approach(0.0, -1.0, -3.5, 100.0, h) == -3.5


def test_drive_commands() -> None:
    m = mjcf.load_machine(ROOT / "machines" / "quadruped.json")
    plan = mjcf.Plan((0.0, 0.1, 0.2, -0.401), (3.5,) * 4, (0.15,) * 4)
    dv = drive.Drive(m, plan, 0.004)
    # LOCKED from the start holds the plan's angle: the 200/s first-order hold discretised for
    # the 4 ms step removes 1 - exp(-0.8) = 55 % of the error per step: velocity -137.7/s * error
    rate = (1.0 - math.exp(-200.0 * 0.004)) / 0.004
    assert rate == pytest.approx(137.67, abs=0.01)
    assert dv.hip_velocity(0, 0.01, 0.0) == pytest.approx(-0.01 * rate)
    # REARWARD: the support speed; then LOCKED again holds where the lock began
    dv.set_cmd(0, drive.REARWARD, 0.05, 0.0)
    assert dv.hip_velocity(0, 0.05, 0.15) == 0.15
    dv.set_cmd(0, drive.LOCKED, 0.07, 0.0)
    assert dv.hip_velocity(0, 0.08, 0.0) == pytest.approx(-0.01 * rate)
    assert dv.knee_velocity(0, 0.02) == pytest.approx(-0.02 * rate)
    # at a 0.5 ms step the hold is nearly the continuous one (1 - exp(-0.1)) / 0.0005 = 190.3/s
    fine = drive.Drive(m, plan, 0.0005)
    assert fine.hip_velocity(0, 0.01, 0.0) == pytest.approx(-0.01 * 190.325, rel=1e-5)
    # FORWARD (the swing) from rest: no faster than 100 rad/s^2 allows in one step
    dv.set_cmd(1, drive.FORWARD, 0.1, 0.0)
    assert dv.hip_velocity(1, 0.1, 0.0) == pytest.approx(-0.4)
    assert dv.hip_velocity(1, 0.1, -3.5) == -3.5
    # knee FORWARD raises toward 0.8, REARWARD lowers toward 0, at 12 rad/s
    dv.set_cmd(2, drive.FORWARD << 2, 0.2, 0.0)
    assert dv.knee_velocity(2, 0.0) == 12.0
    dv.set_cmd(2, drive.REARWARD << 2, 0.2, 0.5)
    assert dv.knee_velocity(2, 0.5) == -12.0
    assert drive.decode(0b1001) == (drive.FORWARD, drive.REARWARD)


def test_cam_latch_and_engagement() -> None:
    m = mjcf.load_machine(ROOT / "machines" / "quadruped.json")
    plan = mjcf.Plan((0.0,) * 4, (3.5,) * 4, (0.15,) * 4)
    dv = drive.Drive(m, plan, 0.004)
    assert dv.cam(0, 0.0, 0.0) == pytest.approx(0.0)
    # the knee flexed past 0.1 rad latches the lift; flexed past 0.2 the cam is disengaged
    assert dv.cam(0, 0.0, 0.3) == 0.0
    assert dv.legs[0].latched
    # half-way through the engagement band (0.01..0.2): half the lifted extension
    half = dv.cam(0, 0.3, 0.105)
    assert half == pytest.approx(0.5 * mjcf.cam_extension(m, 0.3, 0.018))
    # straight again (below the lowered switch, 0.005): released at this hip angle, lift fading
    assert dv.cam(0, 0.3, 0.0) == pytest.approx(mjcf.cam_extension(m, 0.3, 0.018))
    assert not dv.legs[0].latched and dv.legs[0].release_rad == 0.3
    assert dv.cam(0, 0.31, 0.0) == pytest.approx(mjcf.cam_extension(m, 0.31, 0.0))


# ---- the command stream from a --trace ------------------------------------------------------


def test_commands_from_trace(tmp_path: Path) -> None:
    # a run whose walk began at step 3 (first row at t = 4 steps): rows give the ACT_CMD seen
    # after each step, which the leg nodes apply from the next step on
    trace = tmp_path / "t.csv"
    cols = "t_s,com_x,com_y,torso_z,contacts,hip1_rad,knee1_rad,cmd1,hip2_rad,knee2_rad,cmd2"
    rows = [
        "0.016,0,0,0.5,11,0,0,00,0,0,00",
        "0.020,0,0,0.5,11,0,0,20,0,0,00",
        "0.024,0,0,0.5,11,0,0,21,0,0,12",
        "0.028,0,0,0.5,11,0,0,21,0,0,12",
    ]
    trace.write_text(cols + "\n" + "\n".join(rows) + "\n")
    cmds, k0 = run.commands_from_trace(trace, 2, 0.004, 7)
    # a trace that does not end the run host_sim says it made
    with pytest.raises(
        run.BenchError, match="4 rows from t = 0.016 s do not end a run of 8"
    ):
        run.commands_from_trace(trace, 2, 0.004, 8)
    assert k0 == 3
    assert len(cmds) == 7  # steps 0..6, as host_sim's --bench records them
    assert cmds[:4] == [bytes(2)] * 4
    assert cmds[4] == bytes([0, 0])
    assert cmds[5] == bytes([2, 0])
    assert cmds[6] == bytes([2 | 1 << 2, 1 | 2 << 2])


def test_bad_machine_file_names_the_field(tmp_path: Path) -> None:
    d = doc("quadruped")
    del d["knee"]["torque_nm"]
    p = tmp_path / "m.json"
    p.write_text(json.dumps(d))
    with pytest.raises(
        mjcf.MachineError, match=r"m\.json: field 'knee\.torque_nm' is missing"
    ):
        mjcf.load_machine(p)
    p.write_text('{"legs": [\n  oops\n]}')
    with pytest.raises(mjcf.MachineError, match=r"m\.json: line 2: not valid JSON"):
        mjcf.load_machine(p)
    d = doc("quadruped")
    d["foot"]["friction_mu"] = "1.0"
    p.write_text(json.dumps(d))
    with pytest.raises(mjcf.MachineError, match="'foot.friction_mu' is not a number"):
        mjcf.load_machine(p)


# ---- with the wheel: compiles and stands ----------------------------------------------------


def mujoco_python() -> str | None:
    if importlib.util.find_spec("mujoco") is not None:
        return sys.executable
    return str(BENCH_PY) if BENCH_PY.exists() else None


STAND = """
import json, sys
from pathlib import Path
from bench.mujoco.run import stand
print(json.dumps({n: stand(Path("machines") / (n + ".json"), 0.6) for n in sys.argv[1:]}))
"""


def test_models_compile_and_stand() -> None:
    py = mujoco_python()
    if py is None:
        pytest.skip(
            "no MuJoCo wheel (make bench-mujoco installs it in build/mujoco-venv)"
        )
    done = subprocess.run(
        [py, "-c", STAND, *MACHINES],
        check=False,
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    res = json.loads(done.stdout)
    for name, legs in (("quadruped", 4), ("hexapod", 6)):
        r = res[name]
        d = doc(name)
        assert r["mass_kg"] == pytest.approx({"quadruped": 3.6, "hexapod": 5.4}[name])
        assert not r["fell"] and r["feet_down"] == legs
        # every foot on its pad: hips at the legs' reach above the ground, less the pads'
        # deflection under the machine's weight (host_sim's ODE: 1.5 mm, the quadruped
        # standing in the crawl's posture)
        reach = d["thigh"]["length_m"] + d["shank"]["length_m"] + d["foot"]["radius_m"]
        assert reach - 0.005 < r["torso_z_m"] < reach
        assert r["rollout_reproduces_loop"]


def test_bench_command_short_run(tmp_path: Path) -> None:
    """The benchmark's own command, one short repetition: its JSON and Markdown, the replay's
    step count against host_sim's, rollout = the Python loop, and both walk."""
    py = mujoco_python()
    if py is None:
        pytest.skip(
            "no MuJoCo wheel (make bench-mujoco installs it in build/mujoco-venv)"
        )
    from tests.python.host_sim_binary import built

    built()
    out_json, out_md = tmp_path / "r.json", tmp_path / "r.md"
    args = ["--duration", "4", "--reps", "2", "--actuator", "motor", "--step", "0.004"]
    args += [
        "--host-sim-arg=--seed=1",
        "--json",
        str(out_json),
        "--markdown",
        str(out_md),
    ]
    done = subprocess.run(
        [py, "-m", "bench.mujoco.run", *args],
        check=False,
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    (res,) = json.loads(out_json.read_text())
    assert res["machine"] == "quadruped" and res["gait"] == "crawl"
    # settle 0.5 s + 4 s walking at 4 ms, as host_sim --bench counts them; walk from step 125
    assert res["steps"] == 1125 and res["walk_start_step"] == 125
    assert list(res["mujoco"]) == ["motor"]
    r = res["mujoco"]["motor"]
    assert r["rollout_reproduces_loop"] and not r["fell"]
    assert r["distance_m"] == pytest.approx(res["host_sim"]["distance_m"], rel=0.05)
    assert res["ode_bare_cpu_s"]["min"] <= res["ode_bare_cpu_s"]["median"]
    assert "| MuJoCo (motor), mujoco.rollout |" in out_md.read_text()
    assert "| MuJoCo (motor), mujoco.rollout |" in done.stdout


def test_bench_command_without_the_wheel() -> None:
    if importlib.util.find_spec("mujoco") is not None:
        pytest.skip("the wheel is installed in this interpreter")
    done = subprocess.run(
        [sys.executable, "-m", "bench.mujoco.run", "--reps", "1"],
        check=False,
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 2
    assert (
        "the mujoco wheel is not installed (make bench-mujoco installs it)"
        in done.stderr
    )


def test_bench_command_defaults_and_bad_arguments(
    capsys: pytest.CaptureFixture[str],
) -> None:
    a = run.parse_args([])
    assert (
        a.machine == ["quadruped"]
        and a.gait is None
        and a.actuator == ["motor", "velocity"]
    )
    assert (a.duration, a.step, a.reps) == (60.0, 0.004, 5)
    assert a.host_sim == ROOT / "host_sim" / "host_sim" and a.host_sim_arg == []
    assert a.json is None and a.markdown is None
    a = run.parse_args(
        ["--machine", "hexapod", "--machine", "quadruped", "--actuator", "velocity"]
    )
    assert a.machine == ["hexapod", "quadruped"] and a.actuator == ["velocity"]
    for bad in (
        ["--reps", "0"],
        ["--step", "0.02"],
        ["--duration", "0"],
        ["--actuator", "x"],
    ):
        with pytest.raises(SystemExit) as e:
            run.parse_args(bad)
        assert e.value.code == 2
    assert "--reps >= 1" in capsys.readouterr().err


def test_commands_from_a_bad_trace(tmp_path: Path) -> None:
    trace = tmp_path / "t.csv"
    trace.write_text("t_s,cmd1\n0.016,00\n0.020,30\n0.024,00\n")
    with pytest.raises(
        run.BenchError, match=r"t\.csv: line 3: cmd1 '30' is not two digits"
    ):
        run.commands_from_trace(trace, 1, 0.004, 6)
    with pytest.raises(run.BenchError, match=r"t\.csv: no column cmd2"):
        run.commands_from_trace(trace, 2, 0.004, 6)
