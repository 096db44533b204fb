"""The open-loop command of a maneuver (Figs 2.14–2.16): its quasi-static trim sequence played out in time.

The command is the trim sequence of ``results/trim/maneuvers.parquet`` (elevator, flaperon, wing
incidence, boom angle, tail incidence and thrust as functions of the schedule parameter
s ∈ [0, 1]), played out with

    s(t) = clip((t − t_start) / (t_end − t_start), 0, 1),

so it is constant before t_start and after t_end. Between the trim points it is interpolated in s
(linear, or PCHIP); the boom rate θ̇_b that drives the morphing inertia term −İ_y q / I_y of
:func:`perchpipe.flight.dynamics.body_rhs` is the derivative of that interpolant (zero outside
the window).
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from numpy.typing import NDArray
from scipy.interpolate import PchipInterpolator

from perchpipe.aircraft.loads import Controls
from perchpipe.flight.dynamics import body_state

__all__ = [
    "CHANNELS",
    "INTERPOLATIONS",
    "TrimSchedule",
    "constant_schedule",
    "schedule_from_trim",
    "trim_initial_state",
]

FloatArray = NDArray[np.float64]

INTERPOLATIONS = ("linear", "pchip")

#: Commanded channels: (Controls field, trim-frame column, degrees -> radians?)
CHANNELS: tuple[tuple[str, str, bool], ...] = (
    ("elevator_rad", "elevator_deg", True),
    ("flaperon_rad", "flaperon_deg", True),
    ("incidence_rad", "incidence_deg", True),
    ("boom_rad", "boom_deg", True),
    ("tail_incidence_rad", "tail_incidence_deg", True),
    ("thrust_N", "thrust_N", False),
)
_BOOM = [name for name, _, _ in CHANNELS].index("boom_rad")  # the boom channel: its rate drives İ_y


@dataclass(frozen=True, eq=False)
class TrimSchedule:
    """Command t -> :class:`Controls` from a trim sequence over s ∈ [0, 1] (see module doc).

    ``coeffs[k, i, j]`` is the s^(3−k) coefficient of channel j on knot interval i (local
    variable s − knots[i]); linear interpolation has k = 0, 1 zero.
    """

    t_start_s: float
    t_end_s: float
    knots: FloatArray
    coeffs: FloatArray
    interpolation: str = "linear"
    name: str = ""
    _knot_list: list[float] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_knot_list", [float(k) for k in self.knots])

    @property
    def duration_s(self) -> float:
        return self.t_end_s - self.t_start_s

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """Times where the command is not smooth: the window ends and the trim knots."""
        return tuple(self.t_start_s + s * self.duration_s for s in self._knot_list)

    def s_of(self, t: float) -> float:
        return min(max((float(t) - self.t_start_s) / self.duration_s, 0.0), 1.0)

    def channels(self, t: float, side: int = 1) -> tuple[list[float], float]:
        """Channel values and the boom rate at t; ``side`` = +1 (−1): the limit from the right (left)."""
        s = self.s_of(t)
        inside = (
            (self.t_start_s < t < self.t_end_s)
            or (side > 0 and t == self.t_start_s)
            or (side < 0 and t == self.t_end_s)
        )
        knots = self._knot_list
        i = bisect.bisect_right(knots, s) - 1 if side > 0 else bisect.bisect_left(knots, s) - 1
        i = min(max(i, 0), len(knots) - 2)
        ds = s - knots[i]
        c = self.coeffs[:, i, :]
        values = (((c[0] * ds + c[1]) * ds + c[2]) * ds + c[3]).tolist()
        rate = 0.0
        if inside:
            cb = c[:, _BOOM]
            rate = float((3.0 * cb[0] * ds + 2.0 * cb[1]) * ds + cb[2]) / self.duration_s
        return values, rate

    def __call__(self, t: float, side: int = 1) -> Controls:
        values, rate = self.channels(t, side)
        return Controls(*values, boom_rate_radps=rate)


def schedule_from_trim(
    maneuver_frame: pd.DataFrame,
    t_start_s: float,
    t_end_s: float,
    *,
    interpolation: str = "linear",
) -> TrimSchedule:
    """Open-loop command of one maneuver from its trim sequence (rows of ``trim/maneuvers``).

    Needs the columns ``s`` and those of :data:`CHANNELS`; every row must be trimmed (a command
    through an untrimmed point is undefined, so it is refused with the offending rows named).
    """
    if not t_end_s > t_start_s:
        raise ValueError(f"schedule_from_trim: t_end_s ({t_end_s}) must exceed t_start_s ({t_start_s})")
    if interpolation not in INTERPOLATIONS:
        raise ValueError(f"schedule_from_trim: interpolation {interpolation!r} is not one of {INTERPOLATIONS}")
    missing = [c for c in ("s", *(col for _, col, _ in CHANNELS)) if c not in maneuver_frame]
    if missing:
        raise ValueError(f"schedule_from_trim: trim frame lacks column(s) {missing}")
    frame = maneuver_frame.sort_values("s")
    name = str(frame["maneuver"].iloc[0]) if "maneuver" in frame and len(frame) else ""
    if "status" in frame:
        bad = frame[frame["status"] != "trimmed"]
        if len(bad):
            raise ValueError(
                f"maneuver {name!r}: untrimmed points in the sequence at s = {bad['s'].round(4).tolist()} "
                f"(status {sorted(set(bad['status']))}); the command is undefined there"
            )
    s = frame["s"].to_numpy(dtype=float)
    if s.size < 2 or np.any(np.diff(s) <= 0) or s[0] != 0.0 or s[-1] != 1.0:
        raise ValueError(
            f"maneuver {name!r}: s must increase strictly from 0 to 1 over at least two rows, got {s.tolist()}"
        )
    values = np.column_stack(
        [np.radians(frame[col].to_numpy(float)) if deg else frame[col].to_numpy(float) for _, col, deg in CHANNELS]
    )
    if not np.all(np.isfinite(values)):
        raise ValueError(f"maneuver {name!r}: non-finite command values in the trim sequence")
    if interpolation == "pchip":
        coeffs = PchipInterpolator(s, values, axis=0).c  # (4, n-1, channels)
    else:
        slope = np.diff(values, axis=0) / np.diff(s)[:, None]
        zeros = np.zeros_like(slope)
        coeffs = np.stack([zeros, zeros, slope, values[:-1]])
    return TrimSchedule(float(t_start_s), float(t_end_s), s, np.ascontiguousarray(coeffs), interpolation, name)


def trim_initial_state(maneuver_frame: pd.DataFrame) -> FloatArray:
    """[u, w, q, θ, x, h] of the first trim point: body_state(V0, α0, 0, α0) (level flight)."""
    first = maneuver_frame.sort_values("s").iloc[0]
    alpha = math.radians(float(first["alpha_deg"]))
    theta = alpha + math.radians(float(first.get("gamma_deg", 0.0)))
    return body_state(float(first["V_mps"]), alpha, 0.0, theta)


def constant_schedule(controls: Controls) -> Callable[[float], Controls]:
    """Command that holds ``controls`` (no boom motion)."""
    held = controls.with_(boom_rate_radps=0.0)
    return lambda t: held
