"""The case frame, both ways: an optimum as a Parquet-ready frame (dive then climb, the perch at
the origin, nondimensional and SI columns), the elevator-authority fraction measured on it, and a
frame read back as a warm start of another case (:func:`perch_guess_from_frame`,
:func:`climb_guess_from_frame`)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from perchpipe.flight.perching import STATE, Scales
from perchpipe.ocp import aircraft, aircraft_phases, point_mass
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


def perch_guess_from_frame(
    frame: pd.DataFrame, problem: aircraft.AircraftProblem, cruise: aircraft.CruiseState
) -> aircraft.PerchResult | None:
    """A warm start for :func:`perch.perch_joint` from another case's time histories
    (its Parquet frame): e.g. the optimum at a lower T/W, which is a feasible point of a
    problem with more thrust (nested feasible sets). Actuator rates are the frame's
    ``*_rate`` columns (differentiated angles for a frame without them, or where a conventional
    optimum's elevator is mapped onto the tail incidence). None if the frame lacks a dive or a
    climb phase."""
    phases = {}
    from_conventional = problem.configuration == "morphing" and np.ptp(frame["elevator_rad"].to_numpy(dtype=float)) > 0
    for phase in ("dive", "climb"):
        part = frame[frame["phase"] == phase]
        if len(part) < 3:
            return None
        t = part["t"].to_numpy(dtype=float)
        t = t - t[0]
        angles = [part[name].to_numpy(dtype=float) for name in problem.actuators]
        if from_conventional:
            # a conventional optimum: the tail incidence takes over the elevator's pitch command,
            # scaled by the flap effectiveness (as aircraft_phases.guess_from)
            de = frame["elevator_rad"].to_numpy(dtype=float)
            j = problem.actuators.index("tail_incidence_rad")
            angles[j] = np.clip(
                cruise.controls.tail_incidence_rad
                + aircraft_phases.ELEVATOR_TO_TAIL_INCIDENCE * (part["elevator_rad"].to_numpy(dtype=float) - de[0]),
                *problem.ranges["tail_incidence_rad"],
            )
        states = np.column_stack(
            [
                part[c].to_numpy(dtype=float)
                for c in ("V", "gamma_rad", "q", "theta_rad", "x", "h", "p_body", "p_wing", "p_tail")
            ]
            + angles
        )
        thrust = np.clip(part["thrust_to_weight"].to_numpy(dtype=float), 0.0, problem.thrust_max)
        if phase == "dive":  # the dive's start may hold the cruise's thrust (perchpipe.ocp.aircraft_phases.Segment)
            thrust[0] = np.clip(part["thrust_to_weight"].iloc[0], 0.0, max(problem.thrust_max, cruise.thrust_to_weight))
        # the optimum's own rate controls where the frame has them (older frames: differentiated)
        rates = [
            part[n.replace("_rad", "_rate")].to_numpy(dtype=float)
            if n.replace("_rad", "_rate") in part and not (from_conventional and n == "tail_incidence_rad")
            else np.gradient(a, t)
            for a, n in zip(angles, problem.actuators)
        ]
        rates = [np.clip(r, -problem.rates[n], problem.rates[n]) for r, n in zip(rates, problem.actuators)]
        phases[phase] = aircraft.AircraftTrajectory(
            phase=phase,
            configuration=problem.configuration,
            success=True,
            status="guess",
            cost=float("nan"),
            t_final=float(t[-1]),
            t=t,
            states=states,
            controls=np.column_stack([thrust] + rates),
            actuators=problem.actuators,
            iterations=0,
            wall_time_s=0.0,
            constraint_violation=float("nan"),
        )
    return aircraft.PerchResult(phases["dive"], phases["climb"], cruise, method="guess")


def climb_guess_from_frame(
    frame: pd.DataFrame, n_intervals: int, mesh_grading: float = 0.5
) -> point_mass.TrajectoryResult | None:
    """A point-mass climb optimum read back from its case frame (the ``climb`` rows, which are
    the collocation's own interleaved samples), as a warm start for
    :func:`perchpipe.ocp.point_mass_scan.climb_best`; None if the frame holds no climb on that mesh."""
    part = frame[frame["phase"] == "climb"] if "phase" in frame else frame
    if len(part) != 2 * n_intervals + 1:
        return None
    t = part["t"].to_numpy(dtype=float)
    t = t - t[0]
    states = np.column_stack([part[c].to_numpy(dtype=float) for c in ("V", "gamma_rad", "x", "h")])
    controls = np.column_stack([part[c].to_numpy(dtype=float) for c in ("alpha_rad", "thrust_to_weight")])
    return point_mass.TrajectoryResult(
        method="collocation",
        success=True,
        status="guess",
        undershoot=float(-part["h"].to_numpy(dtype=float)[0]),
        t_final=float(t[-1]),
        t=t,
        states=states,
        controls=controls,
        iterations=0,
        wall_time_s=0.0,
        constraint_violation=0.0,
        extra={"n_intervals": n_intervals, "mesh_grading": mesh_grading, "problem": "nested case"},
    )
