"""Autopilot parameters: guidance, the PID modules of the cascades and the actuators (docs/model.md §2).

They are read from the ``[autopilot]`` tables of the aircraft record.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class PIDGains:
    """One PID module: u = kp e + ki ∫e dt + kd ė_f, ė_f the first-order-filtered derivative.

    Attributes
    ----------
    kp, ki, kd : float
        Proportional, integral [s-1] and derivative [s] gains.
    derivative_tau_s : float
        Time constant of the derivative's low-pass filter [s].
    integrator_limit : float
        Bound on |ki ∫e dt| (anti-windup clamp), in output units.
    output_limit : float
        Saturation of |u|, in output units.
    """

    kp: float
    ki: float
    kd: float
    derivative_tau_s: float
    integrator_limit: float
    output_limit: float


@dataclass(frozen=True)
class FeedForward:
    """PD feed-forward of a rate command: u_ff = k ω_cmd + kd ω̇_cmd (ω̇_cmd filtered with ``derivative_tau_s``)."""

    k: float
    kd: float
    derivative_tau_s: float


@dataclass(frozen=True)
class AttitudeCascade:
    """Roll or pitch: angle error × ``angle_gain`` → rate command (bounded), PID on the rate error + feed-forward.

    ``angle_gain`` in s-1, ``rate_limit_rad_s`` bounds the rate command; the inner PID and the feed-forward
    output a control-surface deflection [rad].
    """

    angle_gain: float
    rate_limit_rad_s: float
    rate: PIDGains
    feed_forward: FeedForward


@dataclass(frozen=True)
class SideslipLoop:
    """Single loop holding β = 0 with the rudder: PID on the sideslip error + feed-forward of the turn's yaw rate."""

    pid: PIDGains
    feed_forward: FeedForward


@dataclass(frozen=True)
class Actuator:
    """Rate limiter (servo speed) → first-order lag (actuator dynamics) → saturation (mechanical limits)."""

    rate_limit: float
    time_constant_s: float
    minimum: float
    maximum: float


@dataclass(frozen=True)
class PursuitGains:
    """Pure-pursuit waypoint guidance: L₁ = max(L₁,min, d + L₁,0) and the acceptance radius R_t [m]."""

    l1_min_m: float
    l1_offset_m: float
    acceptance_radius_m: float


@dataclass(frozen=True)
class AutopilotGains:
    """All parameters of the cascaded autopilot (docs/model.md §2); angles in radians."""

    pursuit: PursuitGains
    heading: PIDGains
    altitude: PIDGains
    airspeed: PIDGains
    roll: AttitudeCascade
    pitch: AttitudeCascade
    sideslip: SideslipLoop
    elevator: Actuator
    aileron: Actuator
    rudder: Actuator
    engine: Actuator

    @classmethod
    def from_record(cls, table: Mapping[str, Any]) -> AutopilotGains:
        """Parse the ``[autopilot]`` tables; keys ending in ``_deg``/``_deg_s`` are converted to radians."""
        return cls(
            pursuit=_build(PursuitGains, table["pursuit"]),
            heading=_build(PIDGains, table["heading"]),
            altitude=_build(PIDGains, table["altitude"]),
            airspeed=_build(PIDGains, table["airspeed"]),
            roll=_cascade(table["roll"]),
            pitch=_cascade(table["pitch"]),
            sideslip=SideslipLoop(
                pid=_build(PIDGains, table["sideslip"]["pid"]),
                feed_forward=_build(FeedForward, table["sideslip"]["feed_forward"]),
            ),
            elevator=_build(Actuator, table["elevator"]),
            aileron=_build(Actuator, table["aileron"]),
            rudder=_build(Actuator, table["rudder"]),
            engine=_build(Actuator, table["engine"]),
        )


def _cascade(table: Mapping[str, Any]) -> AttitudeCascade:
    return AttitudeCascade(
        angle_gain=float(table["angle_gain"]),
        rate_limit_rad_s=math.radians(float(table["rate_limit_deg_s"])),
        rate=_build(PIDGains, table["rate"]),
        feed_forward=_build(FeedForward, table["feed_forward"]),
    )


def _build(kind: type, table: Mapping[str, Any]) -> Any:
    """Instantiate ``kind`` from a table; a ``<field>_deg``/``<field>_deg_s`` key gives the field in radians."""
    values = {}
    for field in dataclasses.fields(kind):
        if field.name in table:
            values[field.name] = float(table[field.name])
            continue
        for suffix in ("_deg", "_deg_s"):
            if field.name + suffix in table:
                values[field.name] = math.radians(float(table[field.name + suffix]))
                break
        else:
            raise KeyError(f"autopilot parameter {field.name!r} is missing")
    unknown = (
        set(table)
        - {f.name for f in dataclasses.fields(kind)}
        - {f.name + s for f in dataclasses.fields(kind) for s in ("_deg", "_deg_s")}
    )
    if unknown:
        raise KeyError(f"unknown autopilot parameters: {', '.join(sorted(unknown))}")
    return kind(**values)
