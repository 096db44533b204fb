"""The Chapter 3 perching study: cases from the config, one optimisation per case, artifacts.

A *case* (:class:`Case`) is one optimisation: a point mass, or the conventional or morphing
aircraft, with its α_max, T_max/W, final speed and c.g. The study's cases come from the
``trajectories`` config section (:func:`cases`): sweeps about a baseline, as in the
dissertation's figures (spec §3.3, §3.5):

* point mass: α_max at the baseline T/W, T/W at the baseline α_max, and the final speed;
* conventional and morphing aircraft: c.g. {stable, neutral, unstable} at the baseline T/W,
  and T/W at the neutral c.g.

:func:`run_case` solves one case (rule ``trajectory``) and writes its time histories — dive
then climb, the perch at the origin, nondimensional and SI columns — with the solver record in
the metadata; :func:`summary_row` is that case's row of ``results/trajectories/summary.parquet``.
A failed or infeasible case is written with its status; it never stops the workflow.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np
import pandas as pd

from perchpipe import aircraft as ac_mod
from perchpipe import optimize, optimize_aircraft, stall
from perchpipe.aerotable import AeroDatabase
from perchpipe.dynamics import AircraftModel, place_body_cg
from perchpipe.io import configure_job_log, read_parquet, write_parquet
from perchpipe.perching import Scales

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
    for c in out.values():
        validate_case(c, cfg)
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
    if c.kind == "point_mass" and not lo <= cfg["point_mass"]["start_speed"] <= hi:
        problems.append(f"point_mass.start_speed {cfg['point_mass']['start_speed']} is outside V0_bounds {cfg['V0_bounds']}")
    if c.kind != "point_mass" and c.cg not in cfg["aircraft"]["cg_static_margin"]:
        problems.append(f"cg {c.cg!r} has no entry in aircraft.cg_static_margin")
    if problems:
        raise ValueError(f"trajectory case {c.name}: " + "; ".join(problems))


def stall_model(cfg: Mapping[str, Any]) -> stall.StallModel:
    s = cfg["stall"]
    return stall.StallModel(flat_plate=s["flat_plate"], p0_form=s["p0_form"], tau1_chords=float(s["tau1_chords"]),
                            tau2_chords=float(s["tau2_chords"]))


def model_for_cg(aircraft: ac_mod.Aircraft, database: AeroDatabase, static_margin: float) -> AircraftModel:
    """The loads model with the c.g. ``static_margin`` c̄ ahead of the neutral point (negative: aft)."""
    a = replace(aircraft, mass=replace(aircraft.mass, static_margin=float(static_margin)))
    model = AircraftModel.build(a, database)
    return replace(model, body_cg_x_m=place_body_cg(model))


def _frame_point_mass(dive: optimize.TrajectoryResult | None, climb: optimize.TrajectoryResult, sc: Scales) -> pd.DataFrame:
    parts = []
    t0 = 0.0
    for phase, r in (("dive", dive), ("climb", climb)):
        if r is None:
            continue
        st = r.states.copy()
        if phase == "dive":  # the dive ends where the climb starts
            st[:, 2:] += climb.states[0, 2:] - st[-1, 2:]
        parts.append(pd.DataFrame({
            "phase": phase, "t": t0 + r.t, "V": st[:, 0], "gamma_rad": st[:, 1], "x": st[:, 2], "h": st[:, 3],
            "alpha_rad": r.controls[:, 0], "theta_rad": r.controls[:, 0] + st[:, 1], "thrust_to_weight": r.controls[:, 1]}))
        t0 += r.t_final
    return _with_si(pd.concat(parts, ignore_index=True), sc)


def _with_si(frame: pd.DataFrame, sc: Scales) -> pd.DataFrame:
    frame["t_s"] = frame["t"] * sc.time_s
    frame["V_mps"] = frame["V"] * sc.speed_mps
    frame["x_m"] = frame["x"] * sc.length_m
    frame["h_m"] = frame["h"] * sc.length_m
    return frame


UNITS = {"t": "sqrt(l/g)", "V": "sqrt(g l)", "x": "l", "h": "l", "q": "rad per sqrt(l/g)",
         "thrust_to_weight": "T/W", "p_body": "-", "p_wing": "-", "p_tail": "-", "dCM_up": "-", "dCM_down": "-"}


def _frame_aircraft(res: optimize_aircraft.PerchResult, sc: Scales, authority: Mapping[str, np.ndarray]) -> pd.DataFrame:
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
            else:
                cols[name] = float(getattr(res.cruise.controls, name))
        for key in ("dCM_up", "dCM_down", "CM"):
            cols[key] = authority[phase][key]
        parts.append(pd.DataFrame(cols))
        t0 += r.t_final
    return _with_si(pd.concat(parts, ignore_index=True), sc)


def elevator_authority(model: AircraftModel, problem: optimize_aircraft.AircraftProblem, interpolants: Mapping[str, Any],
                       r: optimize_aircraft.AircraftTrajectory) -> dict[str, np.ndarray]:
    """ΔC_M available from full up and full down elevator along a trajectory (Fig. 3.23): the
    pitching moment at each sample with δe at its limits minus the moment with the trajectory's
    own δe, every other state and control unchanged."""
    import casadi as ca

    from perchpipe.perching import symbolic_rhs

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


def run_case(*, case: Mapping[str, Any], cfg: Mapping[str, Any], aircraft: Mapping[str, Any], wingbody: str, tail: str,
             trim_sweep: str, output: str, log: str | None = None) -> dict[str, Any]:
    """Entry point of rule ``trajectory``: solve one case, write its time histories."""
    configure_job_log(log)
    logger = logging.getLogger(__name__)
    c = Case(**case)
    validate_case(c, cfg)
    ac = ac_mod.aircraft_from_mapping(aircraft)
    db = AeroDatabase.from_parquet(wingbody, tail)
    sweep = pd.read_parquet(trim_sweep)
    cruise_alpha = np.radians(float(read_parquet(trim_sweep)[1]["extra"]["optimum"]["0"]["alpha_min_power_deg"]))
    sm = stall_model(cfg)
    record: dict[str, Any] = {**asdict(c), "cruise_alpha_deg": float(np.degrees(cruise_alpha))}
    if c.kind == "point_mass":
        model = AircraftModel.build(ac, db)
        sc = Scales.of(model)
        ok = sweep[(sweep["status"] == "trimmed") & (sweep["flaperon_deg"] == 0.0)]
        aero = optimize.fit_point_mass_aero(np.radians(ok["alpha_deg"]), ok["CL"], ok["CD"], sm)
        problem = optimize.ClimbProblem(V0=float(cfg["point_mass"]["start_speed"]), Vf=c.final_speed,
                                        alpha_max_rad=float(np.radians(c.alpha_max_deg)), thrust_max=c.thrust_to_weight,
                                        aero=aero)
        n = cfg["n_intervals"]
        logger.info("point-mass climb: %s", c.name)
        climb = optimize.climb_collocation(problem, n_intervals=int(n["point_mass"]), n_starts=3,
                                           control_smoothing=float(cfg["control_smoothing"]))
        resim = optimize.resimulate(problem, climb)
        dive = optimize.dive_collocation(problem, cruise_alpha, n_intervals=int(n["dive"])) if climb.success else None
        frame = _frame_point_mass(dive, climb, sc)
        record.update(
            status=climb.status, success=bool(climb.success), undershoot=climb.undershoot, start_speed=problem.V0,
            climb_time=climb.t_final, iterations=climb.iterations, wall_time_s=climb.wall_time_s,
            constraint_violation=climb.constraint_violation, resimulation_defect=resim.defect_max,
            dive_status=dive.status if dive else "not_attempted", dive_success=bool(dive and dive.success),
            dive_altitude=dive.undershoot if dive else float("nan"), dive_time=dive.t_final if dive else float("nan"),
            dive_wall_time_s=dive.wall_time_s if dive else 0.0,
            point_mass_aero={k: v for k, v in asdict(aero).items() if k != "stall_model"})
    else:
        model = model_for_cg(ac, db, float(cfg["aircraft"]["cg_static_margin"][c.cg]))
        sc = Scales.of(model)
        problem = optimize_aircraft.AircraftProblem.from_aircraft(
            model, c.kind, c.thrust_to_weight, Vf=c.final_speed, V0_bounds=tuple(cfg["V0_bounds"]),
            alpha_max_rad=float(np.radians(c.alpha_max_deg)), stall_model=sm)
        ip = optimize_aircraft.interpolants_for(db, problem)
        cruise = optimize_aircraft.cruise_trim(model, problem, cruise_alpha)
        n = cfg["n_intervals"]
        logger.info("%s: cruise V=%.4f T/W=%.4f trimmed=%s", c.name, cruise.V, cruise.thrust_to_weight, cruise.converged)
        guess = None
        if c.kind == "morphing":
            # the morphing NLP from a cold guess stalls in IPOPT's restoration; the conventional
            # optimum of the same aircraft (coarse mesh) is a guess of the right topology
            conv = replace(problem, configuration="conventional",
                           fixed=replace(problem.fixed, elevator_rad=float(np.radians(ac.nominal["elevator_deg"]))))
            conv_cruise = optimize_aircraft.cruise_trim(model, conv, cruise_alpha)
            first = optimize_aircraft.climb(model, conv, optimize_aircraft.interpolants_for(db, conv), conv_cruise,
                                            n_intervals=max(10, int(n["climb"]) // 2),
                                            control_smoothing=float(cfg["control_smoothing"]))
            logger.info("%s: conventional warm start %s (%.1f s)", c.name, first.status, first.wall_time_s)
            guess = optimize_aircraft.guess_from(first, problem, cruise)
        res = optimize_aircraft.perch(model, problem, ip, cruise, n_dive=int(n["dive"]), n_climb=int(n["climb"]),
                                      control_smoothing=float(cfg["control_smoothing"]), guess=guess)
        resim = optimize_aircraft.resimulate(model, problem, res.climb, ip)
        authority = {ph: elevator_authority(model, problem, ip, r) for ph, r in (("dive", res.dive), ("climb", res.climb))
                     if r.status != "not_attempted"}
        frame = _frame_aircraft(res, sc, authority)
        record.update(
            status=res.climb.status, success=bool(res.climb.success), undershoot=res.undershoot,
            start_speed=float(res.climb.states[0, 0]), climb_time=res.climb.t_final, iterations=res.climb.iterations,
            wall_time_s=res.climb.wall_time_s, constraint_violation=res.climb.constraint_violation,
            resimulation_defect=resim.defect_max, dive_status=res.dive.status, dive_success=bool(res.dive.success),
            dive_altitude=res.dive_altitude, dive_time=res.dive.t_final, dive_wall_time_s=res.dive.wall_time_s,
            cruise_speed=cruise.V, cruise_thrust_to_weight=cruise.thrust_to_weight, cruise_trimmed=cruise.converged,
            static_margin=float(cfg["aircraft"]["cg_static_margin"][c.cg]), body_cg_x_m=model.body_cg_x_m)
    # JSON has no NaN: a number that does not exist (e.g. the altitude of a dive not attempted) is null
    record = {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in record.items()}
    record["length_scale_m"] = sc.length_m
    record["undershoot_m"] = None if record["undershoot"] is None else record["undershoot"] * sc.length_m
    if not record["success"]:
        logger.warning("%s: climb not solved: %s", c.name, record["status"])
    logger.info("%s: undershoot %s l, status %s, dive %s, %.1f s", c.name, record["undershoot"], record["status"],
                record["dive_status"], record["wall_time_s"])
    write_parquet(frame, output, artifact="trajectories/case", config_slice={"trajectories": cfg, "case": case},
                  extra={"record": record, "units": UNITS})
    return record


SUMMARY_COLUMNS = ("name", "kind", "group", "cg", "thrust_to_weight", "alpha_max_deg", "final_speed", "undershoot",
                   "undershoot_m", "dive_altitude", "start_speed", "climb_time", "dive_time", "status", "success",
                   "dive_status", "dive_success", "iterations", "wall_time_s", "dive_wall_time_s",
                   "constraint_violation", "resimulation_defect")


def summary(*, inputs: list[str], cfg: Mapping[str, Any], output: str) -> pd.DataFrame:
    """Entry point of rule ``trajectory_summary``: one row per case (undershoot and dive altitude
    in l, times in √(l/g), status and solver record)."""
    rows = [read_parquet(p)[1]["extra"]["record"] for p in inputs]
    frame = pd.DataFrame([{k: r.get(k) for k in SUMMARY_COLUMNS} for r in rows])
    write_parquet(frame, output, artifact="trajectories/summary", config_slice={"trajectories": cfg},
                  extra={"units": {"undershoot": "l", "dive_altitude": "l", "start_speed": "sqrt(g l)",
                                   "climb_time": "sqrt(l/g)", "dive_time": "sqrt(l/g)", "undershoot_m": "m"}})
    return frame
