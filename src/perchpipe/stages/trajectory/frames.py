"""The case frame: an optimum as a Parquet-ready frame (dive then climb, the perch at the origin,
nondimensional and SI columns), and the elevator-authority fraction measured on it."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from perchpipe.flight.perching import STATE, Scales
from perchpipe.ocp import aircraft, point_mass
from perchpipe.ocp.aircraft import rate_name


def _frame_point_mass(
    dive: point_mass.TrajectoryResult | None, climb: point_mass.TrajectoryResult, sc: Scales
) -> pd.DataFrame:
    parts = []
    t0 = 0.0
    for phase, r in (("dive", dive), ("climb", climb)):
        if r is None:
            continue
        x, h = r.state("x"), r.state("h")
        if phase == "dive":  # the dive ends where the climb starts
            x = x + (climb.state("x")[0] - x[-1])
            h = h + (climb.state("h")[0] - h[-1])
        alpha, gamma = r.control("alpha"), r.state("gamma")
        parts.append(
            pd.DataFrame(
                {
                    "phase": phase,
                    "t": t0 + r.t,
                    "V": r.state("V"),
                    "gamma_rad": gamma,
                    "x": x,
                    "h": h,
                    "alpha_rad": alpha,
                    "theta_rad": alpha + gamma,
                    "thrust_to_weight": r.control("thrust"),
                }
            )
        )
        t0 += r.t_final
    return _with_si(pd.concat(parts, ignore_index=True), sc)


def _with_si(frame: pd.DataFrame, sc: Scales) -> pd.DataFrame:
    frame["t_s"] = frame["t"] * sc.time_s
    frame["V_mps"] = frame["V"] * sc.speed_mps
    frame["x_m"] = frame["x"] * sc.length_m
    frame["h_m"] = frame["h"] * sc.length_m
    return frame


UNITS = {
    "t": "sqrt(l/g)",
    "V": "sqrt(g l)",
    "x": "l",
    "h": "l",
    "q": "rad per sqrt(l/g)",
    "thrust_to_weight": "T/W",
    "p_body": "-",
    "p_wing": "-",
    "p_tail": "-",
    "dCM_up": "-",
    "dCM_down": "-",
    **{
        f"{a}_rate": "rad per sqrt(l/g) (the collocation's control)"
        for a in ("incidence", "boom", "tail_incidence", "elevator")
    },
}


def _frame_aircraft(res: aircraft.PerchResult, sc: Scales, authority: Mapping[str, np.ndarray]) -> pd.DataFrame:
    parts = []
    t0 = 0.0
    for phase, r in (("dive", res.dive), ("climb", res.climb)):
        if r.status == "not_attempted":
            continue
        cols = {"phase": phase, "t": t0 + r.t}
        for column, name in zip(("V", "gamma_rad", "q", "theta_rad", "x", "h", "p_body", "p_wing", "p_tail"), STATE):
            cols[column] = r.state(name)
        cols["alpha_rad"] = r.alpha
        cols["thrust_to_weight"] = r.control("thrust_to_weight")
        for name in ("incidence_rad", "boom_rad", "tail_incidence_rad", "elevator_rad"):
            if name in r.actuators:
                cols[name] = r.state(name)
                cols[name.replace("_rad", "_rate")] = r.control(rate_name(name))
            else:
                cols[name] = float(getattr(res.cruise.controls, name))
                cols[name.replace("_rad", "_rate")] = 0.0
        for key in ("dCM_up", "dCM_down", "CM"):
            cols[key] = authority[phase][key]
        parts.append(pd.DataFrame(cols))
        t0 += r.t_final
    return _with_si(pd.concat(parts, ignore_index=True), sc)


def authority_both_fraction(
    t: np.ndarray, dCM_up: np.ndarray, dCM_down: np.ndarray, *, retained: float = 0.25
) -> float:
    """Fraction of the manoeuvre's time during which the elevator can still change C_M both
    ways (Fig. 3.23's claim): |ΔC_M| of each direction at least ``retained`` times
    its value at the start (cruise). Time-weighted with the trapezoidal rule on ``t``."""
    t, up, down = (np.asarray(v, dtype=float) for v in (t, dCM_up, dCM_down))
    ref_up, ref_down = abs(up[0]), abs(down[0])
    if t.size < 2 or ref_up == 0 or ref_down == 0:
        return float("nan")
    both = ((np.abs(up) >= retained * ref_up) & (np.abs(down) >= retained * ref_down)).astype(float)
    return float(np.trapezoid(both, t) / (t[-1] - t[0]))
