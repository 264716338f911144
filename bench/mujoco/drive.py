"""host_sim's ternary actuators and foot cam, per step, for the MuJoCo model (a port of
sim_model.c: sim_model_set_cmd, drive, approach, knee_drive, foot_latch, the cam in
sim_model_step).  Pure Python: it computes target velocities, whoever steps the physics.

A leg command is host_sim's byte (bits 0-1 hip, bits 2-3 knee; 0 LOCKED, 1 FORWARD, 2 REARWARD):

  LOCKED    hold the angle the joint had when the lock began: velocity -rate (angle - held),
            rate = (1 - exp(-gain h)) / h, the first-order hold of ``hold_gain_per_s``
            discretised exactly for the step h (sim_model.c hold_velocity)
  FORWARD   hip: the swing, foot forward, to the rest angle (decelerating into it, accelerating
            out of rest no faster than the swing's acceleration limit); knee: raise to its stop
  REARWARD  hip: the support stroke at the gait's speed; knee: lower to straight
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .mjcf import Machine, Plan, cam_extension, initial_release_rad, lift_m

LOCKED, FORWARD, REARWARD = 0, 1, 2


def decode(byte: int) -> tuple[int, int]:
    """(hip, knee) of a leg command byte (host_sim's --bench record)."""
    return byte & 3, (byte >> 2) & 3


def approach(
    angle: float, target: float, speed: float, decel: float, step_s: float
) -> float:
    """A drive that runs toward ``target`` and stops there (sim_model.c approach): the commanded
    signed speed, but no faster than it can still stop at ``decel`` and than reaches the target
    within this step; past its target (pushed there) it holds still."""
    d = target - angle
    if d * speed <= 0.0:
        return 0.0
    ad = abs(d)
    v = min(abs(speed), math.sqrt(2.0 * decel * ad), ad / step_s)
    return -v if d < 0 else v


@dataclass
class LegDrive:
    """One leg's drive state."""

    ext: float
    latched: bool
    release_rad: float
    hip_cmd: int = LOCKED
    knee_cmd: int = LOCKED
    hip_hold: float = 0.0
    knee_hold: float = 0.0


class Drive:
    """The drive law of every leg of a machine for one gait's plan, at a fixed step."""

    def __init__(self, m: Machine, plan: Plan, step_s: float) -> None:
        self.m = m
        self.plan = plan
        self.step_s = step_s
        #: the locked joints' loop: 1 - exp(-g h) of the error removed per step
        self.hold_rate_per_s = (1.0 - math.exp(-m.hold_gain_per_s * step_s)) / step_s
        self.legs: list[LegDrive] = []
        for th in plan.init_hip_rad:
            rel = initial_release_rad(m, th)
            self.legs.append(
                LegDrive(
                    ext=cam_extension(m, th, lift_m(m, False, rel, th)),
                    latched=False,
                    release_rad=rel,
                    hip_hold=th,
                )
            )

    def set_cmd(self, i: int, byte: int, hip_rad: float, knee_rad: float) -> None:
        """A leg's command (sim_model_set_cmd): a joint that becomes LOCKED holds where it is."""
        leg = self.legs[i]
        hip, knee = decode(byte)
        if hip == LOCKED and leg.hip_cmd != LOCKED:
            leg.hip_hold = hip_rad
        if knee == LOCKED and leg.knee_cmd != LOCKED:
            leg.knee_hold = knee_rad
        leg.hip_cmd, leg.knee_cmd = hip, knee

    def cam(self, i: int, th: float, kn: float) -> float:
        """The cam's extension for this step (the latch updated first), m."""
        m, leg = self.m, self.legs[i]
        if kn > m.cam_latch_rad:
            leg.latched = True
        elif leg.latched and kn < m.knee_lowered_switch_rad:
            leg.latched = False
            leg.release_rad = th
        ext = cam_extension(m, th, lift_m(m, leg.latched, leg.release_rad, th))
        engage = (m.cam_knee_rad - kn) / (m.cam_knee_rad - m.cam_dead_rad)
        ext *= min(1.0, max(0.0, engage))
        leg.ext = ext
        return ext

    def hip_velocity(self, i: int, th: float, rate: float) -> float:
        """The hip motor's target velocity, rad/s."""
        m, leg = self.m, self.legs[i]
        if leg.hip_cmd == FORWARD:
            fwd = self.plan.hip_fwd_speed_radps[i]
            v = approach(th, m.hip_rest_rad, -fwd, m.hip_decel_radps2, self.step_s)
            vmax = abs(rate) + m.hip_accel_radps2 * self.step_s
            return max(v, -vmax)
        if leg.hip_cmd == REARWARD:
            return self.plan.hip_rear_speed_radps[i]
        return -self.hold_rate_per_s * (th - leg.hip_hold)

    def knee_velocity(self, i: int, kn: float) -> float:
        """The knee motor's target velocity, rad/s."""
        m, leg = self.m, self.legs[i]
        if leg.knee_cmd == FORWARD:
            return approach(
                kn,
                m.knee_raised_rad,
                m.knee_speed_radps,
                m.knee_decel_radps2,
                self.step_s,
            )
        if leg.knee_cmd == REARWARD:
            return approach(
                kn, 0.0, -m.knee_speed_radps, m.knee_decel_radps2, self.step_s
            )
        return -self.hold_rate_per_s * (kn - leg.knee_hold)
