"""Entry point of rules ``trajectory`` and ``trajectory_round1`` (:func:`run_case`): one case solved,
its artifact written; the job's computer times kept out of it (:func:`split_timings`)."""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np
import pandas as pd

from perchpipe.aero import stall
from perchpipe.aero.database import AeroDatabase
from perchpipe.aircraft import airframe as ac_mod
from perchpipe.aircraft.loads import AircraftModel, place_body_cg
from perchpipe.flight.perching import Scales
from perchpipe.flight.point_mass import fit_point_mass_aero
from perchpipe.ocp import point_mass, point_mass_scan
from perchpipe.ocp.aircraft import AircraftProblem, cruise_trim, interpolants_for
from perchpipe.ocp.refinement import phase_defect
from perchpipe.ocp.resimulation import aircraft_system, local_defects, point_mass_system, resimulate
from perchpipe.ocp.settings import SolverSettings
from perchpipe.stages.aero import read_database
from perchpipe.stages.calibration import calibrated_aircraft
from perchpipe.stages.trajectory.cases import Case, validate_case
from perchpipe.stages.trajectory.frames import (
    UNITS,
    _frame_aircraft,
    _frame_point_mass,
    authority_both_fraction,
    climb_guess_from_frame,
)
from perchpipe.stages.trajectory.settings import StallSettings, TrajectorySettings
from perchpipe.stages.trajectory.solve import (
    AircraftSetup,
    aircraft_problem_settings,
    elevator_authority,
    point_mass_dive_settings,
    point_mass_problem,
    point_mass_settings,
    solve_aircraft_case,
    start_speed_family,
)
from perchpipe.tools.io import atomic_path, configure_job_log, read_parquet, write_parquet


def stall_model(s: StallSettings) -> stall.StallModel:
    """The separated-flow model of (3.10)–(3.15) from the ``stall`` settings."""
    return s.model()


def model_for_cg(aircraft: ac_mod.Aircraft, database: AeroDatabase, static_margin: float) -> AircraftModel:
    """The loads model with the c.g. ``static_margin`` c̄ ahead of the neutral point (negative: aft)."""
    a = replace(aircraft, mass=replace(aircraft.mass, static_margin=float(static_margin)))
    model = AircraftModel.build(a, database)
    return replace(model, body_cg_x_m=place_body_cg(model))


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


def _point_mass_case(
    c: Case,
    settings: TrajectorySettings,
    ac: ac_mod.Aircraft,
    db: AeroDatabase,
    sweep: pd.DataFrame,
    cruise_alpha: float,
    sm: stall.StallModel,
    warm_starts: Sequence[str],
    logger: logging.Logger,
) -> tuple[dict[str, Any], pd.DataFrame, Scales, list[dict[str, Any]]]:
    """A point-mass case: the climb over the start-speed scan from its nested cases' optima, then
    the dive onto it; returns its record fields, its frame, its scales and Fig. 3.8's family."""
    model = AircraftModel.build(ac, db)
    sc = Scales.of(model)
    ok = sweep[(sweep["status"] == "trimmed") & (sweep["flaperon_deg"] == 0.0)]
    aero = fit_point_mass_aero(np.radians(ok["alpha_deg"]), ok["CL"], ok["CD"], sm)
    n_pm = settings.n_intervals.point_mass
    warm = [
        g
        for g in (climb_guess_from_frame(read_parquet(p, expected="trajectories/case")[0], n_pm) for p in warm_starts)
        if g is not None
    ]
    V0s = list(settings.point_mass.start_speeds)
    scan = point_mass_scan.climb_best(
        point_mass_problem(c, aero, V0s[0]), V0s, *point_mass_settings(settings), warm_starts=warm
    )
    climb = scan.best
    logger.info(
        "point-mass climb %s: J = %.6f at V0 = %g (%s, %s), %.1f s, %d nested warm starts",
        c.name,
        climb.undershoot,
        climb.state("V")[0],
        climb.extra.get("winner"),
        climb.status,
        climb.wall_time_s,
        len(warm),
    )
    problem = point_mass_problem(c, aero, float(climb.state("V")[0]))
    resim = resimulate(point_mass_system(problem, climb))
    dive = (
        point_mass.dive_collocation(
            replace(problem, dive_start=settings.dive_start, dive_max_time=settings.dive_max_time),
            cruise_alpha,
            point_mass_dive_settings(settings),
            SolverSettings(),
        )
        if climb.success
        else None
    )
    frame = _frame_point_mass(dive, climb, sc)
    family = start_speed_family(problem, climb) if climb.success else []
    fields = dict(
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
        t_final_at_bound=bool(climb.t_final > 0.99 * point_mass.T_FINAL_MAX),
    )
    return fields, frame, sc, family


@dataclass(frozen=True)
class Round1Kept:
    """The second round found nothing better: round 1's record and artifact, and the starts tried."""

    record: dict[str, Any]
    frame: pd.DataFrame
    meta: dict[str, Any]
    starts: list[str]


def _aircraft_case(
    c: Case,
    settings: TrajectorySettings,
    ac: ac_mod.Aircraft,
    db: AeroDatabase,
    cruise_alpha: float,
    sm: stall.StallModel,
    warm_starts: Sequence[str],
    previous: str | None,
    logger: logging.Logger,
) -> tuple[dict[str, Any], pd.DataFrame, Scales] | Round1Kept:
    """An aircraft case: its model at the case's c.g., the cruise trim, the perch from the best
    start (:func:`~perchpipe.stages.trajectory.solve.solve_aircraft_case`), then its re-simulation,
    elevator authority and per-interval defects; returns its record fields, frame and scales, or
    :class:`Round1Kept` when the second round keeps round 1's optimum."""
    static_margin = settings.aircraft.static_margin(c.cg)
    model = model_for_cg(ac, db, static_margin)
    sc = Scales.of(model)
    problem = AircraftProblem.from_aircraft(
        model,
        c.kind,
        c.thrust_to_weight,
        within_database=settings.aircraft.actuators_within_database,
        Vf=c.final_speed,
        alpha_max_rad=float(np.radians(c.alpha_max_deg)),
        stall_model=sm,
        **aircraft_problem_settings(settings),
    )
    ip = interpolants_for(db, problem)
    cruise = cruise_trim(model, problem, cruise_alpha)
    logger.info("%s: cruise V=%.4f T/W=%.4f trimmed=%s", c.name, cruise.V, cruise.thrust_to_weight, cruise.converged)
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
    setup = AircraftSetup(model, problem, ip, cruise, db, cruise_alpha)
    res, start = solve_aircraft_case(c, settings, setup, starts, logger, incumbent=incumbent)
    if res is None:  # the second round found nothing better: round 1's optimum, as it is
        return Round1Kept(incumbent, prev_frame, prev_meta, starts)
    resim = resimulate(aircraft_system(model, problem, res.climb, ip))
    # the wing-body spline is the NLP's (one B-spline per case)
    ip_authority = {
        **ip,
        **interpolants_for(db, problem, free_elevator=True, components=("tail",)),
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
                worst[ph] = phase_defect(local_defects(aircraft_system(model, problem, r, ip)))
    local = {ph: w["flight"] for ph, w in worst.items()}
    local_mixing = {ph: w["mixing"] for ph, w in worst.items()}
    tolerance = settings.mesh_refinement.tolerance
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
    fields = dict(
        status=res.climb.status,
        success=bool(res.climb.success),
        undershoot=res.undershoot,
        start_speed=float(res.climb.state("V")[0]),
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
        dive_start_speed=float(res.dive.state("V")[0]),
        dive_start_thrust_to_weight=float(res.dive.control("thrust_to_weight")[0]),
        climb_only_undershoot=res.climb_only.cost if res.climb_only is not None else None,
        lexicographic=res.climb.extra.get("lexicographic"),
        weighted_dive_altitude=(res.climb.extra.get("lexicographic") or {}).get("weighted", {}).get("dive_altitude"),
        cruise_speed=cruise.V,
        cruise_thrust_to_weight=cruise.thrust_to_weight,
        cruise_trimmed=cruise.converged,
        static_margin=static_margin,
        body_cg_x_m=model.body_cg_x_m,
        warm_starts=list(warm_starts),
    )
    if incumbent is not None:
        fields.update(round2="improved", round2_starts=starts, round1_undershoot=incumbent["undershoot"])
    return fields, frame, sc


def _write_round1_kept(
    kept: Round1Kept,
    c: Case,
    cfg: Mapping[str, Any],
    case: Mapping[str, Any],
    output: str,
    timings: str | None,
    started: float,
    logger: logging.Logger,
) -> dict[str, Any]:
    """Round 1's optimum written again as the case's final artifact, as it is, its record marked."""
    incumbent, starts, prev_frame, prev_meta = kept.record, kept.starts, kept.frame, kept.meta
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
    calibration: str | None = None,
) -> dict[str, Any]:
    """Entry point of rules ``trajectory`` and ``trajectory_round1``: solve one case, write its
    time histories.

    Aircraft cases start from ``warm_starts`` (the inputs of
    :func:`~perchpipe.stages.trajectory.wiring.rule_inputs`) and, if none solved, from the
    sequential solution (:func:`~perchpipe.stages.trajectory.solve.best_start`); the best successful
    joint optimum is kept and ``record["start"]`` says which won. Given ``previous`` (the case's own
    round-1 artifact, the second round of a c.g. group), only the starts that round 1 did not
    already try run, and the round-1 optimum is written again, as it is, unless one beats it
    (``record["round2"]`` says which). The computer times go to the log and to ``timings``
    (:func:`write_timings`), not into the artifact or the returned record.

    ``calibration``: the calibration stage's parameters artifact; the aircraft is then
    :func:`perchpipe.stages.calibration.calibrated_aircraft` of ``aircraft`` (issue 18)."""
    started = time.perf_counter()
    configure_job_log(log)
    logger = logging.getLogger(__name__)
    c = Case(**case)
    validate_case(c, cfg)
    settings = TrajectorySettings.from_config(cfg)
    aircraft = calibrated_aircraft(aircraft, calibration)
    ac = ac_mod.aircraft_from_mapping(aircraft)
    db = read_database(wingbody, tail)
    sweep = pd.read_parquet(trim_sweep)
    cruise_alpha = np.radians(
        float(read_parquet(trim_sweep, expected="trim/sweep")[1]["extra"]["optimum"]["0"]["alpha_min_power_deg"])
    )
    sm = stall_model(settings.stall)
    record: dict[str, Any] = {**asdict(c), "cruise_alpha_deg": float(np.degrees(cruise_alpha))}
    family: list[dict[str, Any]] = []
    if c.kind == "point_mass":
        fields, frame, sc, family = _point_mass_case(c, settings, ac, db, sweep, cruise_alpha, sm, warm_starts, logger)
    else:
        solved = _aircraft_case(c, settings, ac, db, cruise_alpha, sm, warm_starts, previous, logger)
        if isinstance(solved, Round1Kept):
            return _write_round1_kept(solved, c, cfg, case, output, timings, started, logger)
        fields, frame, sc = solved
    record.update(fields)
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
