"""Entry points of rules ``trajectory_crosscheck`` and ``crosscheck_summary``: the dissertation's own
global method (simulated annealing then SQP on direct shooting, from its own seeded random starts)
against the collocation on the same climb problem, one trajectory case at a time.

Point-mass cases: :func:`perchpipe.ocp.shooting.climb_shooting_search` against
:func:`perchpipe.ocp.point_mass.climb_collocation` from its cold guesses and from the shooting's
best, at the case's own start speed, aero and bounds (read from the case artifact). Aircraft
cases (the conventional aircraft): :func:`perchpipe.ocp.aircraft_shooting.climb_shooting_search`
against :func:`perchpipe.ocp.aircraft_phases.climb` with V0 fixed to the case's, the model built
as the trajectory stage builds it. Never started from a collocation optimum. Computer times go to
the log and to the job's timing file, never into the artifacts (docs/methods/crosscheck.md).
"""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

import numpy as np
import pandas as pd

from perchpipe.aero.stall import StallModel
from perchpipe.flight.point_mass import PointMassAero
from perchpipe.ocp import aircraft_phases, aircraft_shooting, point_mass, shooting
from perchpipe.ocp.refinement import double_until_resolved
from perchpipe.ocp.resimulation import local_defects, point_mass_system
from perchpipe.ocp.settings import SolverSettings, TranscriptionSettings
from perchpipe.stages.trajectory.settings import StallSettings
from perchpipe.tools.io import atomic_path, configure_job_log, read_parquet, write_parquet

#: a shooting optimum this much (l) below the collocation's is "a hole in the collocation's search"
#: (about the collocation's own spread between equivalent meshes; docs/methods/crosscheck.md)
TOLERANCE = 1e-3
ROW_COLUMNS = (
    "method",
    "start",
    "label",
    "undershoot",
    "objective",
    "success",
    "feasible",
    "status",
    "iterations",
    "evaluations",
    "constraint_violation",
    "t_final",
    "climb_defect",
)
UNITS = {
    "undershoot": "l = 2m/(rho S)",
    "objective": "l (undershoot + smoothing penalty)",
    "t_final": "sqrt(l/g)",
    "climb_defect": "largest per-interval RK defect of V, gamma, x, h of a point-mass collocation climb (their units)",
    "constraint_violation": "nondimensional",
    "evaluations": "shooting: integrations (and Jacobians); collocation: -1",
}


def settings_of(cfg: Mapping[str, Any]) -> dict[str, int]:
    """The search's size from the rule's ``crosscheck`` params (starts, seed, nodes, annealing iterations)."""
    return {k: int(cfg[k]) for k in ("starts", "seed", "nodes", "annealing_maxiter")}


def verdict(shooting_best: float | None, collocation_best: float | None, tolerance: float = TOLERANCE) -> str:
    """ "collocation no worse" unless the shooting's best undershoot is below the collocation's best by
    more than ``tolerance`` (l); a method without a successful optimum is named."""
    if shooting_best is None:
        return "shooting found no feasible optimum"
    if collocation_best is None:
        return "collocation found no feasible optimum"
    gap = collocation_best - shooting_best
    if gap > tolerance:
        return f"shooting better by {gap:.4f} l: a hole in the search"
    return "collocation no worse"


def smoothing_of(tcfg: Mapping[str, Any], kind: str) -> float:
    """The case's ε of the control-smoothing penalty from its config slice: one number, or one
    per family (``{point_mass: ..., aircraft: ...}``)."""
    eps = tcfg["control_smoothing"]
    if isinstance(eps, Mapping):
        return float(eps["point_mass" if kind == "point_mass" else "aircraft"])
    return float(eps)


def _collocation_row(start: int, label: str, r: Any, undershoot: float, objective: float) -> dict[str, Any]:
    """One collocation start's row."""
    return {
        "method": "collocation",
        "start": start,
        "label": label,
        "undershoot": float(undershoot),
        "objective": float(objective),
        "success": bool(r.success),
        "feasible": bool(r.success),
        "status": str(r.status),
        "iterations": int(r.iterations),
        "evaluations": -1,
        "constraint_violation": float(r.constraint_violation),
        "t_final": float(r.t_final),
    }


def _checked_row(
    problem: point_mass.ClimbProblem,
    start: int,
    label: str,
    r: Any,
    tolerance: float,
    transcription: TranscriptionSettings | None = None,
    max_intervals: int = 0,
) -> dict[str, Any]:
    """A point-mass collocation optimum's row, judged as the trajectory stage judges its optima: while
    its climb's largest per-interval RK defect (:func:`perchpipe.ocp.resimulation.local_defects`)
    exceeds ``tolerance`` it is solved again from itself on twice the intervals of ``transcription``,
    up to ``max_intervals``; one still above is ``mesh_unresolved`` and not feasible (a long climb on
    a fixed mesh can "find" a trajectory that does not exist). Iterations are summed."""

    def defect_of(x: Any) -> float:
        return float(local_defects(point_mass_system(problem, x)).max())

    defect = defect_of(r) if r.success else float("nan")
    iterations = r.iterations
    if transcription is not None and r.success:
        r, _, defect, tried = double_until_resolved(
            r,
            transcription.n_climb,
            defect,
            lambda n, x: point_mass.climb_collocation(
                problem, replace(transcription, n_climb=n), SolverSettings(), guess=x
            ),
            defect_of,
            lambda f: f.success,
            tolerance,
            max_intervals,
        )
        iterations += sum(f.iterations for f in tried)
    row = _collocation_row(start, label, r, r.undershoot, r.extra["objective"])
    row.update(iterations=int(iterations), climb_defect=defect)
    if r.success and defect > tolerance:
        row.update(feasible=False, status="mesh_unresolved")
    return row


def _best(rows: Sequence[Mapping[str, Any]], method: str, labels: tuple[str, ...] | None = None) -> float | None:
    ok = [
        r["undershoot"]
        for r in rows
        if r["method"] == method and r["feasible"] and (labels is None or r["label"].startswith(labels))
    ]
    return float(min(ok)) if ok else None


def _point_mass(record: Mapping[str, Any], tcfg: Mapping[str, Any], size: Mapping[str, int], logger, times):
    """The point-mass case's rows: the shooting search, then the collocation from its cold guesses
    and from the shooting's best, all at the case's start speed."""
    aero = PointMassAero(**record["point_mass_aero"], stall_model=StallModel(**record["point_mass_stall_model"]))
    problem = point_mass.ClimbProblem(
        V0=float(record["start_speed"]),
        Vf=float(record["final_speed"]),
        alpha_max_rad=float(np.radians(record["alpha_max_deg"])),
        thrust_max=float(record["thrust_to_weight"]),
        aero=aero,
    )
    eps = smoothing_of(tcfg, "point_mass")
    # the annealing and SLSQP on 1000 fixed RK4 steps with exact Jacobians (RK45 with forward
    # differences took 70-120 s per start at t_f 1.3, RK4 5 s; docs/methods/crosscheck.md); every
    # result's trajectory and undershoot are RK45's at rtol 1e-8
    s = shooting.ShootingSettings(
        n_nodes=size["nodes"],
        control_smoothing=eps,
        rtol=1e-8,
        fd_step=1e-5,
        maxiter=100,
        annealing_maxiter=size["annealing_maxiter"],
        annealing_rtol=1e-6,
        n_path=60,
        integrator="rk4",
        n_steps=1000,
        search_final_time=(0.5, point_mass.T_FINAL_MAX),  # the collocation's box (some optima hover near it)
    )
    t0 = time.perf_counter()
    best, rows = shooting.climb_shooting_search(problem, s, size["starts"], size["seed"])
    times["shooting_start_wall_times_s"] = best.extra["start_wall_times_s"]
    times["shooting_wall_time_s"] = time.perf_counter() - t0
    rows = [{"method": "shooting", "label": f"random {r['start']}", **r} for r in rows]
    transcription = TranscriptionSettings(n_climb=int(tcfg["n_intervals"]["point_mass"]), control_smoothing=eps)
    tolerance = float(tcfg["mesh_refinement"]["tolerance"][0])
    max_intervals = int(tcfg["mesh_refinement"]["max_intervals"])
    t0 = time.perf_counter()
    n_cold = 3
    cold = point_mass.climb_collocation_starts(problem, transcription, SolverSettings(n_starts=n_cold))
    times["collocation_cold_wall_time_s"] = time.perf_counter() - t0
    labels = [g[0] for g in point_mass.cold_guesses(problem, problem.Vf, n=3, n_laws=n_cold)]
    for i, (label, r) in enumerate(zip(labels, cold)):
        rows.append(_checked_row(problem, i, f"cold:{label}", r, tolerance, transcription, max_intervals))
    if best.constraint_violation < shooting.FEASIBLE:
        t0 = time.perf_counter()
        from_best = point_mass.climb_collocation(problem, transcription, SolverSettings(), guess=best)
        times["collocation_from_shooting_wall_time_s"] = time.perf_counter() - t0
        rows.append(
            _checked_row(problem, n_cold, "from shooting best", from_best, tolerance, transcription, max_intervals)
        )
    logger.info(
        "point mass at V0 = %g: shooting %s, collocation cold %s",
        problem.V0,
        best.undershoot,
        [r["undershoot"] for r in rows if r["label"].startswith("cold")],
    )
    return rows, {"start_speed": problem.V0}


def _aircraft(
    record: Mapping[str, Any],
    tcfg: Mapping[str, Any],
    size: Mapping[str, int],
    aircraft: Mapping[str, Any],
    wingbody: str,
    tail: str,
    calibration: str | None,
    logger,
    times,
):
    """The aircraft case's rows: the shooting search of the conventional climb at the case's V0,
    then the collocation climb alone on the same problem, cold and from the shooting's best."""
    from perchpipe.aircraft import airframe as ac_mod
    from perchpipe.ocp.aircraft import AircraftProblem, cruise_trim, interpolants_for
    from perchpipe.stages.aero import read_database
    from perchpipe.stages.calibration import calibrated_aircraft
    from perchpipe.stages.trajectory.setup import model_for_cg

    V0 = float(record["start_speed"])
    ac = ac_mod.aircraft_from_mapping(calibrated_aircraft(aircraft, calibration))
    db = read_database(wingbody, tail)
    margin = float(tcfg["aircraft"]["cg_static_margin"][record["cg"]])
    model = model_for_cg(ac, db, margin)
    problem = AircraftProblem.from_aircraft(
        model,
        record["kind"],
        float(record["thrust_to_weight"]),
        within_database=bool(tcfg["aircraft"]["actuators_within_database"]),
        Vf=float(record["final_speed"]),
        alpha_max_rad=float(np.radians(record["alpha_max_deg"])),
        stall_model=StallSettings.from_config(tcfg["stall"]).model(),
        V0_bounds=(V0, V0),
    )
    ip = interpolants_for(db, problem)
    cruise = cruise_trim(model, problem, float(np.radians(record["cruise_alpha_deg"])))
    eps = smoothing_of(tcfg, record["kind"])
    s = aircraft_shooting.AircraftShootingSettings(
        n_nodes=size["nodes"], control_smoothing=eps, annealing_maxiter=size["annealing_maxiter"]
    )
    t0 = time.perf_counter()
    best, rows, nlp = aircraft_shooting.climb_shooting_search(model, problem, ip, V0, s, size["starts"], size["seed"])
    times["shooting_start_wall_times_s"] = best.extra["start_wall_times_s"]
    times["shooting_wall_time_s"] = time.perf_counter() - t0
    rows = [{"method": "shooting", "label": f"random {r['start']}", **r} for r in rows]
    transcription = TranscriptionSettings(
        n_climb=int(tcfg["n_intervals"]["climb"]),
        control_smoothing=eps,
        mixing=str(tcfg["mixing_transcription"]),
    )
    t0 = time.perf_counter()
    cold = aircraft_phases.climb(model, problem, ip, cruise, transcription, SolverSettings())
    times["collocation_cold_wall_time_s"] = time.perf_counter() - t0
    rows.append(_collocation_row(0, "cold", cold, cold.cost, cold.cost + cold.extra["smoothing_penalty"]))
    if best.constraint_violation < shooting.FEASIBLE:
        t0 = time.perf_counter()
        guess = aircraft_shooting.collocation_guess(best)
        warm = aircraft_phases.climb(model, problem, ip, cruise, transcription, SolverSettings(), guess=guess)
        times["collocation_from_shooting_wall_time_s"] = time.perf_counter() - t0
        rows.append(
            _collocation_row(1, "from shooting best", warm, warm.cost, warm.cost + warm.extra["smoothing_penalty"])
        )
    check = {
        "rk45_undershoot": best.extra["rk45_undershoot"],
        "rk45_final_speed_error": best.extra["rk45_final_speed_error"],
        "integrator": best.extra["integrator"],
    }
    logger.info(
        "aircraft at V0 = %g: shooting %s (RK45 check %s), collocation cold %s", V0, best.cost, check, cold.cost
    )
    return rows, {"start_speed": V0, "shooting_rk45_check": check}


def run_crosscheck(
    *,
    case_artifact: str,
    cfg: Mapping[str, Any],
    output: str,
    timings: str | None = None,
    log: str | None = None,
    aircraft: Mapping[str, Any] | None = None,
    wingbody: str | None = None,
    tail: str | None = None,
    calibration: str | None = None,
) -> dict[str, Any]:
    """Rule ``trajectory_crosscheck``: one case's per-start rows of both methods and the verdict.

    ``cfg`` is the ``trajectories.crosscheck`` block (starts, seed, nodes, annealing_maxiter);
    the case's problem (start speed, aero, bounds, the collocation's ε and meshes) comes from
    ``case_artifact``'s record and config slice. Aircraft cases need ``aircraft`` (the file's
    mapping), the aero tables and the calibration, as rule ``trajectory``."""
    started = time.perf_counter()
    configure_job_log(log)
    logger = logging.getLogger(__name__)
    _, meta = read_parquet(case_artifact, expected="trajectories/case")
    record, tcfg = meta["extra"]["record"], meta["config"]["trajectories"]
    size = settings_of(cfg)
    times: dict[str, Any] = {}
    if record["kind"] == "point_mass":
        rows, info = _point_mass(record, tcfg, size, logger, times)
    else:
        if aircraft is None or wingbody is None or tail is None:
            raise ValueError(f"{record['name']}: an aircraft case needs the aircraft file and the aero tables")
        rows, info = _aircraft(record, tcfg, size, aircraft, wingbody, tail, calibration, logger, times)
    frame = pd.DataFrame(rows, columns=list(ROW_COLUMNS))
    shoot = _best(rows, "shooting")
    cold = _best(rows, "collocation", ("cold",))
    own = record.get("undershoot")
    warm = _best(rows, "collocation", ("from shooting",))
    candidates = [u for u in (cold, own if record.get("success") else None) if u is not None]
    coll = min(candidates) if candidates else None
    summary = {
        "case": record["name"],
        "kind": record["kind"],
        **info,
        "shooting_best_undershoot": shoot,
        "collocation_cold_undershoot": cold,
        "collocation_from_shooting_undershoot": warm,
        "case_undershoot": own,
        "collocation_best_undershoot": coll,
        "difference": None if shoot is None or coll is None else shoot - coll,
        "verdict": verdict(shoot, coll),
        # the collocation from the shooting's basin below the collocation's own best: its starts miss that basin
        "from_shooting_better": bool(warm is not None and coll is not None and warm < coll - TOLERANCE),
        "tolerance": TOLERANCE,
        "search": size,
        "shooting_iterations": int(frame.loc[frame["method"] == "shooting", "iterations"].sum()),
        "shooting_evaluations": int(frame.loc[frame["method"] == "shooting", "evaluations"].sum()),
        "collocation_iterations": int(frame.loc[frame["method"] == "collocation", "iterations"].sum()),
    }
    write_parquet(
        frame,
        output,
        artifact="trajectories/crosscheck",
        config_slice={"crosscheck": cfg, "case": record["name"]},
        extra={"crosscheck": summary, "units": UNITS, "case_artifact": case_artifact},
    )
    times["total_wall_time_s"] = time.perf_counter() - started
    logger.info("%s: %s; timings (s) %s", record["name"], summary["verdict"], json.dumps(times, sort_keys=True))
    if timings is not None:
        with atomic_path(timings) as tmp:
            tmp.write_text(json.dumps({"case": record["name"], **times}, sort_keys=True, indent=1) + "\n")
    return summary


SUMMARY_COLUMNS = (
    "case",
    "kind",
    "start_speed",
    "shooting_best_undershoot",
    "collocation_best_undershoot",
    "collocation_cold_undershoot",
    "collocation_from_shooting_undershoot",
    "case_undershoot",
    "difference",
    "verdict",
    "from_shooting_better",
    "shooting_iterations",
    "shooting_evaluations",
    "collocation_iterations",
)


def run_summary(*, inputs: Sequence[str], cfg: Mapping[str, Any], output: str, log: str | None = None) -> pd.DataFrame:
    """Rule ``crosscheck_summary``: one row per case from the cross-check artifacts (no times)."""
    configure_job_log(log)
    rows = []
    for path in inputs:
        _, meta = read_parquet(path, expected="trajectories/crosscheck")
        s = meta["extra"]["crosscheck"]
        rows.append({k: s.get(k) for k in SUMMARY_COLUMNS})
    frame = pd.DataFrame(rows, columns=list(SUMMARY_COLUMNS))
    holes = int(frame["verdict"].str.startswith("shooting better").sum()) if len(frame) else 0
    write_parquet(
        frame,
        output,
        artifact="trajectories/crosscheck_summary",
        config_slice={"crosscheck": cfg},
        extra={"units": UNITS, "holes": holes, "cases": len(frame)},
    )
    logging.getLogger(__name__).info("cross-check summary: %d cases, %d holes", len(frame), holes)
    return frame


def timing_table(paths: Sequence[str]) -> pd.DataFrame:
    """The jobs' computer times (results/timings/crosscheck/*.json) as one row per case, for
    bench-style code: total, shooting (and its mean per start) and collocation wall times in s."""
    rows = []
    for path in paths:
        with open(path) as fh:
            t = json.load(fh)
        starts = t.get("shooting_start_wall_times_s") or []
        rows.append(
            {
                "case": t["case"],
                "total_wall_time_s": t.get("total_wall_time_s"),
                "shooting_wall_time_s": t.get("shooting_wall_time_s"),
                "shooting_mean_start_wall_time_s": float(np.mean(starts)) if starts else None,
                "collocation_cold_wall_time_s": t.get("collocation_cold_wall_time_s"),
                "collocation_from_shooting_wall_time_s": t.get("collocation_from_shooting_wall_time_s"),
            }
        )
    return pd.DataFrame(rows)
