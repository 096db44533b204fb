"""Entry points of rules ``trajectory_search`` (:func:`run_batch`: one batch of a case's global
search) and ``trajectory`` (:func:`run_case`: the gather, basin hopping from the best of the batches,
the case's artifact and its local-optimum table); the jobs' computer times kept out of the
artifacts (:func:`split_timings`)."""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np
import pandas as pd

from perchpipe.aircraft import airframe as ac_mod
from perchpipe.ocp import aircraft_search, point_mass_search, search
from perchpipe.ocp.perch import lexicographic_dive, refine_perch
from perchpipe.ocp.point_mass import ClimbProblem
from perchpipe.ocp.refinement import phase_defect
from perchpipe.ocp.resimulation import aircraft_system, local_defects, point_mass_system, resimulate
from perchpipe.ocp.settings import RefinementSettings, SolverSettings
from perchpipe.stages.aero import read_database
from perchpipe.stages.calibration import calibrated_aircraft
from perchpipe.stages.trajectory.cases import Case, validate_case
from perchpipe.stages.trajectory.frames import UNITS, _frame_aircraft, _frame_point_mass, authority_both_fraction
from perchpipe.stages.trajectory.settings import TrajectorySettings
from perchpipe.stages.trajectory.setup import CaseSetup, aircraft_transcription, case_setup
from perchpipe.stages.trajectory.solve import elevator_authority, start_speed_family
from perchpipe.tools.io import atomic_path, configure_job_log, read_parquet, write_parquet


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


def write_timings(path: str | None, name: str, timings: Mapping[str, Any], logger: logging.Logger) -> None:
    """Log a job's computer times and write them to ``path`` (JSON: ``case`` and the times in s by
    :func:`split_timings` path, or ``rows``: one per solve), the job's timing file: read by bench/,
    by nothing in the workflow (it differs on every run)."""
    import json

    record = {"case": name, **timings}
    logger.info("%s: timings (s) %s", name, json.dumps(timings, sort_keys=True))
    if path is not None:
        with atomic_path(path) as tmp:
            tmp.write_text(json.dumps(record, sort_keys=True, indent=1) + "\n")


@dataclass(frozen=True)
class JobInputs:
    """What every job of a case reads: the case, its settings, the calibrated aircraft, the aero
    database, the trim sweep and the cruise α (rad)."""

    case: Case
    settings: TrajectorySettings
    aircraft: ac_mod.Aircraft
    database: Any
    sweep: pd.DataFrame
    cruise_alpha_rad: float


def _inputs(case, cfg, aircraft, wingbody, tail, trim_sweep, calibration) -> JobInputs:
    c = Case(**case)
    validate_case(c, cfg)
    settings = TrajectorySettings.from_config(cfg)
    ac = ac_mod.aircraft_from_mapping(calibrated_aircraft(aircraft, calibration))
    meta = read_parquet(trim_sweep, expected="trim/sweep")[1]
    cruise_alpha = np.radians(float(meta["extra"]["optimum"]["0"]["alpha_min_power_deg"]))
    return JobInputs(c, settings, ac, read_database(wingbody, tail), pd.read_parquet(trim_sweep), cruise_alpha)


def _setup(j: JobInputs, logger: logging.Logger) -> CaseSetup:
    return case_setup(j.case, j.settings, j.aircraft, j.database, j.sweep, j.cruise_alpha_rad, logger)


def run_batch(
    *,
    case: Mapping[str, Any],
    cfg: Mapping[str, Any],
    aircraft: Mapping[str, Any],
    wingbody: str,
    tail: str,
    trim_sweep: str,
    calibration: str | None,
    batch: int,
    output: str,
    log: str | None = None,
    timings: str | None = None,
) -> dict[str, Any]:
    """Entry point of rule ``trajectory_search``: batch ``batch`` of the case's design
    (:func:`perchpipe.ocp.search.run_batch`), its rows and its best fine solve written to ``output``."""
    configure_job_log(log)
    logger = logging.getLogger(__name__)
    j = _inputs(case, cfg, aircraft, wingbody, tail, trim_sweep, calibration)
    setup = _setup(j, logger)
    res = search.run_batch(setup.adapter, setup.search, int(batch), lambda m: logger.info("%s: %s", j.case.name, m))
    best = setup.encode(res.best)
    write_parquet(
        pd.DataFrame(res.rows),
        output,
        artifact="trajectories/search_batch",
        config_slice={"trajectories": cfg, "case": case, "batch": int(batch)},
        extra={"best": best, "dimensions": list(setup.adapter.dimensions), "case": j.case.name, "batch": int(batch)},
    )
    rows = [{"start": r["start"], "stage": r["stage"], "wall_time_s": t} for r, t in zip(res.rows, res.times_s)]
    write_timings(timings, j.case.name, {"batch": int(batch), "rows": rows}, logger)
    return {"rows": res.rows, "best": best}


def _gather(setup: CaseSetup, batches: Sequence[str], logger: logging.Logger):
    """The batches' rows and the best of their fine solves."""
    rows: list[dict[str, Any]] = []
    best: search.Solve | None = None
    for path in batches:
        frame, meta = read_parquet(path, expected="trajectories/search_batch")
        rows += frame.to_dict("records")
        s = setup.decode(meta["extra"]["best"])
        if s is not None and s.better_than(best):
            best = s
    rows.sort(key=lambda r: (r["stage"] != "coarse", r["start"]))
    return rows, best


def _finish_point_mass(setup: CaseSetup, best: search.Solve) -> tuple[dict[str, Any], pd.DataFrame, list]:
    """A point-mass optimum's record fields, frame and Fig. 3.8 family."""
    climb = point_mass_search.to_result(setup.problem, best, "climb")
    dive = point_mass_search.to_result(setup.problem, best, "dive")
    problem: ClimbProblem = replace(setup.problem, V0=float(best.start_speed))
    resim = resimulate(point_mass_system(problem, climb))
    frame = _frame_point_mass(dive, climb, setup.scales)
    family = start_speed_family(problem, climb) if best.success else []
    fields = dict(
        status=best.status,
        success=bool(best.success),
        undershoot=best.undershoot,
        start_speed=best.start_speed,
        climb_time=best.climb_time,
        iterations=best.iterations,
        constraint_violation=float(best.solution["violation"]),
        resimulation_defect=resim.defect_max,
        climb_local_defect=phase_defect(local_defects(point_mass_system(problem, climb)), ((0, 1, 2, 3),))["flight"]
        if best.success
        else None,
        dive_status=best.status,
        dive_success=bool(best.success),
        dive_altitude=best.dive_altitude,
        dive_time=dive.t_final,
        dive_start_speed=float(dive.states[0, 0]),
        dive_start_thrust_to_weight=float(dive.controls[0, 1]),
        method="joint",
        point_mass_aero={k: v for k, v in asdict(setup.problem.aero).items() if k != "stall_model"},
        point_mass_stall_model=asdict(setup.problem.aero.stall_model),
        control_smoothing=setup.perch_settings.control_smoothing,
        climb_intervals=int(best.solution.get("climb_intervals", setup.perch_settings.climb_intervals[1])),
        mesh_tolerance_met=bool("mesh_resolution" not in best.active_bounds) if best.success else None,
    )
    return fields, frame, family


def _finish_aircraft(
    setup: CaseSetup, settings: TrajectorySettings, best: search.Solve, logger: logging.Logger
) -> tuple[search.Solve, dict[str, Any], pd.DataFrame]:
    """An aircraft optimum refined until every interval meets the tolerance (:func:`refine_perch`),
    with ``dive_priority: lexicographic`` then its dive shortened with the undershoot held; returns
    the final solve, its record fields and its frame."""
    c, model, problem, ip, cruise = setup.case, setup.model, setup.problem, setup.interpolants, setup.cruise
    mr = settings.mesh_refinement
    refinement = RefinementSettings(tolerance=mr.tolerance, max_passes=mr.max_passes, max_intervals=mr.max_intervals)
    transcription = aircraft_transcription(settings)
    joint_solver = SolverSettings(ipopt_options={"ipopt.max_iter": settings.joint_max_iter})
    res = best.solution
    if refinement.max_passes > 0 and res.success:
        res = refine_perch(model, problem, ip, cruise, res, transcription, joint_solver, refinement)
        last = res.climb.extra["mesh_refinement"]["meshes"][-1]
        logger.info(
            "%s: mesh refinement %s after %d passes (%d + %d intervals)",
            c.name,
            "met" if res.climb.extra["mesh_refinement"]["met"] else "NOT met",
            last["pass"],
            last["n_dive"],
            last["n_climb"],
        )
    if settings.dive_priority == "lexicographic" and res.success:
        res, lex = lexicographic_dive(
            model, problem, ip, cruise, res, transcription, joint_solver, tolerance=settings.lexicographic_tolerance
        )
        res = replace(res, climb=replace(res.climb, extra={**res.climb.extra, "lexicographic": lex}))
    final = aircraft_search.as_solve(problem, res)
    resim = resimulate(aircraft_system(model, problem, res.climb, ip))
    ip_authority = {**ip, **interpolants_for_authority(setup)}
    authority = {
        ph: elevator_authority(model, problem, ip_authority, r)
        for ph, r in (("dive", res.dive), ("climb", res.climb))
        if r.status != "not_attempted"
    }
    refinement_record = res.climb.extra.get("mesh_refinement")
    if refinement_record is not None:
        worst = {ph: refinement_record["meshes"][-1][f"{ph}_defect"] for ph in ("dive", "climb")}
    else:
        worst = {
            ph: phase_defect(local_defects(aircraft_system(model, problem, r, ip)))
            for ph, r in (("dive", res.dive), ("climb", res.climb))
            if r.t.size > 2
        }
    unresolved = [ph for ph, w in worst.items() if w["flight"] > mr.tolerance[0] or w["mixing"] > mr.tolerance[1]]
    if unresolved:  # the optimum is shaped by its mesh: an artificial bound like the NLP's own
        final = replace(final, active_bounds=(*final.active_bounds, "mesh_resolution"))
    for ph, w in worst.items():
        if ph in unresolved:
            logger.warning(
                "%s: the %s mesh does not resolve the %s: per-interval defect %.3g (flight), %.3g (mixing) against %s",
                c.name,
                ph,
                ph,
                w["flight"],
                w["mixing"],
                mr.tolerance,
            )
    frame = _frame_aircraft(res, setup.scales, authority)
    both = authority_both_fraction(frame["t"].to_numpy(), frame["dCM_up"].to_numpy(), frame["dCM_down"].to_numpy())
    fields = dict(
        status=res.climb.status,
        success=bool(res.climb.success),
        undershoot=res.undershoot,
        start_speed=float(res.climb.state("V")[0]),
        climb_time=res.climb.t_final,
        iterations=res.climb.iterations,
        constraint_violation=res.climb.constraint_violation,
        resimulation_defect=resim.defect_max,
        dive_status=res.dive.status,
        dive_success=bool(res.dive.success),
        dive_altitude=res.dive_altitude,
        dive_time=res.dive.t_final,
        method="joint",
        authority_both_fraction=both,
        climb_local_defect=worst.get("climb", {}).get("flight"),
        dive_local_defect=worst.get("dive", {}).get("flight"),
        climb_local_defect_mixing=worst.get("climb", {}).get("mixing"),
        dive_local_defect_mixing=worst.get("dive", {}).get("mixing"),
        mesh_tolerance_met=None if refinement_record is None else bool(refinement_record["met"]),
        mesh_passes=None if refinement_record is None else int(refinement_record["meshes"][-1]["pass"]),
        mesh_refinement=refinement_record,
        dive_intervals=int((res.dive.t.size - 1) // 2),
        climb_intervals=int((res.climb.t.size - 1) // 2),
        dive_start_speed=float(res.dive.state("V")[0]),
        dive_start_thrust_to_weight=float(res.dive.control("thrust_to_weight")[0]),
        lexicographic=res.climb.extra.get("lexicographic"),
        weighted_dive_altitude=(res.climb.extra.get("lexicographic") or {}).get("weighted", {}).get("dive_altitude"),
        cruise_speed=cruise.V,
        cruise_thrust_to_weight=cruise.thrust_to_weight,
        cruise_trimmed=cruise.converged,
        static_margin=setup.static_margin,
        body_cg_x_m=model.body_cg_x_m,
    )
    return final, fields, frame


def interpolants_for_authority(setup: CaseSetup) -> dict[str, Any]:
    """The tail's lookups with the elevator axis kept (Fig. 3.23's authority; the NLP's wing-body
    spline is reused)."""
    from perchpipe.ocp.aircraft import interpolants_for

    return interpolants_for(setup.database, setup.problem, free_elevator=True, components=("tail",))


def run_case(
    *,
    case: Mapping[str, Any],
    cfg: Mapping[str, Any],
    aircraft: Mapping[str, Any],
    wingbody: str,
    tail: str,
    trim_sweep: str,
    batches: Sequence[str],
    output: str,
    table: str,
    calibration: str | None = None,
    log: str | None = None,
    timings: str | None = None,
    batch_timings: Sequence[str] = (),
) -> dict[str, Any]:
    """Entry point of rule ``trajectory`` (the gather of rule ``trajectory_search``'s batches): the
    best of the batches' fine optima, monotonic basin hopping from it
    (:func:`perchpipe.ocp.search.basin_hop`), its dive restarted (``restart_dive`` of
    :mod:`perchpipe.ocp.point_mass_search` or :mod:`perchpipe.ocp.aircraft_search`), then the
    case's finish (point mass: resimulation and
    Fig. 3.8's family; aircraft: mesh refinement, the optional lexicographic dive, elevator authority);
    writes the case artifact ``output`` and its local-optimum table ``table``.

    The record says which bounds are active at the optimum (``active_bounds``), which of them are
    the NLP's own (``artificial_bounds_active``; then ``on_artificial_bound`` and the case is not
    counted as a result), whether the perch is flown through (``flown_through``), and how it was
    found (``search``: :func:`perchpipe.ocp.search.summary`). ``calibration``: the calibration
    stage's parameters (:func:`perchpipe.stages.calibration.calibrated_aircraft`)."""
    started = time.perf_counter()
    configure_job_log(log)
    logger = logging.getLogger(__name__)
    j = _inputs(case, cfg, aircraft, wingbody, tail, trim_sweep, calibration)
    c, settings = j.case, j.settings
    setup = _setup(j, logger)
    rows, best = _gather(setup, batches, logger)
    times = _batch_times(batch_timings)
    family: list[dict[str, Any]] = []
    hops_improved = 0
    if best is not None:
        fine = [r for r in rows if r["stage"] == "fine"]
        parent = min(fine, key=lambda r: (not r["success"], r["objective"]))
        best, hop_rows, hop_times, hops_improved = search.basin_hop(
            setup.adapter,
            setup.search,
            best,
            setup.search.starts,
            int(parent["start"]),
            lambda m: logger.info("%s: %s", c.name, m),
        )
        rows += hop_rows
        times += [{"start": r["start"], "stage": r["stage"], "wall_time_s": t} for r, t in zip(hop_rows, hop_times)]
        restart = point_mass_search.restart_dive if c.kind == "point_mass" else aircraft_search.restart_dive
        best, restart_rows, restart_times = restart(
            setup.adapter, best, setup.search.starts + len(hop_rows), int(parent["start"]), setup.search.tolerance
        )
        rows += restart_rows
        times += [
            {"start": r["start"], "stage": r["stage"], "wall_time_s": t} for r, t in zip(restart_rows, restart_times)
        ]
    record: dict[str, Any] = {**asdict(c), "cruise_alpha_deg": float(np.degrees(j.cruise_alpha_rad))}
    if best is None:
        raise RuntimeError(f"{c.name}: the batches hold no fine solve (a batch of no starts?); see {log}")
    if c.kind == "point_mass":
        fields, frame, family = _finish_point_mass(setup, best)
        final = best
    else:
        final, fields, frame = _finish_aircraft(setup, settings, best, logger)
    rows = search.mark_best(rows, best.objective, setup.search.tolerance)
    artificial = point_mass_search.ARTIFICIAL_BOUNDS if c.kind == "point_mass" else aircraft_search.ARTIFICIAL_BOUNDS
    record.update(fields)
    record.update(
        search=search.summary(rows, setup.search, hops_improved),
        active_bounds=list(final.active_bounds),
        artificial_bounds_active=[b for b in final.active_bounds if b in artificial],
        flown_through=_flown_through(frame),
        objective=final.objective,
    )
    record["on_artificial_bound"] = bool(record["artificial_bounds_active"])
    record = {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in record.items()}
    record, job_times = split_timings(record)
    record["length_scale_m"] = setup.scales.length_m
    record["undershoot_m"] = record["undershoot"] * setup.scales.length_m
    if record["on_artificial_bound"]:
        logger.warning("%s: the optimum sits on artificial bounds %s", c.name, record["artificial_bounds_active"])
    logger.info(
        "%s: undershoot %.6f l, dive %.4f l, V0 %.4f, status %s; best found by %d of %d starts, %d hops (%d improved)",
        c.name,
        record["undershoot"],
        record["dive_altitude"] or float("nan"),
        record["start_speed"],
        record["status"],
        record["search"]["best_found_by"],
        record["search"]["starts"],
        record["search"]["hops"],
        hops_improved,
    )
    extra: dict[str, Any] = {"record": record, "units": UNITS}
    if c.kind == "point_mass":
        extra["start_speed_family"] = family
    slice_ = {"trajectories": cfg, "case": case}
    write_parquet(frame, output, artifact="trajectories/case", config_slice=slice_, extra=extra)
    write_parquet(
        pd.DataFrame(rows),
        table,
        artifact="trajectories/search",
        config_slice=slice_,
        extra={"search": record["search"], "dimensions": list(setup.adapter.dimensions), "case": c.name},
    )
    write_timings(timings, c.name, {"rows": times, "case_wall_time_s": time.perf_counter() - started}, logger)
    return record


def _batch_times(paths: Sequence[str]) -> list[dict[str, Any]]:
    """The per-solve times of the batches' timing files (for the case's own timing file)."""
    import json
    from pathlib import Path

    out: list[dict[str, Any]] = []
    for p in paths:
        if Path(p).exists():
            out += json.loads(Path(p).read_text()).get("rows", [])
    return out


def _flown_through(frame: pd.DataFrame) -> bool:
    """Whether the climb passes the perch (x > 0, the perch at the origin, approached from x < 0) and
    comes back: a perch flown through, flagged in the record."""
    x = frame.loc[frame["phase"] == "climb", "x"].to_numpy(dtype=float)
    return bool(x.size and np.max(x[:-1]) > 1e-3)
