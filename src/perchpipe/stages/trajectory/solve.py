"""The trajectory stage's solver-facing functions: problems and solver settings from the typed
settings, which start wins (:func:`best_start`) and the aircraft case's solve with its refinement."""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from types import SimpleNamespace
from typing import Any

import numpy as np
import pandas as pd

from perchpipe.aero.database import AeroDatabase
from perchpipe.aircraft.loads import AircraftModel
from perchpipe.ocp import aircraft, aircraft_phases, perch, point_mass
from perchpipe.ocp.resimulation import vary_start_speed
from perchpipe.ocp.settings import RefinementSettings, SolverSettings, TranscriptionSettings
from perchpipe.ocp.solver import GUESS_IPOPT_OPTIONS, WARM_START_IPOPT_OPTIONS
from perchpipe.stages.trajectory.cases import Case
from perchpipe.stages.trajectory.frames import perch_guess_from_frame
from perchpipe.stages.trajectory.settings import TrajectorySettings
from perchpipe.tools.io import Progress, read_parquet


def elevator_authority(
    model: AircraftModel,
    problem: aircraft.AircraftProblem,
    interpolants: Mapping[str, Any],
    r: aircraft.AircraftTrajectory,
) -> dict[str, np.ndarray]:
    """ΔC_M available from full up and full down elevator along a trajectory (Fig. 3.23): the
    pitching moment at each sample with δe at its limits minus the moment with the trajectory's
    own δe, every other state and control unchanged. ``interpolants`` must keep the tail's δe
    axis (``interpolants_for(..., free_elevator=True)``)."""
    import casadi as ca

    from perchpipe.flight.perching import casadi_rhs

    f = casadi_rhs(model, problem.stall_model, interpolants, with_coefficients=True)
    lo, hi = np.radians(model.aircraft.limits["elevator_deg"])
    n = r.states.shape[0]
    u = np.array(aircraft.full_controls(ca, problem, ca.DM(r.states.T), ca.DM(r.controls.T)))
    fm = f.map(n)

    def cm(elev):
        uu = u.copy()
        if elev is not None:
            uu[4, :] = elev
        return np.array(fm(r.states[:, :9].T, uu)[1])[2]

    nominal = cm(None)
    return {"CM": nominal, "dCM_up": cm(lo) - nominal, "dCM_down": cm(hi) - nominal}


def better_perch(a: Any, b: Any, *, undershoot_tolerance: float = 1e-4, dive_tolerance: float = 0.0) -> bool:
    """Whether perch ``a`` beats ``b`` (:class:`aircraft.PerchResult`, or anything with
    its ``success``, ``undershoot`` and ``dive_altitude``): success first, then the undershoot
    (the priority of (3.9) over (3.8)), then, within ``undershoot_tolerance`` (l), a dive
    altitude lower by more than ``dive_tolerance`` (l)."""
    if a.success != b.success:
        return a.success
    if abs(a.undershoot - b.undershoot) > undershoot_tolerance:
        return a.undershoot < b.undershoot
    return a.dive_altitude < b.dive_altitude - dive_tolerance


#: the kinds of warm start of an aircraft case, in the order they are tried
START_ROLES = ("nested", "sibling", "twin")


def start_role(case: Case, record: Mapping[str, Any]) -> str:
    """How the optimum in ``record`` (a case file's record) relates to ``case``: ``nested``, the
    same configuration and c.g. with bounds no wider (a feasible point,
    :func:`~perchpipe.stages.trajectory.wiring.nested_predecessors`); ``sibling``, the same
    configuration at another c.g. or with a tighter bound (a guess); ``twin``, the other
    configuration."""
    if record["kind"] != case.kind:
        return "twin"
    if record.get("cg") != case.cg or record.get("final_speed", case.final_speed) != case.final_speed:
        return "sibling"
    within = all(record.get(k, getattr(case, k)) <= getattr(case, k) for k in ("thrust_to_weight", "alpha_max_deg"))
    return "nested" if within else "sibling"


#: Start-speed factors of Fig. 3.8 (V0 / V*, V* the optimum's start speed).
FIG_3_8_FACTORS = (0.9, 1.0, 1.1)


def start_speed_family(
    problem: point_mass.ClimbProblem, climb: point_mass.TrajectoryResult, factors: tuple[float, ...] = FIG_3_8_FACTORS
) -> list[dict[str, Any]]:
    """Fig. 3.8 data: the climb optimum's open-loop controls flown from V0 = factor · V*
    (:func:`perchpipe.ocp.resimulation.vary_start_speed`), as JSON-ready records for the case metadata:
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
        for r in vary_start_speed(problem, climb, factors)
    ]


def point_mass_problem(c: Case, aero: point_mass.PointMassAero, V0: float) -> point_mass.ClimbProblem:
    """The point-mass climb problem of case ``c`` from start speed ``V0``."""
    return point_mass.ClimbProblem(
        V0=float(V0),
        Vf=c.final_speed,
        alpha_max_rad=float(np.radians(c.alpha_max_deg)),
        thrust_max=c.thrust_to_weight,
        aero=aero,
    )


def point_mass_settings(settings: TrajectorySettings) -> tuple[TranscriptionSettings, SolverSettings]:
    """The point-mass climb scan's transcription and solver settings. (The point-mass dive keeps
    the solver's own ε of 1e-3: :func:`point_mass_dive_settings`.)"""
    transcription = TranscriptionSettings(
        n_climb=settings.n_intervals.point_mass, control_smoothing=settings.control_smoothing
    )
    return transcription, SolverSettings(n_starts=settings.point_mass.n_starts)


def point_mass_dive_settings(settings: TrajectorySettings) -> TranscriptionSettings:
    """The point-mass dive's transcription: ``n_intervals.dive`` equal intervals."""
    return TranscriptionSettings(n_dive=settings.n_intervals.dive)


def aircraft_transcription(settings: TrajectorySettings) -> TranscriptionSettings:
    """The aircraft phases' transcription: meshes, ε and the mixing-state treatment."""
    n = settings.n_intervals
    return TranscriptionSettings(
        n_climb=n.climb,
        n_dive=n.dive,
        dive_grading=settings.dive_grading,
        control_smoothing=settings.control_smoothing,
        mixing=settings.mixing_transcription,
    )


def aircraft_problem_settings(settings: TrajectorySettings) -> dict[str, Any]:
    """The :class:`~perchpipe.ocp.aircraft.AircraftProblem` fields the settings hold (besides the case's
    bounds): the speed bounds and the dive's start, longest duration and weight."""
    return {
        "V0_bounds": settings.V0_bounds,
        "dive_start": settings.dive_start,
        "dive_max_time": settings.dive_max_time,
        "dive_weight": settings.dive_weight,
    }


def _refinement_settings(settings: TrajectorySettings) -> RefinementSettings:
    """The mesh refinement of :func:`perch.refine_perch` from ``mesh_refinement``."""
    mr = settings.mesh_refinement
    return RefinementSettings(tolerance=mr.tolerance, max_passes=mr.max_passes, max_intervals=mr.max_intervals)


@dataclass(frozen=True, eq=False)
class AircraftSetup:
    """What one aircraft case is solved on, built once per case: the model, its problem, the NLP's
    database lookups, the cruise it starts from, and the database and cruise α (rad) for a
    conventional twin's own cruise."""

    model: AircraftModel
    problem: aircraft.AircraftProblem
    interpolants: Mapping[str, Any]
    cruise: aircraft.CruiseState
    database: AeroDatabase
    cruise_alpha_rad: float


def solve_aircraft_case(
    c: Case,
    settings: TrajectorySettings,
    setup: AircraftSetup,
    warm_starts: Sequence[str] = (),
    logger: logging.Logger | None = None,
    incumbent: Mapping[str, Any] | None = None,
) -> tuple[aircraft.PerchResult | None, str]:
    """The perch of an aircraft case (:func:`best_start`), its meshes then refined until every
    interval meets the per-interval tolerance (``mesh_refinement``,
    :func:`perch.refine_perch`), then, with ``dive_priority: lexicographic``, its
    dive shortened with the undershoot held (:func:`perch.lexicographic_dive`). A
    nested optimum kept as it is was refined in its own case and is not solved again.

    With an ``incumbent`` (the record of this case's round-1 optimum, the second round of
    :func:`~perchpipe.stages.trajectory.wiring.rule_inputs`) only ``warm_starts`` run, no cold path,
    and the result is None unless it beats the incumbent (:func:`better_perch`, after refinement); a
    start that ends more than :data:`ROUND2_REFINE_MARGIN` above it is not refined."""
    model, problem, ip, cruise = setup.model, setup.problem, setup.interpolants, setup.cruise
    log = logger or logging.getLogger(__name__)
    held = None if incumbent is None else _record_as_perch(incumbent)
    if held is not None and not warm_starts:
        return None, "none"
    best, start = best_start(
        c,
        settings,
        setup,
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
    refinement = _refinement_settings(settings)
    transcription = aircraft_transcription(settings)
    joint_solver = SolverSettings(ipopt_options={"ipopt.max_iter": settings.joint_max_iter})
    if refinement.max_passes > 0 and best.success and best.method == "joint" and not start.startswith("as is"):
        best = perch.refine_perch(model, problem, ip, cruise, best, transcription, joint_solver, refinement)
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
        settings.dive_priority == "lexicographic"
        and best.success
        and best.method == "joint"
        and not start.startswith("as is")
    ):
        best, lex = perch.lexicographic_dive(
            model, problem, ip, cruise, best, transcription, joint_solver, tolerance=settings.lexicographic_tolerance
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
    settings: TrajectorySettings,
    setup: AircraftSetup,
    warm_starts: Sequence[str] = (),
    logger: logging.Logger | None = None,
    cold_path: str | None = None,
    to_beat: Any | None = None,
) -> tuple[aircraft.PerchResult | None, str]:
    """The perch of an aircraft case on the configured meshes, and which start won.

    With ``method: joint`` the joint NLP is first started from each of ``warm_starts`` (the optima
    of :func:`~perchpipe.stages.trajectory.wiring.nested_predecessors`, in the order of
    :data:`START_ROLES`). A nested optimum (same configuration and c.g., a bound widened) is a
    feasible point, and the solve starts where it is
    (:data:`WARM_START_IPOPT_OPTIONS`); once one has solved, the other starts are
    skipped. The neutral c.g.'s optimum (for a stable or unstable c.g.) and a morphing case's
    conventional twin are only guesses of the right shape; the twin is skipped once the neutral
    c.g.'s start solved. From the neutral c.g.'s optimum the NLP runs twice, from an intermediate
    barrier start (:data:`GUESS_IPOPT_OPTIONS`) and from the warm one, since no
    one start wins every case; from the twin, IPOPT's default start (the measurements behind these
    choices: docs/decisions.md).

    The cold path, :func:`perch.perch` (the climb alone, the soft dive, then the
    joint NLP), runs by ``settings.cold_path``: ``unsolved`` only when no start solved, or
    ``always``; the argument ``cold_path`` overrides it, and ``"never"`` (the second round)
    returns None if no start solved. With ``to_beat`` (the second round's incumbent, as
    :func:`better_perch` reads it) a sibling's warm barrier start runs first and the
    intermediate one only if the warm one beat neither ``to_beat`` nor the best so far. The
    best result by :func:`better_perch` is returned, never worse than a nested optimum
    (:func:`_no_worse_than_nested`). The joint NLP's iterations are capped by
    ``settings.joint_max_iter`` (a capped solve is a recorded failure).
    """
    model, problem, ip, cruise = setup.model, setup.problem, setup.interpolants, setup.cruise
    log = logger or logging.getLogger(__name__)
    n = settings.n_intervals
    transcription = aircraft_transcription(settings)
    joint = settings.method == "joint"
    options = {"ipopt.max_iter": settings.joint_max_iter}
    warm_options = {**WARM_START_IPOPT_OPTIONS, **options}
    # a nested optimum is a feasible point: start where it is. Another c.g.'s optimum is a
    # guess, and no one barrier start wins every case (GUESS_IPOPT_OPTIONS):
    # the intermediate one and the warm one both run. The twin: IPOPT's default.
    attempts_of_role = {
        "nested": [("warm", warm_options)],
        "sibling": [("intermediate", {**GUESS_IPOPT_OPTIONS, **options}), ("warm", warm_options)],
        "twin": [("default", options)],
    }
    if to_beat is not None:
        attempts_of_role["sibling"].reverse()
    best: aircraft.PerchResult | None = None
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
            break  # a nested optimum bounds the case; a same-configuration one is preferred to the twin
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
            w = perch.perch_joint(
                model, problem, ip, cruise, g, transcription, SolverSettings(ipopt_options=ipopt_options)
            )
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
    mode = cold_path or settings.cold_path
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
        conv_cruise = aircraft.cruise_trim(model, conv, setup.cruise_alpha_rad)
        first = aircraft_phases.climb(
            model,
            conv,
            aircraft.interpolants_for(setup.database, conv),
            conv_cruise,
            replace(transcription, n_climb=max(10, n.climb // 2)),
            SolverSettings(),
        )
        log.info("%s: conventional warm start %s (%.1f s)", c.name, first.status, first.wall_time_s)
        guess = aircraft_phases.guess_from(first, problem, cruise)
    res = perch.perch(
        model,
        problem,
        ip,
        cruise,
        transcription,
        SolverSettings(joint_ipopt_options=options),
        method=settings.method,
        guess=guess,
    )
    progress.update()
    if best is None or better_perch(res, best):
        best, start = res, "cold"
    return _no_worse_than_nested(best, start, c, problem, cruise, loaded, log)


def _no_worse_than_nested(
    best: aircraft.PerchResult,
    start: str,
    c: Case,
    problem: aircraft.AircraftProblem,
    cruise: aircraft.CruiseState,
    warm_starts: Sequence[tuple[str, pd.DataFrame, Mapping[str, Any]]],
    log: logging.Logger,
) -> tuple[aircraft.PerchResult, str]:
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
        best, start = aircraft.PerchResult(d, cl, cruise, method="joint"), f"as is from {path}"
    return best, start
