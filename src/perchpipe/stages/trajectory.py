"""The Chapter 3 perching study: cases from the config, one optimisation per case, artifacts.

A *case* (:class:`Case`) is one optimisation: a point mass, or the conventional or morphing
aircraft, with its α_max, T_max/W, final speed and c.g. The study's cases come from the
``trajectories`` config section (:func:`cases`): sweeps about a baseline, as in the
dissertation's figures (spec §3.3, §3.5):

* point mass: α_max at the baseline T/W, T/W at the baseline α_max, and the final speed; each
  solved over the start-speed scan ``point_mass.start_speeds`` (J(V0) is flat and multimodal,
  spec §3.4), warm-started from its nested, less capable cases (:func:`nested_predecessors`);
* conventional and morphing aircraft: c.g. {stable, neutral, unstable} at the baseline T/W,
  and T/W at the neutral c.g.

:func:`run_case` solves one case (rule ``trajectory``) and writes its time histories — dive
then climb, the perch at the origin, nondimensional and SI columns — with the solver record in
the metadata; :func:`summary_row` is that case's row of ``results/trajectories/summary.parquet``.
A failed or infeasible case is written with its status; it never stops the workflow.
Computer times (wall times of the solves and of the job) are run-dependent, so they stay out of
the artifacts: they go to the job's log and to a timing file of their own (:func:`split_timings`,
``results/timings/trajectories/``) that nothing downstream reads, and the case artifact has the
same bytes whenever its inputs are the same.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from types import SimpleNamespace
from typing import Any

import numpy as np
import pandas as pd

from perchpipe.aero import stall
from perchpipe.aero.aerotable import AeroDatabase
from perchpipe.aircraft import airframe as ac_mod
from perchpipe.flight.dynamics import AircraftModel, place_body_cg
from perchpipe.flight.perching import Scales
from perchpipe.ocp import optimize, optimize_aircraft
from perchpipe.tools.io import Progress, atomic_path, configure_job_log, read_parquet, write_parquet

KINDS = ("point_mass", "conventional", "morphing")


@dataclass(frozen=True)
class Case:
    """One trajectory optimisation (angles in degrees, speeds in √(g l))."""

    name: str
    kind: str
    thrust_to_weight: float
    alpha_max_deg: float
    final_speed: float
    cg: str = "neutral"
    group: str = ""  # the sweep the case belongs to (a figure's legend)


def _num(x: float) -> str:
    return f"{x:g}".replace(".", "p").replace("-", "m")


def cases(cfg: Mapping[str, Any]) -> dict[str, Case]:
    """All cases of the study, by name (deterministic order); raises ValueError naming a bad case."""
    base = cfg["baseline"]
    out: dict[str, Case] = {}

    def add(kind, group, T, amax, vf, cg="neutral"):
        name = f"{kind}_T{_num(T)}_a{_num(amax)}_vf{_num(vf)}" + ("" if kind == "point_mass" else f"_{cg}")
        c = out.get(name) or Case(name, kind, float(T), float(amax), float(vf), cg, group)
        out[name] = c if c.group else replace(c, group=group)

    pm = cfg["point_mass"]
    for amax in pm["alpha_max_deg"]:
        add("point_mass", "alpha_max", base["thrust_to_weight"], amax, base["final_speed"])
    for T in pm["thrust_to_weight"]:
        add("point_mass", "thrust", T, base["alpha_max_deg"], base["final_speed"])
    for vf in pm["final_speed"]:
        add("point_mass", "final_speed", base["thrust_to_weight"], base["alpha_max_deg"], vf)
    for kind in cfg["aircraft"]["configurations"]:
        for cg in cfg["aircraft"]["cg"]:
            add(kind, "cg", base["thrust_to_weight"], base["alpha_max_deg"], base["final_speed"], cg)
        for T in cfg["aircraft"]["thrust_to_weight"]:
            add(kind, "thrust", T, base["alpha_max_deg"], base["final_speed"])
    for kind in cfg["aircraft"].get("alpha_max_configurations", []):
        for amax in cfg["aircraft"].get("alpha_max_deg", []):
            add(kind, "alpha_max", base["thrust_to_weight"], amax, base["final_speed"])
    for c in out.values():
        validate_case(c, cfg)
    return out


#: the keys of ``trajectories`` that list the sweeps (which cases exist), not how one is solved
SWEEP_KEYS = {
    "point_mass": ("alpha_max_deg", "thrust_to_weight", "final_speed"),
    "aircraft": ("configurations", "cg", "thrust_to_weight", "alpha_max_deg", "alpha_max_configurations"),
}


def case_settings(cfg: Mapping[str, Any], c: Case) -> dict[str, Any]:
    """The slice of ``trajectories`` that one case's solve depends on (rule ``trajectory``'s
    params): the solver settings, without the sweep lists, the baseline and the other kind's
    section, and only this case's c.g. margin. Adding a case to a sweep then reruns that case
    (and the cases it is a warm start of, through their inputs), not the whole study."""
    out = {k: v for k, v in cfg.items() if k not in ("baseline", "point_mass", "aircraft")}
    section = "point_mass" if c.kind == "point_mass" else "aircraft"
    out[section] = {k: v for k, v in cfg[section].items() if k not in SWEEP_KEYS[section]}
    if c.kind != "point_mass":
        margins = cfg["aircraft"]["cg_static_margin"]
        out["aircraft"]["cg_static_margin"] = {c.cg: margins[c.cg]} if c.cg in margins else {}
    return out


def validate_case(c: Case, cfg: Mapping[str, Any]) -> None:
    """Contradictory or impossible bounds fail here, naming the case, before any solve."""
    lo, hi = cfg["V0_bounds"]
    problems = []
    if c.kind not in KINDS:
        problems.append(f"kind {c.kind!r} is not one of {KINDS}")
    if not 0 < c.alpha_max_deg <= 90:
        problems.append(f"alpha_max_deg {c.alpha_max_deg} must be in (0, 90]")
    if c.thrust_to_weight < 0:
        problems.append(f"thrust_to_weight {c.thrust_to_weight} must be >= 0")
    if not 0 <= c.final_speed < hi:
        problems.append(f"final_speed {c.final_speed} must be >= 0 and below the largest start speed {hi}")
    if not 0 < lo <= hi:
        problems.append(f"V0_bounds {cfg['V0_bounds']} must satisfy 0 < lower <= upper")
    if c.kind == "point_mass":
        raw = cfg["point_mass"].get("start_speeds")
        if raw is None:
            problems.append("point_mass.start_speeds (the V0 scan, a list; it replaces start_speed) is missing")
        speeds = [float(v) for v in (raw or [])]
        outside = [v for v in speeds if not lo <= v <= hi]
        if raw is not None and (not speeds or len(set(speeds)) != len(speeds)):
            problems.append(f"point_mass.start_speeds {speeds} must be a non-empty list of distinct speeds")
        if outside:
            problems.append(f"point_mass.start_speeds {outside} are outside V0_bounds {cfg['V0_bounds']}")
        if speeds and min(speeds) <= c.final_speed:
            problems.append(f"point_mass.start_speeds {speeds} must exceed final_speed {c.final_speed}")
    if c.kind != "point_mass" and c.cg not in cfg["aircraft"]["cg_static_margin"]:
        problems.append(f"cg {c.cg!r} has no entry in aircraft.cg_static_margin")
    if problems:
        raise ValueError(f"trajectory case {c.name}: " + "; ".join(problems))


def stall_model(cfg: Mapping[str, Any]) -> stall.StallModel:
    s = cfg["stall"]
    return stall.StallModel(
        flat_plate=s["flat_plate"],
        p0_form=s["p0_form"],
        tau1_chords=float(s["tau1_chords"]),
        tau2_chords=float(s["tau2_chords"]),
    )


def model_for_cg(aircraft: ac_mod.Aircraft, database: AeroDatabase, static_margin: float) -> AircraftModel:
    """The loads model with the c.g. ``static_margin`` c̄ ahead of the neutral point (negative: aft)."""
    a = replace(aircraft, mass=replace(aircraft.mass, static_margin=float(static_margin)))
    model = AircraftModel.build(a, database)
    return replace(model, body_cg_x_m=place_body_cg(model))


def _frame_point_mass(
    dive: optimize.TrajectoryResult | None, climb: optimize.TrajectoryResult, sc: Scales
) -> pd.DataFrame:
    parts = []
    t0 = 0.0
    for phase, r in (("dive", dive), ("climb", climb)):
        if r is None:
            continue
        st = r.states.copy()
        if phase == "dive":  # the dive ends where the climb starts
            st[:, 2:] += climb.states[0, 2:] - st[-1, 2:]
        parts.append(
            pd.DataFrame(
                {
                    "phase": phase,
                    "t": t0 + r.t,
                    "V": st[:, 0],
                    "gamma_rad": st[:, 1],
                    "x": st[:, 2],
                    "h": st[:, 3],
                    "alpha_rad": r.controls[:, 0],
                    "theta_rad": r.controls[:, 0] + st[:, 1],
                    "thrust_to_weight": r.controls[:, 1],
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


def _frame_aircraft(
    res: optimize_aircraft.PerchResult, sc: Scales, authority: Mapping[str, np.ndarray]
) -> pd.DataFrame:
    parts = []
    t0 = 0.0
    for phase, r in (("dive", res.dive), ("climb", res.climb)):
        if r.status == "not_attempted":
            continue
        cols = {"phase": phase, "t": t0 + r.t}
        for i, name in enumerate(("V", "gamma_rad", "q", "theta_rad", "x", "h", "p_body", "p_wing", "p_tail")):
            cols[name] = r.states[:, i]
        cols["alpha_rad"] = r.alpha
        cols["thrust_to_weight"] = r.controls[:, 0]
        for name in ("incidence_rad", "boom_rad", "tail_incidence_rad", "elevator_rad"):
            if name in r.actuators:
                cols[name] = r.states[:, 9 + r.actuators.index(name)]
                cols[name.replace("_rad", "_rate")] = r.controls[:, 1 + r.actuators.index(name)]
            else:
                cols[name] = float(getattr(res.cruise.controls, name))
                cols[name.replace("_rad", "_rate")] = 0.0
        for key in ("dCM_up", "dCM_down", "CM"):
            cols[key] = authority[phase][key]
        parts.append(pd.DataFrame(cols))
        t0 += r.t_final
    return _with_si(pd.concat(parts, ignore_index=True), sc)


def elevator_authority(
    model: AircraftModel,
    problem: optimize_aircraft.AircraftProblem,
    interpolants: Mapping[str, Any],
    r: optimize_aircraft.AircraftTrajectory,
) -> dict[str, np.ndarray]:
    """ΔC_M available from full up and full down elevator along a trajectory (Fig. 3.23): the
    pitching moment at each sample with δe at its limits minus the moment with the trajectory's
    own δe, every other state and control unchanged. ``interpolants`` must keep the tail's δe
    axis (``interpolants_for(..., free_elevator=True)``)."""
    import casadi as ca

    from perchpipe.flight.perching import symbolic_rhs

    f = symbolic_rhs(model, problem.stall_model, interpolants, with_coefficients=True)
    lo, hi = np.radians(model.aircraft.limits["elevator_deg"])
    n = r.states.shape[0]
    u = np.array(optimize_aircraft.full_controls(ca, problem, ca.DM(r.states.T), ca.DM(r.controls.T)))
    fm = f.map(n)

    def cm(elev):
        uu = u.copy()
        if elev is not None:
            uu[4, :] = elev
        return np.array(fm(r.states[:, :9].T, uu)[1])[2]

    nominal = cm(None)
    return {"CM": nominal, "dCM_up": cm(lo) - nominal, "dCM_down": cm(hi) - nominal}


def perch_guess_from_frame(
    frame: pd.DataFrame, problem: optimize_aircraft.AircraftProblem, cruise: optimize_aircraft.CruiseState
) -> optimize_aircraft.PerchResult | None:
    """A warm start for :func:`optimize_aircraft.perch_joint` from another case's time histories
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
            # scaled by the flap effectiveness (as optimize_aircraft.guess_from)
            de = frame["elevator_rad"].to_numpy(dtype=float)
            j = problem.actuators.index("tail_incidence_rad")
            angles[j] = np.clip(
                cruise.controls.tail_incidence_rad
                + optimize_aircraft.ELEVATOR_TO_TAIL_INCIDENCE * (part["elevator_rad"].to_numpy(dtype=float) - de[0]),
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
        if phase == "dive":  # the dive's start may hold the cruise's thrust (optimize_aircraft._Segment)
            thrust[0] = np.clip(part["thrust_to_weight"].iloc[0], 0.0, max(problem.thrust_max, cruise.thrust_to_weight))
        # the optimum's own rate controls where the frame has them (older frames: differentiated)
        rates = [
            part[n.replace("_rad", "_rate")].to_numpy(dtype=float)
            if n.replace("_rad", "_rate") in part and not (from_conventional and n == "tail_incidence_rad")
            else np.gradient(a, t)
            for a, n in zip(angles, problem.actuators)
        ]
        rates = [np.clip(r, -problem.rates[n], problem.rates[n]) for r, n in zip(rates, problem.actuators)]
        phases[phase] = optimize_aircraft.AircraftTrajectory(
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
    return optimize_aircraft.PerchResult(phases["dive"], phases["climb"], cruise, method="guess")


def better_perch(a: Any, b: Any, *, undershoot_tolerance: float = 1e-4, dive_tolerance: float = 0.0) -> bool:
    """Whether perch ``a`` beats ``b`` (:class:`optimize_aircraft.PerchResult`, or anything with
    its ``success``, ``undershoot`` and ``dive_altitude``): success first, then the undershoot
    (the dissertation's priority, spec §3.4), then, within ``undershoot_tolerance`` (l), a dive
    altitude lower by more than ``dive_tolerance`` (l)."""
    if a.success != b.success:
        return a.success
    if abs(a.undershoot - b.undershoot) > undershoot_tolerance:
        return a.undershoot < b.undershoot
    return a.dive_altitude < b.dive_altitude - dive_tolerance


def nested_predecessors(case: Case, all_cases: Mapping[str, Case]) -> list[str]:
    """Cases whose optimum warm-starts ``case`` (rule trajectory's ``warm_starts`` inputs).

    Nested ones, feasible points of ``case``: same model (point mass, or aircraft, configuration
    and c.g.) and V_f, and
    either the next lower T/W at the same α_max or the next lower α_max at the same T/W of the
    study (the bound only widens), so the undershoot cannot rise with T/W or α_max through a
    local optimum. For a stable or unstable c.g. also the neutral c.g.'s case of the same
    parameters, and for a morphing case the conventional case of the same parameters, mapped
    by :func:`perch_guess_from_frame` (guesses only: neither is nested, :func:`start_role`).
    An aircraft case with no start at all otherwise (a second root of the nested graph, e.g.
    the lowest α_max of the α_max sweep) takes its group's first root as a guess (the largest
    α_max, then the lowest T/W): its cold path alone took 220 s for the α_max 30° case, whose
    guess from the T/W 0.05, α_max 60° optimum solves in 54 s to a better weighted cost."""
    same = [
        c for c in all_cases.values() if c.kind == case.kind and c.cg == case.cg and c.final_speed == case.final_speed
    ]
    out = _nested_only(case, same)
    if case.kind != "point_mass" and case.cg == "neutral" and not out:
        roots = sorted(
            (c for c in same if not _nested_only(c, same)), key=lambda c: (-c.alpha_max_deg, c.thrust_to_weight)
        )
        if roots and roots[0].name != case.name:
            out.append(roots[0].name)
    if case.kind != "point_mass" and case.cg != "neutral":
        # not nested (another c.g. is another model), but a start of the right shape, and the
        # same one for the stable and unstable c.g., so their comparison depends less on basins
        out += [
            c.name
            for c in all_cases.values()
            if c.kind == case.kind
            and c.cg == "neutral"
            and (c.thrust_to_weight, c.alpha_max_deg, c.final_speed)
            == (case.thrust_to_weight, case.alpha_max_deg, case.final_speed)
        ]
    if case.kind == "morphing":  # not nested, but the conventional optimum is a guess of the right shape
        twin = replace(case, kind="conventional")
        out += [
            c.name
            for c in all_cases.values()
            if c.kind == "conventional"
            and (c.cg, c.thrust_to_weight, c.alpha_max_deg, c.final_speed)
            == (twin.cg, twin.thrust_to_weight, twin.alpha_max_deg, twin.final_speed)
        ]
    return out


def _nested_only(case: Case, same: Sequence[Case]) -> list[str]:
    """The nested predecessors among ``same`` (cases of ``case``'s model and V_f): the next
    lower T/W at the same α_max and the next lower α_max at the same T/W."""
    out = []
    for key, other in (("thrust_to_weight", "alpha_max_deg"), ("alpha_max_deg", "thrust_to_weight")):
        lower = [c for c in same if getattr(c, other) == getattr(case, other) and getattr(c, key) < getattr(case, key)]
        if lower:
            out.append(max(lower, key=lambda c: getattr(c, key)).name)
    return out


#: where rule ``trajectory_round1`` writes the first round of a c.g. group's cases
ROUND1_DIR = "results/trajectories/round1"


def case_output(name: str, stage: str = "final") -> str:
    """The artifact of case ``name``: its final optimum, or (``stage="round1"``) the first round
    of a case of a c.g. group (:func:`cg_group`)."""
    if stage not in ("final", "round1"):
        raise ValueError(f"stage {stage!r} is not 'final' or 'round1'")
    return f"results/trajectories/{name}.parquet" if stage == "final" else f"{ROUND1_DIR}/{name}.parquet"


def cg_group(case: Case, all_cases: Mapping[str, Case]) -> list[str]:
    """The aircraft cases that differ from ``case`` in their c.g. alone (``case`` among them),
    the neutral c.g. first, then by name; [] for a point mass or a c.g. with no siblings.

    These are the cases of the second round (``aircraft.cg_second_round``, :func:`rule_inputs`):
    the c.g. comparison of spec §3.5 then does not hang on which c.g. starts the chain."""
    if case.kind == "point_mass":
        return []
    key = (case.kind, case.thrust_to_weight, case.alpha_max_deg, case.final_speed)
    group = [c for c in all_cases.values() if (c.kind, c.thrust_to_weight, c.alpha_max_deg, c.final_speed) == key]
    if len(group) < 2:
        return []
    return [c.name for c in sorted(group, key=lambda c: (c.cg != "neutral", c.name))]


def round1_cases(all_cases: Mapping[str, Case], second_round: bool) -> list[str]:
    """The cases with a first round (rule ``trajectory_round1``): every member of a c.g. group,
    if the second round is on."""
    return [name for name, c in all_cases.items() if second_round and cg_group(c, all_cases)]


def rule_inputs(
    case_name: str, all_cases: Mapping[str, Case], *, stage: str = "final", second_round: bool = False
) -> dict[str, Any]:
    """Inputs of rule ``trajectory`` (``stage="final"``) or ``trajectory_round1`` for one case:
    the aero tables and the trim sweep, and, for an aircraft case, its warm starts.

    Without a second round (or outside a c.g. group) the warm starts are the optima of
    :func:`nested_predecessors`. With ``second_round``, a member of a c.g. group
    (:func:`cg_group`) is solved twice:

    * round 1 (``stage="round1"``): from its nested predecessors' final optima, as without the
      round, but the neutral c.g.'s start is its round-1 optimum;
    * round 2 (the final artifact): ``previous`` is its own round-1 optimum, kept unless a start
      does better, and ``warm_starts`` are the group's other optima: for the neutral c.g., the
      other c.g. positions' round-1 optima; for those, the neutral c.g.'s final optimum and
      each other's round-1 optima (a Gauss-Seidel sweep: neutral first, the graph acyclic).
    """
    c = all_cases[case_name]
    group = cg_group(c, all_cases) if second_round else []
    if stage == "round1" and not group:
        raise ValueError(
            f"trajectory case {case_name} has no first round (not in a c.g. group with the second round on)"
        )
    inputs: dict[str, Any] = {
        "wingbody": "results/aero/wingbody.parquet",
        "tail": "results/aero/tail.parquet",
        "trim_sweep": "results/trim/sweep.parquet",
    }
    if group and stage == "final":
        first, others = group[0], group[1:]
        inputs["previous"] = case_output(case_name, "round1")
        inputs["warm_starts"] = (
            [case_output(n, "round1") for n in others]
            if case_name == first
            else [case_output(first)] + [case_output(n, "round1") for n in others if n != case_name]
        )
        return inputs
    previous = nested_predecessors(c, all_cases)
    if previous:
        inputs["warm_starts"] = [case_output(n, "round1" if n in group else "final") for n in previous]
    return inputs


#: the kinds of warm start of an aircraft case, in the order they are tried
START_ROLES = ("nested", "sibling", "twin")


def start_role(case: Case, record: Mapping[str, Any]) -> str:
    """How the optimum in ``record`` (a case file's record) relates to ``case``: ``nested``, the
    same configuration and c.g. with bounds no wider (a feasible point,
    :func:`nested_predecessors`); ``sibling``, the same configuration at another c.g. or with
    a tighter bound (a guess); ``twin``, the other configuration."""
    if record["kind"] != case.kind:
        return "twin"
    if record.get("cg") != case.cg or record.get("final_speed", case.final_speed) != case.final_speed:
        return "sibling"
    within = all(record.get(k, getattr(case, k)) <= getattr(case, k) for k in ("thrust_to_weight", "alpha_max_deg"))
    return "nested" if within else "sibling"


def authority_both_fraction(
    t: np.ndarray, dCM_up: np.ndarray, dCM_down: np.ndarray, *, retained: float = 0.25
) -> float:
    """Fraction of the manoeuvre's time during which the elevator can still change C_M both
    ways (Fig. 3.23's claim, spec §3.5): |ΔC_M| of each direction at least ``retained`` times
    its value at the start (cruise). Time-weighted with the trapezoidal rule on ``t``."""
    t, up, down = (np.asarray(v, dtype=float) for v in (t, dCM_up, dCM_down))
    ref_up, ref_down = abs(up[0]), abs(down[0])
    if t.size < 2 or ref_up == 0 or ref_down == 0:
        return float("nan")
    both = ((np.abs(up) >= retained * ref_up) & (np.abs(down) >= retained * ref_down)).astype(float)
    return float(np.trapezoid(both, t) / (t[-1] - t[0]))


#: Start-speed factors of Fig. 3.8 (V0 / V*, V* the optimum's start speed).
FIG_3_8_FACTORS = (0.9, 1.0, 1.1)


def start_speed_family(
    problem: optimize.ClimbProblem, climb: optimize.TrajectoryResult, factors: tuple[float, ...] = FIG_3_8_FACTORS
) -> list[dict[str, Any]]:
    """Fig. 3.8 data (spec §3.5): the climb optimum's open-loop controls flown from V0 = factor · V*
    (:func:`perchpipe.ocp.optimize.vary_start_speed`), as JSON-ready records for the case metadata:
    factor, V0, end, i_min_speed and the histories t, V, x, h (perch frame, nondimensional)."""
    return [
        {
            "factor": r.factor,
            "V0": r.V0,
            "end": r.end,
            "i_min_speed": r.i_min_speed,
            **{k: r.states[:, i].tolist() for i, k in ((0, "V"), (2, "x"), (3, "h"))},
            "t": r.t.tolist(),
        }
        for r in optimize.vary_start_speed(problem, climb, factors)
    ]


def point_mass_problem(c: Case, aero: optimize.PointMassAero, V0: float) -> optimize.ClimbProblem:
    """The point-mass climb problem of case ``c`` from start speed ``V0``."""
    return optimize.ClimbProblem(
        V0=float(V0),
        Vf=c.final_speed,
        alpha_max_rad=float(np.radians(c.alpha_max_deg)),
        thrust_max=c.thrust_to_weight,
        aero=aero,
    )


def climb_guess_from_frame(
    frame: pd.DataFrame, n_intervals: int, mesh_grading: float = 0.5
) -> optimize.TrajectoryResult | None:
    """A point-mass climb optimum read back from its case frame (the ``climb`` rows, which are
    the collocation's own interleaved samples), as a warm start for
    :func:`perchpipe.ocp.optimize.climb_best`; None if the frame holds no climb on that mesh."""
    part = frame[frame["phase"] == "climb"] if "phase" in frame else frame
    if len(part) != 2 * n_intervals + 1:
        return None
    t = part["t"].to_numpy(dtype=float)
    t = t - t[0]
    states = np.column_stack([part[c].to_numpy(dtype=float) for c in ("V", "gamma_rad", "x", "h")])
    controls = np.column_stack([part[c].to_numpy(dtype=float) for c in ("alpha_rad", "thrust_to_weight")])
    return optimize.TrajectoryResult(
        method="collocation",
        success=True,
        status="guess",
        undershoot=float(-states[0, 3]),
        t_final=float(t[-1]),
        t=t,
        states=states,
        controls=controls,
        iterations=0,
        wall_time_s=0.0,
        constraint_violation=0.0,
        extra={"n_intervals": n_intervals, "mesh_grading": mesh_grading, "problem": "nested case"},
    )


def _joint_settings(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """Keyword arguments of :func:`optimize_aircraft.perch_joint` from the config."""
    return {
        "dive_weight": float(cfg.get("dive_weight", 1e-2)),
        "control_smoothing": float(cfg["control_smoothing"]),
        "mixing_transcription": str(cfg.get("mixing_transcription", "exponential")),
        "dive_start": str(cfg.get("dive_start", "trim")),
        "dive_max_time": float(cfg.get("dive_max_time", 4.0)),
        "dive_grading": float(cfg.get("dive_grading", 0.5)),
    }


def _refinement_settings(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """Keyword arguments of :func:`optimize_aircraft.refine_perch` from ``mesh_refinement``."""
    mr = cfg.get("mesh_refinement", {})
    return {
        "tolerance": tuple(float(t) for t in mr.get("tolerance", (1e-2, 5e-2))),
        "max_passes": int(mr.get("max_passes", 3)),
        "max_intervals": int(mr.get("max_intervals", 160)),
    }


def solve_aircraft_case(
    c: Case,
    cfg: Mapping[str, Any],
    model: AircraftModel,
    problem: optimize_aircraft.AircraftProblem,
    ip: Mapping[str, Any],
    cruise: optimize_aircraft.CruiseState,
    db: AeroDatabase,
    cruise_alpha: float,
    warm_starts: Sequence[str] = (),
    logger: logging.Logger | None = None,
    incumbent: Mapping[str, Any] | None = None,
) -> tuple[optimize_aircraft.PerchResult | None, str]:
    """The perch of an aircraft case (:func:`best_start`), its meshes then refined until every
    interval meets the per-interval tolerance (``mesh_refinement``,
    :func:`optimize_aircraft.refine_perch`), then, with ``dive_priority: lexicographic``, its
    dive shortened with the undershoot held (:func:`optimize_aircraft.lexicographic_dive`). A
    nested optimum kept as it is was refined in its own case and is not solved again.

    With an ``incumbent`` (the record of this case's round-1 optimum, the second round of
    :func:`rule_inputs`) only ``warm_starts`` run, no cold path, and the result is None unless
    it beats the incumbent (:func:`better_perch`, after refinement); a start that ends more
    than :data:`ROUND2_REFINE_MARGIN` above it is not refined."""
    log = logger or logging.getLogger(__name__)
    held = None if incumbent is None else _record_as_perch(incumbent)
    if held is not None and not warm_starts:
        return None, "none"
    best, start = best_start(
        c,
        cfg,
        model,
        problem,
        ip,
        cruise,
        db,
        cruise_alpha,
        warm_starts,
        log,
        cold_path=None if held is None else "never",
        to_beat=held,
    )
    if held is not None:
        if best is None or not best.success or best.undershoot > held.undershoot + ROUND2_REFINE_MARGIN:
            log.info(
                "%s: round 2: no start within %.3g l of round 1's %.4f l", c.name, ROUND2_REFINE_MARGIN, held.undershoot
            )
            return None, start
    refinement = _refinement_settings(cfg)
    if refinement["max_passes"] > 0 and best.success and best.method == "joint" and not start.startswith("as is"):
        best = optimize_aircraft.refine_perch(
            model,
            problem,
            ip,
            cruise,
            best,
            **refinement,
            ipopt_options={"ipopt.max_iter": int(cfg.get("joint_max_iter", 1000))},
            **_joint_settings(cfg),
        )
        rec = best.climb.extra["mesh_refinement"]
        last = rec["meshes"][-1]
        log.info(
            "%s: mesh refinement %s after %d passes (%d + %d intervals; dive defect %.3g / %.3g, climb %.3g / %.3g)%s",
            c.name,
            "met" if rec["met"] else "NOT met",
            last["pass"],
            last["n_dive"],
            last["n_climb"],
            last["dive_defect"]["flight"],
            last["dive_defect"]["mixing"],
            last["climb_defect"]["flight"],
            last["climb_defect"]["mixing"],
            f": {rec['note']}" if rec["note"] else "",
        )
    if (
        cfg.get("dive_priority", "weighted") == "lexicographic"
        and best.success
        and best.method == "joint"
        and not start.startswith("as is")
    ):
        best, lex = optimize_aircraft.lexicographic_dive(
            model,
            problem,
            ip,
            cruise,
            best,
            tolerance=float(cfg.get("lexicographic_tolerance", 1e-3)),
            ipopt_options={"ipopt.max_iter": int(cfg.get("joint_max_iter", 1000))},
            **_joint_settings(cfg),
        )
        best = replace(best, climb=replace(best.climb, extra={**best.climb.extra, "lexicographic": lex}))
    # a tie keeps round 1: its file, as it is
    if held is not None and not better_perch(best, held, dive_tolerance=ROUND2_DIVE_TIE):
        log.info(
            "%s: round 2: %.4f l after refinement, round 1's %.4f l kept", c.name, best.undershoot, held.undershoot
        )
        return None, start
    return best, start


#: the second round refines a start's optimum only if it ends within this of round 1's (l):
#: refinement moves an undershoot by about 1e-3 l (the meshes' defects)
ROUND2_REFINE_MARGIN = 5e-3
#: a second-round optimum within better_perch's undershoot tolerance of round 1's must also dive
#: this much less (l) to replace it: a tie keeps round 1
ROUND2_DIVE_TIE = 1e-3


def _record_as_perch(record: Mapping[str, Any]) -> SimpleNamespace:
    """A case record's optimum as far as :func:`better_perch` reads it."""
    J = record.get("undershoot")
    return SimpleNamespace(
        success=bool(record.get("success") and record.get("dive_success")),
        undershoot=float("inf") if J is None else float(J),
        dive_altitude=float(record.get("dive_altitude") or 0.0),
    )


def best_start(
    c: Case,
    cfg: Mapping[str, Any],
    model: AircraftModel,
    problem: optimize_aircraft.AircraftProblem,
    ip: Mapping[str, Any],
    cruise: optimize_aircraft.CruiseState,
    db: AeroDatabase,
    cruise_alpha: float,
    warm_starts: Sequence[str] = (),
    logger: logging.Logger | None = None,
    cold_path: str | None = None,
    to_beat: Any | None = None,
) -> tuple[optimize_aircraft.PerchResult | None, str]:
    """The perch of an aircraft case on the configured meshes, and which start won.

    With ``method: joint`` the joint NLP is first started from each of ``warm_starts`` (the
    optima of :func:`nested_predecessors`, in the order of :data:`START_ROLES`). A nested
    optimum (same configuration and c.g., a bound widened) is a feasible point, and the solve
    starts where it is (:data:`optimize_aircraft.WARM_START_IPOPT_OPTIONS`); once one has
    solved, the other starts are skipped. The neutral c.g.'s optimum (for a stable or unstable
    c.g.) and a morphing case's conventional twin are only guesses of the right shape (the twin
    is skipped once the neutral c.g.'s start solved: it won neither of the two morphing cases
    measured, 1.266 against 1.208 l and 1.2105 l both). From the neutral c.g.'s optimum the
    NLP runs twice, from an intermediate barrier start (:data:`optimize_aircraft.GUESS_IPOPT_OPTIONS`)
    and from the warm one: no one start wins every case (morphing stable c.g. 1.065 against
    1.195 l, morphing unstable 1.174 against 1.081 l). From the twin, IPOPT's default start.

    The cold path, :func:`optimize_aircraft.perch` (the climb alone, the soft dive, then the
    joint NLP, 600-760 iterations for a morphing case), runs by ``cold_path``: ``unsolved``
    (the default) only when no start solved (beside a solved start it won none of the
    conventional c.g. cases measured: 1.3637 against 1.3637 l, 1.498 against 1.322 l);
    ``always``; the argument ``cold_path`` overrides it, and ``"never"`` (the second round)
    returns None if no start solved. With ``to_beat`` (the second round's incumbent, as
    :func:`better_perch` reads it) a sibling's warm barrier start runs first and the
    intermediate one only if the warm one beat neither ``to_beat`` nor the best so far: on the
    default study this skipped 5 of 12 round-2 solves (134 s of job time) and changed no
    optimum. The best result by :func:`better_perch` is returned,
    never worse than a nested optimum (:func:`_no_worse_than_nested`). The joint NLP's
    iterations are capped by ``joint_max_iter`` (a capped solve is a recorded failure).
    """
    log = logger or logging.getLogger(__name__)
    n = cfg["n_intervals"]
    joint = cfg.get("method", "joint") == "joint"
    options = {"ipopt.max_iter": int(cfg.get("joint_max_iter", 1000))}
    warm_options = {**optimize_aircraft.WARM_START_IPOPT_OPTIONS, **options}
    # a nested optimum is a feasible point: start where it is. Another c.g.'s optimum is a
    # guess, and no one barrier start wins every case (optimize_aircraft.GUESS_IPOPT_OPTIONS):
    # the intermediate one and the warm one both run. The twin: IPOPT's default.
    attempts_of_role = {
        "nested": [("warm", warm_options)],
        "sibling": [("intermediate", {**optimize_aircraft.GUESS_IPOPT_OPTIONS, **options}), ("warm", warm_options)],
        "twin": [("default", options)],
    }
    if to_beat is not None:
        attempts_of_role["sibling"].reverse()
    kw = {"n_dive": int(n["dive"]), "n_climb": int(n["climb"]), **_joint_settings(cfg)}
    best: optimize_aircraft.PerchResult | None = None
    start, best_role = "none", None
    loaded = [(path, *read_parquet(path, expected="trajectories/case")) for path in warm_starts]
    # nested predecessors first: once one of them solves, the other starts are skipped
    loaded.sort(key=lambda item: START_ROLES.index(start_role(c, item[2]["extra"]["record"])))
    progress = Progress(
        log, f"{c.name} starts", (len(loaded) if joint else 0) + 1, unit="solves (at most)", every_s=0.0
    )
    for path, frame, meta in loaded if joint else ():
        role = start_role(c, meta["extra"]["record"])
        solved = best is not None and best.success
        if solved and (best_role == "nested" or (role == "twin" and best_role == "sibling")):
            break  # a nested optimum bounds the case; a same-configuration one beat the twin in 2 of 2
        g = perch_guess_from_frame(frame, problem, cruise)
        if g is None:
            progress.update()
            continue
        improved = False
        for k, (barrier, ipopt_options) in enumerate(attempts_of_role[role]):
            # the second round: the warm barrier start first, the next one only if it did not
            # improve on the better of round 1 and the best so far
            bar = to_beat if best is None or to_beat is None or better_perch(to_beat, best) else best
            if k > 0 and to_beat is not None and improved:
                break
            w = optimize_aircraft.perch_joint(model, problem, ip, cruise, g, ipopt_options=ipopt_options, **kw)
            log.info(
                "%s: joint from %s (%s, %s barrier start): %s, undershoot %.4f, %d iterations, %.1f s",
                c.name,
                path,
                role,
                barrier,
                w.climb.status,
                w.undershoot,
                w.climb.iterations,
                w.climb.wall_time_s,
            )
            improved = bar is not None and better_perch(w, bar)
            if best is None or better_perch(w, best):
                best, start, best_role = w, f"warm start from {path}", role
        progress.update()
    mode = cold_path or str(cfg.get("cold_path", "unsolved"))
    solved = best is not None and best.success
    if mode == "never":
        return best, start
    if solved and mode == "unsolved":
        return _no_worse_than_nested(best, start, c, problem, cruise, loaded, log)
    guess = None
    if c.kind == "morphing":
        # the morphing NLP from a cold guess stalls in IPOPT's restoration; the conventional
        # optimum of the same aircraft (coarse mesh) is a guess of the right topology
        conv = replace(
            problem,
            configuration="conventional",
            fixed=replace(problem.fixed, elevator_rad=float(np.radians(model.aircraft.nominal["elevator_deg"]))),
        )
        conv_cruise = optimize_aircraft.cruise_trim(model, conv, cruise_alpha)
        first = optimize_aircraft.climb(
            model,
            conv,
            optimize_aircraft.interpolants_for(db, conv),
            conv_cruise,
            n_intervals=max(10, int(n["climb"]) // 2),
            control_smoothing=float(cfg["control_smoothing"]),
            mixing_transcription=kw["mixing_transcription"],
        )
        log.info("%s: conventional warm start %s (%.1f s)", c.name, first.status, first.wall_time_s)
        guess = optimize_aircraft.guess_from(first, problem, cruise)
    res = optimize_aircraft.perch(
        model,
        problem,
        ip,
        cruise,
        guess=guess,
        method=str(cfg.get("method", "joint")),
        joint_ipopt_options=options,
        **kw,
    )
    progress.update()
    if best is None or better_perch(res, best):
        best, start = res, "cold"
    return _no_worse_than_nested(best, start, c, problem, cruise, loaded, log)


def _no_worse_than_nested(
    best: optimize_aircraft.PerchResult,
    start: str,
    c: Case,
    problem: optimize_aircraft.AircraftProblem,
    cruise: optimize_aircraft.CruiseState,
    warm_starts: Sequence[tuple[str, pd.DataFrame, Mapping[str, Any]]],
    log: logging.Logger,
) -> tuple[optimize_aircraft.PerchResult, str]:
    """If a nested predecessor's optimum beats every solve of this case, return it as it is.

    It is a feasible point here (the same model, mesh and cruise; only a thrust or α bound
    widened), so the case's optimum is at least that good: IPOPT started from it but wandered
    off or hit its iteration cap. Its status says so (``nested optimum, as is``)."""
    for path, frame, meta in warm_starts:  # (path, frame, metadata) of each predecessor
        rec = meta["extra"]["record"]
        if (
            start_role(c, rec) != "nested"
            or not rec.get("success")
            or not rec.get("dive_success")
            or rec.get("undershoot") is None
        ):
            continue
        if best.success and rec["undershoot"] >= best.undershoot - 1e-6:
            continue
        g = perch_guess_from_frame(frame, problem, cruise)
        if g is None:
            continue
        status = f"nested optimum, as is ({rec['name']})"
        d = replace(g.dive, success=True, status=status, cost=float(rec["dive_altitude"]))
        cl = replace(g.climb, success=True, status=status, cost=float(rec["undershoot"]))
        log.info(
            "%s: every solve ended above the nested optimum of %s (%.4f l): kept as is",
            c.name,
            rec["name"],
            rec["undershoot"],
        )
        best, start = optimize_aircraft.PerchResult(d, cl, cruise, method="joint"), f"as is from {path}"
    return best, start


def is_timing(key: str) -> bool:
    """Whether a record key holds a computer time (``wall_time_s``, ``case_wall_time_s``,
    ``build_time_s``, ...: seconds of this run, not of the trajectory, whose times have no ``_s``)."""
    return key.endswith("_time_s")


def split_timings(obj: Any, path: str = "") -> tuple[Any, dict[str, float]]:
    """``obj`` (a case record: nested dicts and lists) without its computer times, and those
    times by dotted path (``"wall_time_s"``, ``"start_speed_scan[0].wall_time_s"``)."""
    timings: dict[str, float] = {}
    if isinstance(obj, Mapping):
        kept = {}
        for key, value in obj.items():
            where = f"{path}.{key}" if path else str(key)
            if isinstance(key, str) and is_timing(key):
                timings[where] = value
            else:
                kept[key], inner = split_timings(value, where)
                timings.update(inner)
        return kept, timings
    if isinstance(obj, (list, tuple)):
        items = []
        for i, value in enumerate(obj):
            item, inner = split_timings(value, f"{path}[{i}]")
            items.append(item)
            timings.update(inner)
        return items, timings
    return obj, timings


def write_timings(path: str | None, name: str, round_: int, timings: Mapping[str, Any], logger: logging.Logger) -> None:
    """Log a case's computer times and write them to ``path`` (JSON: ``case``, ``round`` and
    the times in s by :func:`split_timings` path), the job's timing file: read by bench/run.py,
    by nothing in the workflow (it differs on every run)."""
    import json

    record = {"case": name, "round": round_, **timings}
    logger.info("%s: timings (s) %s", name, json.dumps(timings, sort_keys=True))
    if path is not None:
        with atomic_path(path) as tmp:
            tmp.write_text(json.dumps(record, sort_keys=True, indent=1) + "\n")


def run_case(
    *,
    case: Mapping[str, Any],
    cfg: Mapping[str, Any],
    aircraft: Mapping[str, Any],
    wingbody: str,
    tail: str,
    trim_sweep: str,
    output: str,
    log: str | None = None,
    warm_starts: Sequence[str] = (),
    previous: str | None = None,
    timings: str | None = None,
) -> dict[str, Any]:
    """Entry point of rules ``trajectory`` and ``trajectory_round1``: solve one case, write its
    time histories.

    Aircraft cases start from ``warm_starts`` (the inputs of :func:`rule_inputs`) and, if none
    solved, from the sequential solution (:func:`best_start`); the best successful joint
    optimum is kept and ``record["start"]`` says which won. Given ``previous`` (the case's own
    round-1 artifact, the second round of a c.g. group), only the starts that round 1 did not
    already try run, and the round-1 optimum is written again, as it is, unless one beats it
    (``record["round2"]`` says which). The computer times go to the log and to ``timings``
    (:func:`write_timings`), not into the artifact or the returned record."""
    started = time.perf_counter()
    configure_job_log(log)
    logger = logging.getLogger(__name__)
    c = Case(**case)
    validate_case(c, cfg)
    ac = ac_mod.aircraft_from_mapping(aircraft)
    db = AeroDatabase.from_parquet(wingbody, tail)
    sweep = pd.read_parquet(trim_sweep)
    cruise_alpha = np.radians(
        float(read_parquet(trim_sweep, expected="trim/sweep")[1]["extra"]["optimum"]["0"]["alpha_min_power_deg"])
    )
    sm = stall_model(cfg)
    record: dict[str, Any] = {**asdict(c), "cruise_alpha_deg": float(np.degrees(cruise_alpha))}
    if c.kind == "point_mass":
        model = AircraftModel.build(ac, db)
        sc = Scales.of(model)
        ok = sweep[(sweep["status"] == "trimmed") & (sweep["flaperon_deg"] == 0.0)]
        aero = optimize.fit_point_mass_aero(np.radians(ok["alpha_deg"]), ok["CL"], ok["CD"], sm)
        n_pm = int(cfg["n_intervals"]["point_mass"])
        warm = [
            g
            for g in (
                climb_guess_from_frame(read_parquet(p, expected="trajectories/case")[0], n_pm) for p in warm_starts
            )
            if g is not None
        ]
        V0s = [float(v) for v in cfg["point_mass"]["start_speeds"]]
        scan = optimize.climb_best(
            point_mass_problem(c, aero, V0s[0]),
            V0s,
            warm_starts=warm,
            n_intervals=n_pm,
            n_starts=int(cfg["point_mass"].get("n_starts", 2)),
            control_smoothing=float(cfg["control_smoothing"]),
        )
        climb = scan.best
        logger.info(
            "point-mass climb %s: J = %.6f at V0 = %g (%s, %s), %.1f s, %d nested warm starts",
            c.name,
            climb.undershoot,
            climb.states[0, 0],
            climb.extra.get("winner"),
            climb.status,
            climb.wall_time_s,
            len(warm),
        )
        problem = point_mass_problem(c, aero, float(climb.states[0, 0]))
        resim = optimize.resimulate(problem, climb)
        n = cfg["n_intervals"]
        dive = (
            optimize.dive_collocation(
                problem,
                cruise_alpha,
                n_intervals=int(n["dive"]),
                start=str(cfg.get("dive_start", "trim")),
                max_time=float(cfg.get("dive_max_time", 4.0)),
            )
            if climb.success
            else None
        )
        frame = _frame_point_mass(dive, climb, sc)
        family = start_speed_family(problem, climb) if climb.success else []
        record.update(
            status=climb.status,
            success=bool(climb.success),
            undershoot=climb.undershoot,
            start_speed=problem.V0,
            climb_time=climb.t_final,
            iterations=climb.iterations,
            wall_time_s=climb.wall_time_s,
            constraint_violation=climb.constraint_violation,
            resimulation_defect=resim.defect_max,
            dive_status=dive.status if dive else "not_attempted",
            dive_success=bool(dive and dive.success),
            dive_altitude=dive.undershoot if dive else float("nan"),
            dive_time=dive.t_final if dive else float("nan"),
            dive_wall_time_s=dive.wall_time_s if dive else 0.0,
            point_mass_aero={k: v for k, v in asdict(aero).items() if k != "stall_model"},
            point_mass_stall_model=asdict(sm),
            winner=climb.extra.get("winner"),
            start_speed_scan=scan.rows,
            warm_starts=list(warm_starts),
            t_final_at_bound=bool(climb.t_final > 0.99 * optimize.T_FINAL_MAX),
        )
    else:
        model = model_for_cg(ac, db, float(cfg["aircraft"]["cg_static_margin"][c.cg]))
        sc = Scales.of(model)
        problem = optimize_aircraft.AircraftProblem.from_aircraft(
            model,
            c.kind,
            c.thrust_to_weight,
            within_database=bool(cfg["aircraft"].get("actuators_within_database", False)),
            Vf=c.final_speed,
            V0_bounds=tuple(cfg["V0_bounds"]),
            alpha_max_rad=float(np.radians(c.alpha_max_deg)),
            stall_model=sm,
        )
        ip = optimize_aircraft.interpolants_for(db, problem)
        cruise = optimize_aircraft.cruise_trim(model, problem, cruise_alpha)
        n = cfg["n_intervals"]
        logger.info(
            "%s: cruise V=%.4f T/W=%.4f trimmed=%s", c.name, cruise.V, cruise.thrust_to_weight, cruise.converged
        )
        incumbent, starts = None, list(warm_starts)
        if previous is not None:
            prev_frame, prev_meta = read_parquet(previous, expected="trajectories/case")
            incumbent = prev_meta["extra"]["record"]
            tried = set(incumbent.get("warm_starts") or [])
            starts = [
                p
                for p in warm_starts
                if read_parquet(p, expected="trajectories/case")[1]["extra"]["record"].get("optimum_of", p) not in tried
            ]
            logger.info(
                "%s: round 2 from %s (round 1: %s l; already tried: %s)",
                c.name,
                starts or "no new start",
                incumbent.get("undershoot"),
                sorted(set(warm_starts) - set(starts)) or "none",
            )
        res, start = solve_aircraft_case(
            c, cfg, model, problem, ip, cruise, db, cruise_alpha, starts, logger, incumbent=incumbent
        )
        if res is None:  # the second round found nothing better: round 1's optimum, as it is
            record = {
                **incumbent,
                "round": 2,
                "round2": "round 1 kept",
                "round2_starts": starts,
                "round1_undershoot": incumbent["undershoot"],
            }
            write_parquet(
                prev_frame,
                output,
                artifact="trajectories/case",
                config_slice={"trajectories": cfg, "case": case},
                extra={**prev_meta["extra"], "record": record},
            )
            wall = time.perf_counter() - started
            logger.info("%s: round 1's optimum kept (%s l), %.1f s", c.name, incumbent.get("undershoot"), wall)
            write_timings(timings, c.name, 2, {"case_wall_time_s": wall}, logger)
            return record
        resim = optimize_aircraft.resimulate(model, problem, res.climb, ip)
        # the wing-body spline is the NLP's (one B-spline per case)
        ip_authority = {
            **ip,
            **optimize_aircraft.interpolants_for(db, problem, free_elevator=True, components=("tail",)),
        }
        authority = {
            ph: elevator_authority(model, problem, ip_authority, r)
            for ph, r in (("dive", res.dive), ("climb", res.climb))
            if r.status != "not_attempted"
        }
        # per-interval RK45 defects of V, γ, q, θ, x, h: the accuracy of each phase's transcription
        # (the open-loop resimulation above also measures the open loop's instability)
        # (refine_perch measured them on the final mesh already; other results are measured here)
        refinement = res.climb.extra.get("mesh_refinement")
        if refinement is not None:
            last = refinement["meshes"][-1]
            worst = {ph: last[f"{ph}_defect"] for ph in ("dive", "climb")}
        else:
            worst = {}
            for ph, r in (("dive", res.dive), ("climb", res.climb)):
                if r.status != "not_attempted" and r.t.size > 2:
                    d = optimize_aircraft.local_defects(model, problem, r, ip)
                    worst[ph] = {"flight": float(d[:, :6].max()), "mixing": float(d[:, 6:9].max())}
        local = {ph: w["flight"] for ph, w in worst.items()}
        local_mixing = {ph: w["mixing"] for ph, w in worst.items()}
        tolerance = _refinement_settings(cfg)["tolerance"]
        for ph, w in worst.items():
            if w["flight"] > tolerance[0] or w["mixing"] > tolerance[1]:
                logger.warning(
                    "%s: the %s mesh does not resolve the %s: per-interval defect %.3g (flight), %.3g "
                    "(mixing) against %s (t_f %.3g)",
                    c.name,
                    ph,
                    ph,
                    w["flight"],
                    w["mixing"],
                    tolerance,
                    getattr(res, ph).t_final,
                )
        frame = _frame_aircraft(res, sc, authority)
        both = authority_both_fraction(frame["t"].to_numpy(), frame["dCM_up"].to_numpy(), frame["dCM_down"].to_numpy())
        record.update(
            status=res.climb.status,
            success=bool(res.climb.success),
            undershoot=res.undershoot,
            start_speed=float(res.climb.states[0, 0]),
            climb_time=res.climb.t_final,
            iterations=res.climb.iterations,
            wall_time_s=res.climb.wall_time_s,
            constraint_violation=res.climb.constraint_violation,
            resimulation_defect=resim.defect_max,
            dive_status=res.dive.status,
            dive_success=bool(res.dive.success),
            dive_altitude=res.dive_altitude,
            dive_time=res.dive.t_final,
            dive_wall_time_s=res.dive.wall_time_s,
            method=res.method,
            joint_status=res.joint_status,
            start=start,
            authority_both_fraction=both,
            climb_local_defect=local.get("climb"),
            dive_local_defect=local.get("dive"),
            climb_local_defect_mixing=local_mixing.get("climb"),
            dive_local_defect_mixing=local_mixing.get("dive"),
            mesh_tolerance_met=None if refinement is None else bool(refinement["met"]),
            mesh_passes=None if refinement is None else int(refinement["meshes"][-1]["pass"]),
            mesh_refinement=refinement,
            dive_intervals=int((res.dive.t.size - 1) // 2),
            climb_intervals=int((res.climb.t.size - 1) // 2),
            dive_start_speed=float(res.dive.states[0, 0]),
            dive_start_thrust_to_weight=float(res.dive.controls[0, 0]),
            climb_only_undershoot=res.climb_only.cost if res.climb_only is not None else None,
            lexicographic=res.climb.extra.get("lexicographic"),
            weighted_dive_altitude=(res.climb.extra.get("lexicographic") or {})
            .get("weighted", {})
            .get("dive_altitude"),
            cruise_speed=cruise.V,
            cruise_thrust_to_weight=cruise.thrust_to_weight,
            cruise_trimmed=cruise.converged,
            static_margin=float(cfg["aircraft"]["cg_static_margin"][c.cg]),
            body_cg_x_m=model.body_cg_x_m,
            warm_starts=list(warm_starts),
        )
        if incumbent is not None:
            record.update(round2="improved", round2_starts=starts, round1_undershoot=incumbent["undershoot"])
    record.update(round=2 if previous is not None else 1, optimum_of=output)
    # JSON has no NaN: a number that does not exist (e.g. the altitude of a dive not attempted) is null
    record = {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in record.items()}
    record, times = split_timings(record)
    record["length_scale_m"] = sc.length_m
    record["undershoot_m"] = None if record["undershoot"] is None else record["undershoot"] * sc.length_m
    if not record["success"]:
        logger.warning("%s: climb not solved: %s", c.name, record["status"])
    logger.info(
        "%s: undershoot %s l, status %s, dive %s, %.1f s",
        c.name,
        record["undershoot"],
        record["status"],
        record["dive_status"],
        times.get("wall_time_s", float("nan")),
    )
    extra: dict[str, Any] = {"record": record, "units": UNITS}
    if c.kind == "point_mass":
        extra["start_speed_family"] = family
    write_parquet(
        frame, output, artifact="trajectories/case", config_slice={"trajectories": cfg, "case": case}, extra=extra
    )
    write_timings(
        timings, c.name, record["round"], {**times, "case_wall_time_s": time.perf_counter() - started}, logger
    )
    return record


SUMMARY_COLUMNS = (
    "name",
    "kind",
    "group",
    "cg",
    "thrust_to_weight",
    "alpha_max_deg",
    "final_speed",
    "undershoot",
    "undershoot_m",
    "dive_altitude",
    "start_speed",
    "climb_time",
    "dive_time",
    "status",
    "success",
    "dive_status",
    "dive_success",
    "iterations",
    "constraint_violation",
    "resimulation_defect",
    "method",
    "climb_only_undershoot",
    "authority_both_fraction",
    "start",
    "climb_local_defect",
    "dive_local_defect",
    "climb_local_defect_mixing",
    "dive_local_defect_mixing",
    "mesh_tolerance_met",
    "mesh_passes",
    "dive_intervals",
    "climb_intervals",
    "dive_start_speed",
    "dive_start_thrust_to_weight",
    "weighted_dive_altitude",
    "round",
    "round2",
    "round1_undershoot",
)


def _usable(frame: pd.DataFrame) -> pd.DataFrame:
    return frame[frame["success"].astype(bool) & frame["undershoot"].notna()]


def _sequence(rows: pd.DataFrame, key: str) -> tuple[list[float], list[float]]:
    rows = rows.sort_values(key)
    return rows[key].astype(float).tolist(), rows["undershoot"].astype(float).tolist()


def _fmt(values: list[float]) -> str:
    return ", ".join(f"{v:.4g}" for v in values)


def orderings(frame: pd.DataFrame, baseline: Mapping[str, float], *, tolerance: float = 1e-3) -> pd.DataFrame:
    """The qualitative results of the dissertation (spec equations.md §3.5) checked on a study
    summary (:func:`summary`'s frame): one row per claim with ``holds`` True/False, or None when
    a case it needs is absent or failed, and the numbers behind it (``evidence``).

    "Falls with" means non-increasing within ``tolerance`` (l). For T/W and α_max the
    feasible sets are nested, so the *global* optimum cannot rise: a rise shows a local optimum.
    """
    ok = _usable(frame)
    T0, a0, v0 = (float(baseline[k]) for k in ("thrust_to_weight", "alpha_max_deg", "final_speed"))
    at = lambda df, **kw: df[np.logical_and.reduce([np.isclose(df[k].astype(float), v) for k, v in kw.items()])]  # noqa: E731
    pm = ok[ok["kind"] == "point_mass"]
    rows: list[dict[str, Any]] = []

    def claim(name: str, text: str, holds: bool | None, evidence: str) -> None:
        rows.append({"claim": name, "statement": text, "holds": holds, "evidence": evidence})

    def falling(name: str, text: str, df: pd.DataFrame, key: str, label: str) -> None:
        x, J = _sequence(df, key)
        holds = bool(np.all(np.diff(J) <= tolerance)) if len(J) >= 2 else None
        claim(name, text, holds, f"{label} {_fmt(x)}: undershoot {_fmt(J)} l")

    falling(
        "point_mass_thrust",
        "point mass: undershoot falls with T/W",
        at(pm, alpha_max_deg=a0, final_speed=v0),
        "thrust_to_weight",
        "T/W",
    )
    falling(
        "point_mass_alpha_max",
        "point mass: undershoot falls with alpha_max",
        at(pm, thrust_to_weight=T0, final_speed=v0),
        "alpha_max_deg",
        "alpha_max",
    )
    falling(
        "point_mass_final_speed",
        "point mass: a larger allowed final speed gives less undershoot",
        at(pm, thrust_to_weight=T0, alpha_max_deg=a0),
        "final_speed",
        "V_f",
    )
    for kind in ("conventional", "morphing"):
        ac = at(ok[(ok["kind"] == kind) & (ok["cg"] == "neutral")], alpha_max_deg=a0, final_speed=v0)
        falling(f"{kind}_thrust", f"{kind}: undershoot falls with T/W (neutral c.g.)", ac, "thrust_to_weight", "T/W")
    # point mass <= morphing <= conventional at equal T/W (neutral c.g.)
    base = at(ok, alpha_max_deg=a0, final_speed=v0)
    held, parts = [], []
    order = ("point_mass", "morphing", "conventional")
    for T in sorted(set(base["thrust_to_weight"].astype(float))):
        J = {
            k: at(
                base[(base["kind"] == k) & ((base["kind"] == "point_mass") | (base["cg"] == "neutral"))],
                thrust_to_weight=T,
            )["undershoot"]
            for k in order
        }
        if all(len(v) for v in J.values()):
            j = [float(J[k].iloc[0]) for k in order]
            held.append(j[0] <= j[1] + tolerance and j[1] <= j[2] + tolerance)
            parts.append(f"T/W {T:g}: {_fmt(j)} l")
    claim(
        "point_mass_morphing_conventional",
        "point mass <= morphing <= conventional at equal T/W",
        bool(all(held)) if held else None,
        "; ".join(parts) or "no T/W with all three kinds",
    )
    cg = {}
    for kind in ("conventional", "morphing"):
        d = at(ok[ok["kind"] == kind], thrust_to_weight=T0, alpha_max_deg=a0, final_speed=v0)
        cg[kind] = {str(r.cg): float(r.undershoot) for r in d.itertuples()}
    c = cg["conventional"]
    have = {"stable", "neutral", "unstable"} <= set(c)
    claim(
        "conventional_cg_order",
        "conventional: unstable < neutral < stable c.g.",
        (c["unstable"] < c["neutral"] < c["stable"]) if have else None,
        ", ".join(f"{k} {v:.4g}" for k, v in sorted(c.items())) + " l",
    )
    claim(
        "conventional_unstable_below_stable",
        "conventional: an unstable c.g. gives less undershoot than a stable one",
        (c["unstable"] < c["stable"]) if {"stable", "unstable"} <= set(c) else None,
        ", ".join(f"{k} {v:.4g}" for k, v in sorted(c.items())) + " l",
    )
    spread = {k: (max(v.values()) - min(v.values())) if len(v) >= 2 else None for k, v in cg.items()}
    claim(
        "morphing_cg_insensitive",
        "morphing: the undershoot is less sensitive to the c.g. than the conventional's",
        (spread["morphing"] < spread["conventional"]) if None not in spread.values() else None,
        "spread over c.g.: " + ", ".join(f"{k} {'n/a' if v is None else f'{v:.4g}'}" for k, v in spread.items()) + " l",
    )
    dives = ok[(ok["thrust_to_weight"].astype(float) >= 0.25 - 1e-9) & ok["dive_success"].astype(bool)]
    claim(
        "no_dive_at_high_thrust",
        "T/W >= 0.25: the dive needs no altitude (< 0.05 l)",
        bool((dives["dive_altitude"].astype(float) < 0.05).all()) if len(dives) else None,
        ", ".join(f"{r.name} {float(r.dive_altitude):.3g}" for r in dives.itertuples())
        or "no solved dive at T/W >= 0.25",
    )
    if "authority_both_fraction" in ok:
        a = {
            k: at(
                ok[(ok["kind"] == k) & (ok["cg"] == "neutral")], thrust_to_weight=T0, alpha_max_deg=a0, final_speed=v0
            )["authority_both_fraction"].dropna()
            for k in ("conventional", "morphing")
        }
        have = all(len(v) for v in a.values())
        claim(
            "morphing_keeps_authority",
            "morphing keeps elevator authority both ways over more of the manoeuvre",
            bool(a["morphing"].iloc[0] > a["conventional"].iloc[0]) if have else None,
            (
                f"fraction of the manoeuvre with both: conventional {a['conventional'].iloc[0]:.3f}, "
                f"morphing {a['morphing'].iloc[0]:.3f}"
            )
            if have
            else "cases missing",
        )
    return pd.DataFrame(rows, columns=["claim", "statement", "holds", "evidence"])


def summary(
    *, inputs: list[str], cfg: Mapping[str, Any], output: str, orderings_output: str | None = None
) -> pd.DataFrame:
    """Entry point of rule ``trajectory_summary``: one row per case (undershoot and dive altitude
    in l, times in √(l/g), status and solver record); with ``orderings_output`` also the
    dissertation's qualitative claims checked on it (:func:`orderings`)."""
    rows = [read_parquet(p, expected="trajectories/case")[1]["extra"]["record"] for p in inputs]
    frame = pd.DataFrame([{k: r.get(k) for k in SUMMARY_COLUMNS} for r in rows], columns=list(SUMMARY_COLUMNS))
    write_parquet(
        frame,
        output,
        artifact="trajectories/summary",
        config_slice={"trajectories": cfg},
        extra={
            "units": {
                "undershoot": "l",
                "dive_altitude": "l",
                "weighted_dive_altitude": "l (before the lexicographic stage)",
                "start_speed": "sqrt(g l)",
                "climb_time": "sqrt(l/g)",
                "dive_time": "sqrt(l/g)",
                "undershoot_m": "m",
                "climb_only_undershoot": "l",
                "authority_both_fraction": "-",
                "climb_local_defect": "largest per-interval RK45 defect of V, gamma, q, theta, x, h (their units)",
                "dive_local_defect": "as climb_local_defect, for the dive",
                "climb_local_defect_mixing": "largest per-interval RK45 defect of the mixing states (-)",
                "dive_local_defect_mixing": "as climb_local_defect_mixing, for the dive",
                "mesh_tolerance_met": "every interval within trajectories.mesh_refinement.tolerance",
                "mesh_passes": "mesh refinement passes (0: the configured meshes)",
                "dive_intervals": "-",
                "climb_intervals": "-",
                "dive_start_speed": "sqrt(g l): the level trim the dive starts from",
                "dive_start_thrust_to_weight": "-",
                "round": "1, or 2: the second round of a c.g. group (aircraft.cg_second_round)",
                "round2": "round 1 kept, or improved (by the start named in start)",
                "round1_undershoot": "l",
            }
        },
    )
    if orderings_output is not None:
        claims = orderings(frame, cfg["baseline"])
        write_parquet(
            claims,
            orderings_output,
            artifact="trajectories/orderings",
            config_slice={"trajectories": cfg},
            extra={"source": "spec equations.md §3.5 (the dissertation's qualitative results)"},
        )
    return frame
