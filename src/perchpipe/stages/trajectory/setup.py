"""What one trajectory case is solved on, built once per job from its inputs: the model, the problem,
the search adapter (:mod:`perchpipe.ocp.point_mass_search`, :mod:`perchpipe.ocp.aircraft_search`),
and the encoding of a solve for the batch artifacts the gather job reads."""

from __future__ import annotations

import logging
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd

from perchpipe.aero.database import AeroDatabase
from perchpipe.aircraft import airframe as ac_mod
from perchpipe.aircraft.loads import AircraftModel, place_body_cg
from perchpipe.flight.perching import Scales
from perchpipe.flight.point_mass import fit_point_mass_aero
from perchpipe.ocp import aircraft_search, point_mass_search, search
from perchpipe.ocp.aircraft import AircraftProblem, CruiseState, cruise_trim, interpolants_for
from perchpipe.ocp.point_mass import ClimbProblem
from perchpipe.ocp.settings import SolverSettings, TranscriptionSettings
from perchpipe.stages.trajectory.cases import Case
from perchpipe.stages.trajectory.settings import TrajectorySettings


def model_for_cg(aircraft: ac_mod.Aircraft, database: AeroDatabase, static_margin: float) -> AircraftModel:
    """The loads model with the c.g. ``static_margin`` c̄ ahead of the neutral point (negative: aft)."""
    a = replace(aircraft, mass=replace(aircraft.mass, static_margin=float(static_margin)))
    model = AircraftModel.build(a, database)
    return replace(model, body_cg_x_m=place_body_cg(model))


def aircraft_transcription(settings: TrajectorySettings, stage: str = "fine") -> TranscriptionSettings:
    """The aircraft phases' transcription on the fine (``n_intervals``) or coarse mesh."""
    n = settings.n_intervals if stage == "fine" else settings.coarse_intervals
    return TranscriptionSettings(
        n_climb=n.climb,
        n_dive=n.dive,
        dive_grading=settings.dive_grading,
        control_smoothing=settings.control_smoothing,
        mixing=settings.mixing_transcription,
    )


@dataclass(frozen=True, eq=False)
class CaseSetup:
    """One case's problem and its search adapter. Point mass: ``problem`` a
    :class:`~perchpipe.ocp.point_mass.ClimbProblem` (its V0 a placeholder: V0 is free), ``aero`` its
    polar; aircraft: ``problem`` an :class:`~perchpipe.ocp.aircraft.AircraftProblem`, with ``model``,
    ``interpolants`` and ``cruise``."""

    case: Case
    kind: str
    problem: Any
    adapter: Any
    scales: Scales
    search: search.SearchSettings
    cruise_alpha_rad: float
    model: AircraftModel | None = None
    interpolants: dict[str, Any] | None = None
    cruise: CruiseState | None = None
    perch_settings: point_mass_search.PerchSettings | None = None
    static_margin: float | None = None
    database: AeroDatabase | None = None

    def encode(self, s: search.Solve | None) -> dict[str, Any] | None:
        """A solve as JSON-ready data for a batch artifact (no wall time)."""
        if s is None:
            return None
        if self.kind == "point_mass":
            sol = {
                k: None
                if s.solution[k] is None
                else [np.asarray(a).tolist() for a in s.solution[k][:3]] + [float(s.solution[k][3])]
                for k in ("climb", "dive")
            }
            sol.update(V0=float(s.solution["V0"]), violation=float(s.solution["violation"]))
            sol.update({k: s.solution[k] for k in ("climb_intervals", "climb_defect") if k in s.solution})
        else:
            sol = aircraft_search.encode(s.solution)
        fields = {k: getattr(s, k) for k in ("success", "status", "undershoot", "dive_altitude", "objective")}
        fields.update(start_speed=s.start_speed, climb_time=s.climb_time, iterations=s.iterations)
        return {**fields, "active_bounds": list(s.active_bounds), "solution": sol}

    def decode(self, d: dict[str, Any] | None) -> search.Solve | None:
        """The solve of :meth:`encode`."""
        if d is None:
            return None
        raw = d["solution"]
        if self.kind == "point_mass":
            sol = {
                k: None if raw[k] is None else tuple(np.array(a) for a in raw[k][:3]) + (float(raw[k][3]),)
                for k in ("climb", "dive")
            }
            sol.update(V0=raw["V0"], violation=raw["violation"])
            sol.update({k: raw[k] for k in ("climb_intervals", "climb_defect") if k in raw})
        else:
            sol = aircraft_search.decode(raw, self.problem, self.cruise)
        return search.Solve(
            success=bool(d["success"]),
            status=d["status"],
            undershoot=float(d["undershoot"]),
            dive_altitude=float(d["dive_altitude"]),
            objective=float(d["objective"]),
            start_speed=float(d["start_speed"]),
            climb_time=float(d["climb_time"]),
            iterations=int(d["iterations"]),
            wall_time_s=0.0,
            solution=sol,
            active_bounds=tuple(d["active_bounds"]),
        )


def point_mass_aero(sweep: pd.DataFrame, settings: TrajectorySettings):
    """The point-mass polar fitted to the trimmed aircraft's (flaperon 0) with the case's stall model."""
    ok = sweep[(sweep["status"] == "trimmed") & (sweep["flaperon_deg"] == 0.0)]
    return fit_point_mass_aero(np.radians(ok["alpha_deg"]), ok["CL"], ok["CD"], settings.stall.model())


def case_setup(
    c: Case,
    settings: TrajectorySettings,
    aircraft: ac_mod.Aircraft,
    database: AeroDatabase,
    sweep: pd.DataFrame,
    cruise_alpha_rad: float,
    logger: logging.Logger,
) -> CaseSetup:
    """The problem and search adapter of case ``c`` (deterministic: every job of the case builds the same)."""
    search_settings = settings.search_settings(c.kind, c.name)
    if c.kind == "point_mass":
        aero = point_mass_aero(sweep, settings)
        problem = ClimbProblem(
            V0=float(settings.V0_bounds[1]),
            Vf=c.final_speed,
            alpha_max_rad=float(np.radians(c.alpha_max_deg)),
            thrust_max=c.thrust_to_weight,
            aero=aero,
            dive_start=settings.dive_start,
            dive_max_time=settings.dive_max_time,
        )
        cap = settings.search["point_mass"].coarse_max_iter
        perch = point_mass_search.PerchSettings(
            climb_intervals=(settings.coarse_intervals.point_mass, settings.n_intervals.point_mass),
            dive_intervals=(settings.coarse_intervals.dive, settings.n_intervals.dive),
            control_smoothing=settings.point_mass_control_smoothing,
            dive_weight=settings.dive_weight,
            V0_bounds=settings.V0_bounds,
            max_iter=(cap, settings.joint_max_iter),
            defect_tolerance=settings.mesh_refinement.tolerance[0],
            max_climb_intervals=settings.mesh_refinement.max_intervals,
        )
        adapter = point_mass_search.PointMassSearch(problem, perch, joint=True, cruise_alpha_rad=cruise_alpha_rad)
        sc = Scales.of(AircraftModel.build(aircraft, database))
        return CaseSetup(c, c.kind, problem, adapter, sc, search_settings, cruise_alpha_rad, perch_settings=perch)
    static_margin = settings.aircraft.static_margin(c.cg)
    model = model_for_cg(aircraft, database, static_margin)
    problem = AircraftProblem.from_aircraft(
        model,
        c.kind,
        c.thrust_to_weight,
        within_database=settings.aircraft.actuators_within_database,
        Vf=c.final_speed,
        alpha_max_rad=float(np.radians(c.alpha_max_deg)),
        stall_model=settings.stall.model(),
        V0_bounds=settings.V0_bounds,
        dive_start=settings.dive_start,
        dive_max_time=settings.dive_max_time,
        dive_weight=settings.dive_weight,
    )
    ip = interpolants_for(database, problem)
    cruise = cruise_trim(model, problem, cruise_alpha_rad)
    logger.info("%s: cruise V=%.4f T/W=%.4f trimmed=%s", c.name, cruise.V, cruise.thrust_to_weight, cruise.converged)
    transcriptions = {stage: aircraft_transcription(settings, stage) for stage in ("coarse", "fine")}
    solvers = {
        "coarse": SolverSettings(ipopt_options={"ipopt.max_iter": settings.search["aircraft"].coarse_max_iter}),
        "fine": SolverSettings(ipopt_options={"ipopt.max_iter": settings.joint_max_iter}),
    }
    pilot = None
    if c.kind == "morphing":
        pilot = aircraft_search.conventional_pilot(
            model, problem, database, cruise_alpha_rad, transcriptions["coarse"], solvers["coarse"]
        )
    adapter = aircraft_search.AircraftSearch(model, problem, ip, cruise, transcriptions, solvers, pilot)
    return CaseSetup(
        c,
        c.kind,
        problem,
        adapter,
        Scales.of(model),
        search_settings,
        cruise_alpha_rad,
        model=model,
        interpolants=ip,
        cruise=cruise,
        static_margin=static_margin,
        database=database,
    )
