#!/usr/bin/env python3
"""MuJoCo side by side (``make bench-mujoco``; docs/simulator.md, "MuJoCo side by side").

For a machine (default the quadruped's crawl; ``--machine hexapod`` its ripple):

 1. ``host_sim --bench --json --trace`` walks the machine with the firmware on the bus; --bench
    then replays the leg commands on bare ODE (``bench.bare_cpu_s``: ODE's cost alone).  The
    commands every leg node gave its joints, step by step, are the trace's ``cmdN`` columns one
    step later (the ACT_CMD a leg node receives in step k drives its joints from step k + 1),
    all LOCKED before the walk: the settle phase, which the trace does not show.
 2. The same machine in MuJoCo (mjcf.py), stepped with those commands through host_sim's
    drive law (drive.py) in a Python loop: the replay's trajectory, its distance and the time
    of the loop; the time inside mj_step alone is summed separately.
 3. The controls that loop computed, replayed by ``mujoco.rollout`` (the steps in C, no Python
    between them): the same trajectory bit for bit (checked), and MuJoCo's own cost.
 4. Steps 1 to 3 again ``--reps`` times, alternating, for the timings: medians and spread of
    CPU seconds of this process (host_sim's own ``bench.bare_cpu_s``), measured in the same
    minutes.

Prints a table; ``--json FILE`` and ``--markdown FILE`` write the results.  Needs the MuJoCo
wheel of bench/mujoco/requirements.lock (``make bench-mujoco`` installs it in its own venv).
"""

from __future__ import annotations

import argparse
import csv
import json
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .drive import Drive
from .mjcf import Machine, MachineError, Plan, load_machine, make_plan, mjcf

ROOT = Path(__file__).resolve().parents[2]
HOST_SIM = ROOT / "host_sim" / "host_sim"
BUILTIN = ("quadruped", "hexapod")


class BenchError(RuntimeError):
    """A failed step, with what failed."""


def run_host_sim(
    opts: argparse.Namespace, machine_arg: str, trace: Path | None
) -> dict[str, Any]:
    """One ``host_sim --bench --json`` run (with ``--trace`` when given): its summary."""
    args = [
        str(opts.host_sim),
        "--machine",
        machine_arg,
        "--duration",
        f"{opts.duration:g}",
        "--step",
        f"{opts.step:g}",
        # one control tick per physics step: a leg node's command then drives the next step
        # exactly as the trace shows it (with two ticks a step, a command sent on a step's
        # first tick drives that same step, one the trace shows only after it)
        "--control-period",
        f"{opts.step:g}",
        "--bench",
        "--json",
        "--no-progress",
        *opts.host_sim_arg,
    ]
    if opts.gait is not None:
        args += ["--gait", opts.gait]
    if trace is not None:
        args += ["--trace", str(trace)]
    done = subprocess.run(
        args, capture_output=True, text=True, check=False, timeout=900
    )
    if done.returncode != 0:
        raise BenchError(
            f"{' '.join(args)}: exit {done.returncode}: {done.stderr.strip()}"
        )
    out: dict[str, Any] = json.loads(done.stdout)
    return out


def commands_from_trace(
    trace: Path, legs: int, step_s: float, steps: int
) -> tuple[list[bytes], int]:
    """The leg nodes' joint commands of every step of a run of ``steps`` steps (host_sim's
    ``bench.steps``), from its --trace, and the step at which the walk began: the trace has a
    row for every step from that one on (its first time, to the trace's 1 ms, must agree)."""
    with trace.open(newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise BenchError(f"{trace}: no rows")
    missing = [
        c for c in ["t_s"] + [f"cmd{i + 1}" for i in range(legs)] if c not in rows[0]
    ]
    if missing:
        raise BenchError(
            f"{trace}: no column {', '.join(missing)} (not a host_sim --trace?)"
        )
    k0 = steps - len(rows)  # the rows are those of steps k0 .. steps - 1
    if k0 < 0 or abs(float(rows[0]["t_s"]) - (k0 + 1) * step_s) > 0.0006:
        raise BenchError(
            f"{trace}: {len(rows)} rows from t = {rows[0]['t_s']} s do not end a run of "
            f"{steps} steps of {step_s:g} s"
        )
    cmds = [bytes(legs)] * (k0 + 1)  # before and in the walk's first step: all LOCKED
    for line, r in enumerate(rows[:-1], start=2):
        b = bytearray(legs)
        for i in range(legs):
            c = r[f"cmd{i + 1}"]
            if len(c) != 2 or c[0] not in "012" or c[1] not in "012":
                raise BenchError(
                    f"{trace}: line {line}: cmd{i + 1} '{c}' is not two digits 0..2"
                )
            b[i] = int(c[0]) | (int(c[1]) << 2)
        cmds.append(bytes(b))
    return cmds, k0


# ---- MuJoCo ---------------------------------------------------------------------------------


@dataclass
class MjRun:
    loop_cpu_s: float  # the whole Python loop (drive law + mj_step), CPU s
    loop_step_s: (
        float  # the mj_step calls in it, CPU s (this thread's clock read around each)
    )
    rollout_cpu_s: float  # the same steps by mujoco.rollout, CPU s
    rollout_same: bool  # rollout ended in exactly the loop's final state
    distance_m: float  # CoM x at the end - at the walk's start
    final_x_m: float
    fell: bool
    torso_z_m: float
    steps: int
    feet_down: int  # feet touching the ground at the end


def build_model(m: Machine, plan: Plan, step_s: float, actuator: str) -> Any:
    import mujoco

    # the pad's spring in newtons needs the foot contact's inverse mass (mjcf.pad_solref): the
    # compiled model's body_invweight0 of a foot
    first = mujoco.MjModel.from_xml_string(mjcf(m, plan, step_s, actuator=actuator))
    inv = float(first.body_invweight0[first.body(f"{m.legs[0].name}_foot").id][0])
    return mujoco.MjModel.from_xml_string(
        mjcf(m, plan, step_s, pad_inv_mass_per_kg=inv, actuator=actuator)
    )


def mujoco_replay(
    model: Any, m: Machine, plan: Plan, step_s: float, cmds: list[bytes], k0: int
) -> MjRun:
    import mujoco
    import numpy as np
    from mujoco import rollout

    legs = len(m.legs)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state0 = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state0, spec)
    torso = model.body("torso").id
    drv = Drive(m, plan, step_s)
    qp, qv, ctrl = data.qpos, data.qvel, data.ctrl
    n = len(cmds)
    ctrls = np.empty((n, model.nu))
    step = mujoco.mj_step
    clock = time.thread_time
    in_step = 0.0
    x0 = 0.0
    c0 = time.process_time()
    for k in range(n):
        cmd = cmds[k]
        for i in range(legs):
            qh = 7 + 3 * i
            th, kn = float(qp[qh]), float(qp[qh + 1])
            drv.set_cmd(i, cmd[i], th, kn)
            ext = drv.cam(i, th, kn)
            ctrl[3 * i] = drv.hip_velocity(i, th, float(qv[qh - 1]))
            ctrl[3 * i + 1] = drv.knee_velocity(i, kn)
            ctrl[3 * i + 2] = (ext - float(qp[qh + 2])) / step_s
        ctrls[k] = ctrl
        if k == k0:
            x0 = float(data.subtree_com[torso][0])
        a = clock()
        step(model, data)
        in_step += clock() - a
    loop_cpu = time.process_time() - c0
    mujoco.mj_forward(model, data)
    final = np.empty_like(state0)
    mujoco.mj_getState(model, data, final, spec)
    x = float(data.subtree_com[torso][0])
    z = float(qp[2])
    feet = {model.geom(f"{leg.name}_foot").id for leg in m.legs}
    touching = {int(g) for c in range(data.ncon) for g in data.contact[c].geom}

    rdata = mujoco.MjData(model)
    with rollout.Rollout(nthread=0) as r:
        c0 = time.process_time()
        states, _ = r.rollout(
            model,
            [rdata],
            state0,
            ctrls[None, :, :],
            initial_warmstart=np.zeros((1, model.nv)),
        )
        roll_cpu = time.process_time() - c0
    same = bool(np.array_equal(states[0, -1], final))
    return MjRun(
        loop_cpu,
        in_step,
        roll_cpu,
        same,
        x - x0,
        x,
        z < 0.5 * m.leg_len_m,
        z,
        n,
        len(touching & feet),
    )


def stand(machine_path: Path, seconds: float, step_s: float = 0.004) -> dict[str, Any]:
    """The machine standing on its straight legs, every hip at h1 (all legs in support), all
    joints LOCKED, for ``seconds``: its torso height and the feet on the ground at the end
    (tests/python/test_mujoco_mjcf.py)."""
    m = load_machine(machine_path)
    legs = len(m.legs)
    plan = make_plan(m, ["0" * legs], [1.0], 1.0)
    model = build_model(m, plan, step_s, "motor")
    run = mujoco_replay(
        model, m, plan, step_s, [bytes(legs)] * round(seconds / step_s), 0
    )
    return {
        "torso_z_m": run.torso_z_m,
        "fell": run.fell,
        "rollout_reproduces_loop": run.rollout_same,
        "feet_down": run.feet_down,
        "bodies": int(model.nbody),
        "mass_kg": float(model.body_subtreemass[model.body("torso").id]),
    }


# ---- the report -----------------------------------------------------------------------------


def spread(xs: list[float]) -> dict[str, float]:
    return {"median": statistics.median(xs), "min": min(xs), "max": max(xs)}


def bench_machine(args: argparse.Namespace, machine_arg: str) -> dict[str, Any]:
    path = (
        ROOT / "machines" / f"{machine_arg}.json"
        if machine_arg in BUILTIN
        else Path(machine_arg)
    )
    m = load_machine(path)
    with tempfile.TemporaryDirectory() as tmp:
        trace = Path(tmp) / "trace.csv"
        summary = run_host_sim(args, machine_arg, trace)
        steps = int(summary["bench"]["steps"])
        cmds, k0 = commands_from_trace(trace, len(m.legs), args.step, steps)
    plan = make_plan(
        m,
        summary["commanded_matrix"],
        summary["commanded_durations_s"],
        float(summary["tau_s"]),
        [float(s) for s in summary["hip_speed_scale"]],
    )
    sim_s = steps * args.step
    result: dict[str, Any] = {
        "machine": m.name,
        "legs": len(m.legs),
        "gait": summary["gait"],
        "step_s": args.step,
        "steps": steps,
        "sim_total_s": sim_s,
        "walk_start_step": k0,
        "host_sim": {
            "distance_m": summary["distance_m"],
            "fell": summary["fell"],
            "replay_reproduces_run": summary["bench"]["replay_reproduces_run"],
        },
        "mujoco": {},
    }
    models = {a: build_model(m, plan, args.step, a) for a in args.actuator}
    ode_bare, ode_loop = [], []
    mj: dict[str, dict[str, list[float]]] = {
        a: {"loop": [], "in_step": [], "rollout": []} for a in args.actuator
    }
    last: dict[str, MjRun] = {}
    for rep in range(args.reps):
        s = summary if rep == 0 else run_host_sim(args, machine_arg, None)
        ode_bare.append(float(s["bench"]["bare_cpu_s"]))
        ode_loop.append(float(s["cpu_time_s"]))
        for a in args.actuator:
            r = mujoco_replay(models[a], m, plan, args.step, cmds, k0)
            mj[a]["loop"].append(r.loop_cpu_s)
            mj[a]["in_step"].append(r.loop_step_s)
            mj[a]["rollout"].append(r.rollout_cpu_s)
            last[a] = r
        print(
            f"  rep {rep + 1}/{args.reps}: ODE bare {ode_bare[-1]:.3f} s, "
            + ", ".join(
                f"MuJoCo ({a}) rollout {mj[a]['rollout'][-1]:.3f} s, loop "
                f"{mj[a]['loop'][-1]:.3f} s"
                for a in args.actuator
            ),
            file=sys.stderr,
            flush=True,
        )
    result["ode_bare_cpu_s"] = spread(ode_bare)
    result["host_sim_cpu_s"] = spread(ode_loop)
    for a in args.actuator:
        r = last[a]
        result["mujoco"][a] = {
            "nv": int(models[a].nv),
            "nu": int(models[a].nu),
            "rollout_cpu_s": spread(mj[a]["rollout"]),
            "loop_cpu_s": spread(mj[a]["loop"]),
            "loop_mj_step_cpu_s": spread(mj[a]["in_step"]),
            "rollout_reproduces_loop": r.rollout_same,
            "distance_m": r.distance_m,
            "fell": r.fell,
            "final_torso_z_m": r.torso_z_m,
        }
    return result


def table(res: dict[str, Any]) -> list[str]:
    sim_s = res["sim_total_s"]
    steps = res["steps"]

    def row(name: str, sp: dict[str, float], dist: str) -> str:
        med = sp["median"]
        return (
            f"| {name} | {1e6 * med / steps:.1f} | {med / sim_s:.4f} | "
            f"{sim_s / med:.0f}x | {sp['min']:.3f}..{sp['max']:.3f} | {dist} |"
        )

    hs = res["host_sim"]
    out = [
        (
            f"{res['machine']} ({res['legs']} legs), {res['gait']}, {steps} steps of "
            f"{1000 * res['step_s']:g} ms = {sim_s:g} s simulated (walk from step "
            f"{res['walk_start_step']}):"
        ),
        "",
        (
            "| what | µs per step | CPU s per simulated s | real-time factor | CPU s, min..max "
            "| distance walked |"
        ),
        "|---|---:|---:|---:|---:|---|",
        row(
            "ODE, bare replay (host_sim --bench)",
            res["ode_bare_cpu_s"],
            f"{hs['distance_m']:.3f} m" + (" (fell)" if hs["fell"] else ""),
        ),
        row(
            "host_sim, whole loop (firmware + bus + ODE)",
            res["host_sim_cpu_s"],
            "same run",
        ),
    ]
    for a, r in res["mujoco"].items():
        d = f"{r['distance_m']:.3f} m" + (" (fell)" if r["fell"] else "")
        out.append(row(f"MuJoCo ({a}), mujoco.rollout", r["rollout_cpu_s"], d))
        out.append(
            row(
                f"MuJoCo ({a}), in mj_step (Python loop, clock read per call)",
                r["loop_mj_step_cpu_s"],
                "same replay",
            )
        )
        out.append(
            row(f"MuJoCo ({a}), whole Python loop", r["loop_cpu_s"], "same replay")
        )
    return out


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    """The command line, defaults filled in (a usage error exits 2)."""
    ap = argparse.ArgumentParser(
        prog="python -m bench.mujoco.run",
        description="The machine of a host_sim run replayed in MuJoCo with the run's leg "
        "commands: time per simulated second against bare ODE, and the distance walked.",
    )
    ap.add_argument(
        "--machine",
        action="append",
        default=None,
        help="quadruped, hexapod or a description file; repeatable "
        "(default: quadruped)",
    )
    ap.add_argument(
        "--gait", default=None, help="host_sim's --gait (default: the machine's)"
    )
    ap.add_argument(
        "--duration", type=float, default=60.0, help="walking time, s (default 60)"
    )
    ap.add_argument(
        "--step",
        type=float,
        default=0.004,
        help="physics step of both simulators, s (default 0.004)",
    )
    ap.add_argument(
        "--reps", type=int, default=5, help="repetitions of the timings (default 5)"
    )
    ap.add_argument(
        "--actuator",
        action="append",
        choices=("motor", "velocity"),
        default=None,
        help="motor: ODE's joint motor as a velocity constraint with a force limit "
        "(tendon friction loss); velocity: MuJoCo velocity servos with forcerange; "
        "repeatable (default: both)",
    )
    ap.add_argument(
        "--host-sim",
        type=Path,
        default=HOST_SIM,
        help=f"the host_sim binary (default {HOST_SIM.relative_to(ROOT)})",
    )
    ap.add_argument(
        "--host-sim-arg",
        action="append",
        default=[],
        metavar="ARG",
        help="one more argument for every host_sim run, e.g. --host-sim-arg=--iterations=20 "
        "(repeatable; default none: host_sim's own solver settings)",
    )
    ap.add_argument("--json", type=Path, default=None, help="write the results as JSON")
    ap.add_argument(
        "--markdown", type=Path, default=None, help="write the tables as Markdown"
    )
    args = ap.parse_args(argv)
    if any(a.startswith("--control-period") for a in args.host_sim_arg):
        ap.error(
            "--host-sim-arg: the bench sets host_sim's --control-period (= --step) itself"
        )
    args.machine = args.machine or ["quadruped"]
    args.actuator = args.actuator or ["motor", "velocity"]
    if args.reps < 1 or args.duration <= 0 or not 0.0001 <= args.step <= 0.01:
        ap.error("--reps >= 1, --duration > 0, --step 0.0001..0.01")
    return args


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    try:
        import mujoco
    except ImportError:
        print(
            "bench-mujoco: the mujoco wheel is not installed (make bench-mujoco installs it)",
            file=sys.stderr,
        )
        return 2
    results = []
    lines = [
        (
            f"MuJoCo {mujoco.__version__} (bench/mujoco/requirements.lock) against ODE "
            "(host_sim), CPU time of each process, measured alternately in the same minutes:"
        ),
        "",
    ]
    try:
        for mach in args.machine:
            print(f"bench-mujoco: {mach}", file=sys.stderr)
            res = bench_machine(args, mach)
            res["mujoco_version"] = mujoco.__version__
            results.append(res)
            lines += [*table(res), ""]
    except (BenchError, MachineError, OSError) as e:
        print(f"bench-mujoco: {e}", file=sys.stderr)
        return 1
    print("\n".join(lines))
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(results, indent=2) + "\n")
    if args.markdown is not None:
        args.markdown.parent.mkdir(parents=True, exist_ok=True)
        args.markdown.write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
