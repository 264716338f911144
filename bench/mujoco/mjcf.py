"""A locomata machine description (machines/NAME.json) as an MJCF model, with the numbers host_sim
gives ODE (host_sim/src/sim_model.c): the same bodies, masses, inertias, joints, ranges, torque
limits, friction, foot pad and step.  Pure Python: nothing here imports MuJoCo, so the tests check
it without the wheel (tests/python/test_mujoco_mjcf.py).

The model, body by body (frames x forward, y left, z up; every joint about +y):

  torso   a box, its centre at the hips' height, ``com_ahead_of_hips_m`` ahead of the hips'
          midpoint; a free joint.
  thigh   a capsule from the hip down (hinge ``NAME_hip``, range forward..rear limit).
  shank   a capsule from the knee down (hinge ``NAME_knee``, range -overtravel..raised).
  foot    the cam follower: a body at the shank's end on a slide joint ``NAME_cam`` along the
          shank axis (positive = down, the foot extended), carrying the foot's sphere and its
          mass.  host_sim's foot is a massless geom moved along the shank by an ideal cam, its
          mass lumped at the shank's end, and the cam's motion given to the contact as surface
          velocity; MuJoCo has no surface velocity, so here the cam is a real degree of freedom
          whose velocity the contact sees, driven like the joints below to where the cam law
          puts the foot each step (a force limit, 1000 N, that no load reaches: an ideal cam).  The only difference in the mass distribution: the foot's 0.02 kg sits
          where the cam puts the foot (0..56 mm further down the shank) instead of at its end.

Actuators, three per leg (hip, knee, cam; ctrl = target velocity, rad/s or m/s), in one of two
forms (``actuator=``):

  "motor"     ODE's joint motor itself (dParamVel with dParamFMax: a velocity constraint whose
              force is bounded by the torque limit): a fixed tendon ``joint - reference`` with
              ``frictionloss`` = the torque limit, the reference a free-standing heavy joint
              (armature) whose velocity a stiff, unlimited ``velocity`` servo sets to ctrl.  The
              friction-loss row holds the joint's velocity at the reference's, with at most the
              torque limit, and its reaction acts on the reference, not on the machine.
  "velocity"  MuJoCo ``velocity`` servos on the joints, kv and ``forcerange`` = the torque
              limit: what a MuJoCo user would write.  At a 4 ms step they do not hold this
              machine (see HIP_KV below; docs/simulator.md, "MuJoCo side by side").

drive.py computes the target velocities with host_sim's drive law.  The integrator is MuJoCo's
``discrete`` (constraint solve and implicit update in one, the analogue of ODE's dWorldStep).

The foot pad (spring k, damper c, friction mu): see :func:`pad_solref`.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from xml.sax.saxutils import quoteattr

#: hip height above the ground at the start: the leg's full reach plus this drop, m (sim_model.c)
DROP_M = 0.003
#: the standard gravity host_sim's world has, m/s^2
GRAVITY = 9.81
#: actuator="velocity": the velocity servos' gains (N m s/rad, N s/m).  A saturated MuJoCo
#: actuator contributes no implicit damping (MuJoCo 4.1 changelog), so a servo stiff enough to
#: hold its speed like ODE's motor (kv h / I >> 1) chatters between its force limits on a
#: light leg; these are the best of a small grid (hip 3..100, knee 1..10) at 4 ms
HIP_KV = 30.0
KNEE_KV = 3.0
CAM_KV = 2000.0
#: the motor constraints (actuator="motor"): reference joints' armature (kg m^2 or kg) and
#: servo gain, the cam's force limit (an ideal cam: far above any load), the rows' impedance
REF_ARMATURE = 1000.0
REF_KV = 1.0e7
CAM_FORCE_N = 1000.0
MOTOR_SOLIMP = (0.99, 0.99, 0.001, 0.5, 2.0)
#: the pad's impedance d (solimp d0 = dwidth): small, so that MuJoCo's soft contact is the
#: pad's spring-damper and not a stiffened constraint (see pad_solref)
PAD_IMPEDANCE = 0.01


class MachineError(ValueError):
    """A machine description that cannot be read: the message names the file and the field."""


@dataclass(frozen=True)
class LegMount:
    name: str
    hip_x_m: float
    hip_y_m: float


@dataclass(frozen=True)
class Machine:
    """The fields of a machine description that the model uses (SI units)."""

    name: str
    legs: tuple[LegMount, ...]
    torso_len_m: float
    torso_width_m: float
    torso_height_m: float
    torso_mass_kg: float
    com_ahead_m: float
    thigh_len_m: float
    thigh_radius_m: float
    thigh_mass_kg: float
    shank_len_m: float
    shank_radius_m: float
    shank_mass_kg: float
    foot_radius_m: float
    foot_mass_kg: float
    pad_k_n_per_m: float
    pad_c_ns_per_m: float
    mu: float
    cam_knee_rad: float
    cam_dead_rad: float
    cam_lift_m: float
    cam_lift_rad: float
    cam_latch_rad: float
    hip_fwd_limit_rad: float
    hip_rear_limit_rad: float
    hip_rest_rad: float
    hip_fwd_speed_radps: float
    hip_accel_radps2: float
    hip_decel_radps2: float
    hip_torque_nm: float
    knee_raised_rad: float
    knee_lowered_switch_rad: float
    knee_overtravel_rad: float
    knee_speed_radps: float
    knee_decel_radps2: float
    knee_torque_nm: float
    hold_gain_per_s: float
    h1_rad: float
    h3_rad: float

    @property
    def mass_kg(self) -> float:
        per_leg = self.thigh_mass_kg + self.shank_mass_kg + self.foot_mass_kg
        return self.torso_mass_kg + len(self.legs) * per_leg

    @property
    def leg_len_m(self) -> float:
        return self.thigh_len_m + self.shank_len_m


def _num(doc: dict[str, Any], path: str, where: str) -> float:
    node: Any = doc
    for key in path.split("."):
        if not isinstance(node, dict) or key not in node:
            raise MachineError(f"{where}: field '{path}' is missing")
        node = node[key]
    if (
        isinstance(node, bool)
        or not isinstance(node, int | float)
        or not math.isfinite(node)
    ):
        raise MachineError(f"{where}: field '{path}' is not a number")
    return float(node)


def parse_machine(doc: Any, where: str) -> Machine:
    """A machine from a parsed description (``where`` names it in messages)."""
    if not isinstance(doc, dict):
        raise MachineError(f"{where}: not a JSON object")
    legs_doc = doc.get("legs")
    if not isinstance(legs_doc, list) or not legs_doc:
        raise MachineError(f"{where}: field 'legs' is not a non-empty list")
    legs = []
    for i, leg in enumerate(legs_doc):
        if not isinstance(leg, dict) or not isinstance(leg.get("name"), str):
            raise MachineError(f"{where}: field 'legs[{i}].name' is missing")
        legs.append(
            LegMount(
                leg["name"],
                _num(leg, "hip_x_m", f"{where}: legs[{i}]"),
                _num(leg, "hip_y_m", f"{where}: legs[{i}]"),
            )
        )

    def n(path: str) -> float:
        return _num(doc, path, where)

    return Machine(
        name=str(doc.get("name", Path(where).stem)),
        legs=tuple(legs),
        torso_len_m=n("torso.length_m"),
        torso_width_m=n("torso.width_m"),
        torso_height_m=n("torso.height_m"),
        torso_mass_kg=n("torso.mass_kg"),
        com_ahead_m=n("torso.com_ahead_of_hips_m"),
        thigh_len_m=n("thigh.length_m"),
        thigh_radius_m=n("thigh.radius_m"),
        thigh_mass_kg=n("thigh.mass_kg"),
        shank_len_m=n("shank.length_m"),
        shank_radius_m=n("shank.radius_m"),
        shank_mass_kg=n("shank.mass_kg"),
        foot_radius_m=n("foot.radius_m"),
        foot_mass_kg=n("foot.mass_kg"),
        pad_k_n_per_m=n("foot.pad_stiffness_n_per_m"),
        pad_c_ns_per_m=n("foot.pad_damping_ns_per_m"),
        mu=n("foot.friction_mu"),
        cam_knee_rad=n("cam.disengaged_knee_rad"),
        cam_dead_rad=n("cam.dead_knee_rad"),
        cam_lift_m=n("cam.lift_m"),
        cam_lift_rad=n("cam.lift_fade_hip_rad"),
        cam_latch_rad=n("cam.latch_knee_rad"),
        hip_fwd_limit_rad=n("hip.forward_limit_rad"),
        hip_rear_limit_rad=n("hip.rear_limit_rad"),
        hip_rest_rad=n("hip.swing_rest_rad"),
        hip_fwd_speed_radps=n("hip.forward_speed_radps"),
        hip_accel_radps2=n("hip.swing_accel_radps2"),
        hip_decel_radps2=n("hip.swing_decel_radps2"),
        hip_torque_nm=n("hip.torque_nm"),
        knee_raised_rad=n("knee.raised_rad"),
        knee_lowered_switch_rad=n("knee.lowered_switch_rad"),
        knee_overtravel_rad=n("knee.overtravel_rad"),
        knee_speed_radps=n("knee.speed_radps"),
        knee_decel_radps2=n("knee.decel_radps2"),
        knee_torque_nm=n("knee.torque_nm"),
        hold_gain_per_s=n("hold_gain_per_s"),
        h1_rad=n("hip.h1_rad"),
        h3_rad=n("hip.h3_rad"),
    )


def load_machine(path: Path) -> Machine:
    """Read machines/NAME.json (or another description)."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as e:
        raise MachineError(f"{path}: cannot read: {e.strerror}") from None
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as e:
        raise MachineError(
            f"{path}: line {e.lineno}: not valid JSON ({e.msg})"
        ) from None
    return parse_machine(doc, str(path))


# ---- inertia, as ODE's dMass functions compute it -------------------------------------------


def capsule_inertia(
    mass: float, radius: float, length: float
) -> tuple[float, float, float]:
    """Principal moments (Ixx, Iyy, Izz) about its centre of a solid capsule along z (cylinder
    ``length`` plus two hemispherical caps) of total ``mass``: ODE's dMassSetCapsuleTotal."""
    m1 = math.pi * radius * radius * length  # cylinder (unit density)
    m2 = 4.0 / 3.0 * math.pi * radius**3  # both caps
    ia = m1 * (0.25 * radius * radius + length * length / 12.0) + m2 * (
        0.4 * radius * radius + 0.375 * radius * length + 0.25 * length * length
    )
    ib = (0.5 * m1 + 0.4 * m2) * radius * radius
    s = mass / (m1 + m2)
    return (ia * s, ia * s, ib * s)


def box_inertia(
    mass: float, lx: float, ly: float, lz: float
) -> tuple[float, float, float]:
    """Principal moments of a solid box (full side lengths): ODE's dMassSetBoxTotal."""
    return (
        mass * (ly * ly + lz * lz) / 12.0,
        mass * (lx * lx + lz * lz) / 12.0,
        mass * (lx * lx + ly * ly) / 12.0,
    )


def sphere_inertia(mass: float, radius: float) -> tuple[float, float, float]:
    """Principal moments of a solid sphere: ODE's dMassSetSphereTotal."""
    i = 0.4 * mass * radius * radius
    return (i, i, i)


# ---- the gait's posture and speeds (host_sim/src/sim_plan.c) --------------------------------


@dataclass(frozen=True)
class Plan:
    """What host_sim derives from the gait: per leg the initial hip angle, the transfer
    (FORWARD) and support (REARWARD) hip speeds."""

    init_hip_rad: tuple[float, ...]
    hip_fwd_speed_radps: tuple[float, ...]
    hip_rear_speed_radps: tuple[float, ...]


def make_plan(
    m: Machine,
    matrix: list[str],
    durations_s: list[float],
    cycle_s: float,
    speed_scale: list[float] | None = None,
) -> Plan:
    """sim_plan_make + sim_plan_configure for a gait: ``matrix`` rows as host_sim's summary
    writes them (character i = leg i+1, '1' = raised), ``durations_s`` the rows' durations."""
    legs = len(m.legs)
    if len(matrix) != len(durations_s) or not matrix:
        raise ValueError("the gait needs as many durations as rows, at least one")
    if any(len(row) != legs for row in matrix):
        raise ValueError(f"a gait row does not have the machine's {legs} legs")
    scale = speed_scale if speed_scale is not None else [1.0] * legs
    total = sum(durations_s)
    # the durations may be given in any unit: host_sim scales them to the cycle time
    dur = [d * cycle_s / total for d in durations_s]
    stroke = m.h3_rad - m.hip_rest_rad
    init, fwd, rear = [], [], []
    for i in range(legs):
        t = down = touchdown = 0.0
        for r, row in enumerate(matrix):
            prev = matrix[r - 1]
            now_up, before_up = row[i] == "1", prev[i] == "1"
            if before_up and not now_up:
                touchdown = t
            if not now_up:
                down += dur[r]
            t += dur[r]
        support_s = down
        nominal = stroke / support_s if support_s > 0 else 0.0
        rear.append(nominal * scale[i])
        fwd.append(m.hip_fwd_speed_radps * scale[i])
        since = math.fmod(cycle_s - touchdown, cycle_s)
        raised = since >= support_s - 1e-9
        th = m.hip_rest_rad if raised else m.hip_rest_rad + nominal * since
        if not raised and th < m.h1_rad + 0.005:
            th = m.h1_rad + 0.005
        init.append(th)
    return Plan(tuple(init), tuple(fwd), tuple(rear))


# ---- the foot cam (sim_model.c: cam_extension, foot_lift) -----------------------------------


def cam_extension(m: Machine, th: float, lift: float) -> float:
    """How far the cam puts the foot beyond the shank's end, m (down = +): with the knee
    straight the foot stays ``leg_len - lift`` below the hip at any hip angle th."""
    return (m.leg_len_m - lift) / math.cos(th) - m.leg_len_m


def initial_release_rad(m: Machine, th0: float) -> float:
    """The lift latch's release angle a leg starts with (sim_model_create): a leg placed at the
    swing's rest angle is raised (its lift fades as the hip leaves it), a support leg is down."""
    return th0 if th0 <= m.hip_rest_rad + 1e-9 else -1e9


def lift_m(m: Machine, latched: bool, release_rad: float, th: float) -> float:
    """The foot lift (sim_model.c foot_lift): full while latched, then fading out over
    ``cam_lift_rad`` of hip travel from where the straightened knee released it."""
    if latched:
        return m.cam_lift_m
    f = 1.0 - (th - release_rad) / m.cam_lift_rad
    return m.cam_lift_m * min(1.0, max(0.0, f))


def hip_height_m(m: Machine) -> float:
    """The hips' height at the start (sim_model_create): full reach plus foot radius plus the
    drop onto the pads."""
    return m.leg_len_m + m.foot_radius_m + DROP_M


def hip_positions(m: Machine) -> list[tuple[float, float, float]]:
    """Each hip in the torso's frame (its centre): the description's hip positions, shifted back
    by the torso's centre of mass lead."""
    return [(leg.hip_x_m - m.com_ahead_m, leg.hip_y_m, 0.0) for leg in m.legs]


def initial_qpos(m: Machine, plan: Plan) -> list[float]:
    """qpos of the start pose: the torso level at hip height, every knee straight, every hip at
    its plan angle, every cam at its extension for that angle."""
    q = [0.0, 0.0, hip_height_m(m), 1.0, 0.0, 0.0, 0.0]
    for th in plan.init_hip_rad:
        rel = initial_release_rad(m, th)
        q += [th, 0.0, cam_extension(m, th, lift_m(m, False, rel, th))]
    return q


# ---- the foot pad ---------------------------------------------------------------------------


def pad_solref(
    k_n_per_m: float, c_ns_per_m: float, inv_mass_per_kg: float
) -> tuple[float, float]:
    """The pad's spring k (N/m) and damper c (N s/m) as MuJoCo's direct ``solref`` =
    (-stiffness, -damping).

    host_sim gives ODE the pad as ERP = h k / (h k + c), CFM = 1 / (h k + c): a true
    spring-damper, force per metre of penetration and per m/s.  MuJoCo's constraints are
    mass-normalised: a contact row follows  a + d (b v + k' r) = (1 - d) a0  with, in the direct
    format, b = damping / d_w and k' = stiffness d(r) / d_w^2 (docs: "Solver parameters"); with
    a constant impedance d = d0 = d_w (pad_solimp) the force the solver gives the row is about
    (stiffness r + damping v) / ((1 - d) A), A the row's approximate inverse mass (MuJoCo's
    efc_diagApprox: for a foot-ground contact, body_invweight0 of the foot's body).  So
    stiffness = k A and damping = c A give the pad's k and c in newtons, to within d (small:
    the row is the pad, not a stiffened constraint).  ``inv_mass_per_kg`` is that A, read from
    the compiled model (run.build_model: 26.46 /kg quadruped, 26.32 /kg hexapod), or an estimate.
    Measured (docs/simulator.md): standing, the quadruped's feet carry 7.7-10.0 N at
    1.27-1.65 mm, k x deflection, as in ODE.
    """
    if inv_mass_per_kg <= 0:
        raise ValueError("the contact's inverse mass must be positive")
    return (-k_n_per_m * inv_mass_per_kg, -c_ns_per_m * inv_mass_per_kg)


def pad_solimp(d: float | None = None) -> tuple[float, float, float, float, float]:
    """A constant impedance d (d0 = d_width; default PAD_IMPEDANCE): see :func:`pad_solref`."""
    if d is None:
        d = PAD_IMPEDANCE
    return (d, d, 0.001, 0.5, 2.0)


# ---- MJCF -----------------------------------------------------------------------------------


def _v(*xs: float) -> str:
    return quoteattr(" ".join(f"{x:.10g}" for x in xs))


def _motor_refs(m: Machine) -> list[str]:
    """The reference bodies of the motor constraints: one free-standing joint each, heavy
    (armature), its velocity the motor's target (a stiff velocity servo holds it)."""
    out = []
    for leg in m.legs:
        for j, kind, axis in (
            ("hip", "hinge", "0 1 0"),
            ("knee", "hinge", "0 1 0"),
            ("cam", "slide", "1 0 0"),
        ):
            out += [
                f'    <body name="{leg.name}_{j}_ref">',
                (
                    f'      <joint name="{leg.name}_{j}_ref" type="{kind}" axis="{axis}"'
                    f" armature={_v(REF_ARMATURE)}/>"
                ),
                '      <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>',
                "    </body>",
            ]
    return out


def _motor_tendons(m: Machine, step_s: float) -> list[str]:
    """ODE's joint motor (dParamVel, dParamFMax) in MuJoCo: a fixed tendon joint - reference
    with friction loss = the torque limit: a velocity constraint, bounded by the limit, that
    holds the joint's velocity at the reference's."""
    out = ["  <tendon>"]
    for leg in m.legs:
        for j, fmax in (
            ("hip", m.hip_torque_nm),
            ("knee", m.knee_torque_nm),
            ("cam", CAM_FORCE_N),
        ):
            out += [
                (
                    f'    <fixed name="{leg.name}_{j}_motor" frictionloss={_v(fmax)}'
                    f" solreffriction={_v(2 * step_s, 1)} solimpfriction={_v(*MOTOR_SOLIMP)}>"
                ),
                f'      <joint joint="{leg.name}_{j}" coef="1"/>',
                f'      <joint joint="{leg.name}_{j}_ref" coef="-1"/>',
                "    </fixed>",
            ]
    return out + ["  </tendon>"]


def mjcf(
    m: Machine,
    plan: Plan,
    step_s: float = 0.004,
    pad_inv_mass_per_kg: float | None = None,
    integrator: str = "discrete",
    actuator: str = "motor",
) -> str:
    """The MJCF of machine ``m`` starting in the pose of ``plan`` (keyframe "start")."""
    legs = len(m.legs)
    if len(plan.init_hip_rad) != legs:
        raise ValueError(
            f"the plan has {len(plan.init_hip_rad)} legs, the machine {legs}"
        )
    # without the compiled model's inverse mass: 1 / the mass one foot carries on average
    a = pad_inv_mass_per_kg if pad_inv_mass_per_kg is not None else legs / m.mass_kg
    sr = pad_solref(m.pad_k_n_per_m, m.pad_c_ns_per_m, a)
    si = pad_solimp()
    lt, ls = m.thigh_len_m, m.shank_len_m
    ti = capsule_inertia(m.thigh_mass_kg, m.thigh_radius_m, lt)
    shi = capsule_inertia(m.shank_mass_kg, m.shank_radius_m, ls)
    fi = sphere_inertia(m.foot_mass_kg, m.foot_radius_m)
    bi = box_inertia(m.torso_mass_kg, m.torso_len_m, m.torso_width_m, m.torso_height_m)
    z0 = hip_height_m(m)
    out = [
        f'<mujoco model="{m.name}">',
        '  <compiler angle="radian" autolimits="true"/>',
        (
            f"  <option timestep={_v(step_s)} gravity={_v(0, 0, -GRAVITY)}"
            f' integrator="{integrator}" cone="pyramidal"/>'
        ),
        "  <default>",
        '    <geom contype="0" conaffinity="0"/>',
        f"    <joint solreflimit={_v(2 * step_s, 1)}/>",
        '    <default class="pad">',
        (
            f'      <geom contype="1" conaffinity="0" condim="3" friction={_v(m.mu, 0, 0)}'
            f" solref={_v(*sr)} solimp={_v(*si)}/>"
        ),
        "    </default>",
        "  </default>",
        "  <worldbody>",
        (
            f'    <geom name="ground" type="plane" size="0 0 1" contype="0" conaffinity="1"'
            f' condim="3" friction={_v(m.mu, 0, 0)} solref={_v(*sr)} solimp={_v(*si)}/>'
        ),
        f'    <body name="torso" pos={_v(0, 0, z0)}>',
        '      <freejoint name="torso"/>',
        f'      <inertial pos="0 0 0" mass={_v(m.torso_mass_kg)} diaginertia={_v(*bi)}/>',
        (
            f'      <geom name="torso" type="box" class="pad" size='
            f"{_v(m.torso_len_m / 2, m.torso_width_m / 2, m.torso_height_m / 2)}/>"
        ),
    ]
    for leg, hip in zip(m.legs, hip_positions(m), strict=True):
        nm = leg.name
        out += [
            f'      <body name="{nm}_thigh" pos={_v(*hip)}>',
            (
                f'        <joint name="{nm}_hip" type="hinge" axis="0 1 0"'
                f" range={_v(m.hip_fwd_limit_rad, m.hip_rear_limit_rad)}/>"
            ),
            (
                f"        <inertial pos={_v(0, 0, -lt / 2)} mass={_v(m.thigh_mass_kg)}"
                f" diaginertia={_v(*ti)}/>"
            ),
            (
                f'        <geom name="{nm}_thigh" type="capsule" fromto={_v(0, 0, 0, 0, 0, -lt)}'
                f" size={_v(m.thigh_radius_m)}/>"
            ),
            f'        <body name="{nm}_shank" pos={_v(0, 0, -lt)}>',
            (
                f'          <joint name="{nm}_knee" type="hinge" axis="0 1 0"'
                f" range={_v(-m.knee_overtravel_rad, m.knee_raised_rad)}/>"
            ),
            (
                f"          <inertial pos={_v(0, 0, -ls / 2)} mass={_v(m.shank_mass_kg)}"
                f" diaginertia={_v(*shi)}/>"
            ),
            (
                f'          <geom name="{nm}_shank" type="capsule" fromto={_v(0, 0, 0, 0, 0, -ls)}'
                f" size={_v(m.shank_radius_m)}/>"
            ),
            f'          <body name="{nm}_foot" pos={_v(0, 0, -ls)}>',
            f'            <joint name="{nm}_cam" type="slide" axis="0 0 -1"/>',
            f'            <inertial pos="0 0 0" mass={_v(m.foot_mass_kg)} diaginertia={_v(*fi)}/>',
            (
                f'            <geom name="{nm}_foot" type="sphere" class="pad"'
                f" size={_v(m.foot_radius_m)}/>"
            ),
            "          </body>",
            "        </body>",
            "      </body>",
        ]
    out += ["    </body>"]
    if actuator == "motor":
        out += _motor_refs(m)
    out += ["  </worldbody>"]
    if actuator == "motor":
        out += _motor_tendons(m, step_s)
    out += ["  <actuator>"]
    for leg in m.legs:
        nm = leg.name
        if actuator == "motor":
            out += [
                f'    <velocity name="{nm}_{j}" joint="{nm}_{j}_ref" kv={_v(REF_KV)}/>'
                for j in ("hip", "knee", "cam")
            ]
            continue
        out += [
            (
                f'    <velocity name="{nm}_hip" joint="{nm}_hip" kv={_v(HIP_KV)}'
                f" forcerange={_v(-m.hip_torque_nm, m.hip_torque_nm)}/>"
            ),
            (
                f'    <velocity name="{nm}_knee" joint="{nm}_knee" kv={_v(KNEE_KV)}'
                f" forcerange={_v(-m.knee_torque_nm, m.knee_torque_nm)}/>"
            ),
            f'    <velocity name="{nm}_cam" joint="{nm}_cam" kv={_v(CAM_KV)}/>',
        ]
    out += [
        "  </actuator>",
        "  <keyframe>",
        f'    <key name="start" qpos={_v(*initial_qpos(m, plan))}/>',
        "  </keyframe>",
        "</mujoco>",
        "",
    ]
    return "\n".join(out)
