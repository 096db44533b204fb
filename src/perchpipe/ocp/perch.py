"""One perching manoeuvre of the aircraft, cruise to perch: sequential, joint, lexicographic, refined.

* :func:`perch` — the climb for minimum undershoot, then the dive onto its start (the
  dissertation's order), continued by :func:`perch_joint`;
* :func:`perch_joint` — dive and climb as one NLP, cost undershoot + dive_weight · dive altitude;
* :func:`lexicographic_dive` — the undershoot first, then the dive altitude (Section 3.4's priority);
* :func:`refine_perch` — the meshes refined until each interval meets the defect tolerance.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from perchpipe.aircraft.loads import AircraftModel
from perchpipe.ocp.aircraft import AircraftProblem, AircraftTrajectory, CruiseState, PerchResult
from perchpipe.ocp.aircraft_phases import (
    GAMMA,
    THETA,
    H,
    V,
    X,
    _within,
    casadi_rhs,
    climb,
    climb_segment,
    constrain_dive_start,
    dive,
    dive_segment,
    solve_segments,
)
from perchpipe.ocp.refinement import meets, phase_defect, refine_mesh
from perchpipe.ocp.resimulation import aircraft_system, local_defects
from perchpipe.ocp.settings import RefinementSettings, SolverSettings, TranscriptionSettings
from perchpipe.ocp.solver import WARM_START_IPOPT_OPTIONS, ipopt_options

FloatArray = NDArray[np.float64]
_log = logging.getLogger(__name__)
XH = [X, H]


def perch(
    model: AircraftModel,
    problem: AircraftProblem,
    interpolants: Mapping[str, Any],
    cruise: CruiseState,
    transcription: TranscriptionSettings,
    solver: SolverSettings,
    *,
    method: str = "joint",
    guess: Any | None = None,
) -> PerchResult:
    """One perching manoeuvre from cruise to the perch (Section 3.4).

    ``method="sequential"`` is the dissertation's order: the climb for minimum undershoot (from
    ``guess``, a :data:`perchpipe.ocp.aircraft_phases.Guess`, if given), then the dive from cruise
    onto its start. The climb's optimal start is often not a state any dive from cruise reaches.
    ``method="joint"`` (default) continues from there: the soft stage of the dive and the climb
    are the guess for :func:`perch_joint`; if that fails, the sequential exact dive is returned.
    The climb-only optimum is kept in ``PerchResult.climb_only``. A failed climb skips the dive
    (status ``"not_attempted"``). The dive's iterations are capped by ``solver.dive_max_iter``.
    """
    if method not in ("joint", "sequential"):
        raise ValueError(f"method must be 'joint' or 'sequential', got {method!r}")
    c = climb(model, problem, interpolants, cruise, transcription, solver, guess=guess)
    _log.info(
        "%s climb alone: %s, undershoot %.4f, %d iterations, %.1f s",
        problem.configuration,
        c.status,
        c.cost,
        c.iterations,
        c.wall_time_s,
    )
    if not c.success:
        d = replace(
            c,
            phase="dive",
            success=False,
            status="not_attempted",
            cost=float("nan"),
            iterations=0,
            wall_time_s=0.0,
            t=c.t[:1] * 0,
            states=c.states[:1],
            controls=c.controls[:1],
        )
        return PerchResult(d, c, cruise, method="sequential", climb_only=c)
    # the dive is the secondary objective: its iterations are capped (a failed dive is recorded)
    dive_solver = replace(solver, ipopt_options={"ipopt.max_iter": solver.dive_max_iter, **solver.ipopt_options})
    joint_status = "not_attempted"
    if method == "joint":
        soft = dive(model, problem, interpolants, cruise, c, transcription, dive_solver, exact=False)
        _log.info(
            "%s soft dive: %s, %d iterations, %.1f s",
            problem.configuration,
            soft.status,
            soft.iterations,
            soft.wall_time_s,
        )
        joint_solver = replace(solver, ipopt_options={**solver.ipopt_options, **solver.joint_ipopt_options})
        j = perch_joint(model, problem, interpolants, cruise, PerchResult(soft, c, cruise), transcription, joint_solver)
        _log.info(
            "%s joint: %s, undershoot %.4f, dive altitude %.4f, %d iterations, %.1f s",
            problem.configuration,
            j.climb.status,
            j.undershoot,
            j.dive_altitude,
            j.climb.iterations,
            j.climb.wall_time_s,
        )
        if j.success:
            return replace(j, climb_only=c)
        joint_status = j.climb.status
    d = dive(model, problem, interpolants, cruise, c, transcription, dive_solver)
    _log.info("%s exact dive: %s, %d iterations, %.1f s", problem.configuration, d.status, d.iterations, d.wall_time_s)
    return PerchResult(d, c, cruise, method="sequential", climb_only=c, joint_status=joint_status)


def perch_joint(
    model: AircraftModel,
    problem: AircraftProblem,
    interpolants: Mapping[str, Any],
    cruise: CruiseState,
    guess: PerchResult,
    transcription: TranscriptionSettings,
    solver: SolverSettings,
) -> PerchResult:
    """Dive and climb as one NLP (:class:`JointNLP`), built and solved once from ``guess``."""
    return JointNLP(model, problem, interpolants, cruise, transcription, solver).solve(guess)


class JointNLP:
    """Dive and climb as one NLP (Section 3.4: "solve both phases jointly"), from the dive's
    start to the perch, the phases joined at the lowest point (γ = 0, every state continuous);
    built once, solved from many guesses (the global search).

    Cost: undershoot + ``problem.dive_weight`` · dive altitude, the dissertation's priority of
    the undershoot over the distance to start as a weighted sum; with ``problem.undershoot_cap``
    the dive altitude alone, subject to undershoot ≤ cap (:func:`lexicographic_dive`). The climb's
    start needs no settled-pull-up condition and no V0 guess: it is whatever state the dive
    delivers, so the junction is feasible by construction and the flat valley in V0 is closed by
    the dive's cost. The altitude stays above the junction in both phases. Both returned phases
    put the perch at (0, 0); ``climb.cost`` is the undershoot, ``dive.cost`` the dive's altitude.
    """

    def __init__(
        self,
        model: AircraftModel,
        problem: AircraftProblem,
        interpolants: Mapping[str, Any],
        cruise: CruiseState,
        transcription: TranscriptionSettings,
        solver: SolverSettings,
    ):
        import casadi as ca

        start = time.perf_counter()
        self.problem, self.cruise = problem, cruise
        rhs = casadi_rhs(model, problem, interpolants)
        self.opti = opti = ca.Opti()
        self.dv = dv = dive_segment(opti, rhs, model, problem, cruise, transcription)
        self.cl = cl = climb_segment(opti, rhs, model, problem, transcription)
        constrain_dive_start(opti, dv, cruise, problem)
        opti.subject_to(dv.Z[:, -1] == cl.Z[:, 0])
        opti.subject_to(cl.Z[GAMMA, 0] == 0.0)
        opti.subject_to(cl.Z[X, 0] == 0.0)
        opti.subject_to(cl.Z[H, 0] == 0.0)
        opti.subject_to(_within(opti, cl.Z[V, 0], problem.V0_bounds))
        opti.subject_to(cl.Z[V, -1] == problem.Vf)
        opti.subject_to(_within(opti, cl.Z[THETA, -1], problem.final_pitch_rad))
        for h in (cl.Z[H, 1:], cl.Zm[H, :], dv.Z[H, :-1], dv.Zm[H, :]):
            opti.subject_to(h >= 0.0)
        self.undershoot, self.drop = cl.Z[H, -1], dv.Z[H, 0]
        if problem.undershoot_cap is None:
            opti.minimize(self.undershoot + problem.dive_weight * self.drop + cl.penalty + dv.penalty)
        else:
            opti.subject_to(self.undershoot <= problem.undershoot_cap)
            opti.minimize(self.drop + cl.penalty + dv.penalty)
        opti.solver("ipopt", ipopt_options("aircraft", solver.ipopt_options))
        self.build_time_s = time.perf_counter() - start

    def solve(self, guess: PerchResult) -> PerchResult:
        """One IPOPT run from ``guess`` (any :class:`PerchResult`: a sequential solution, an optimum
        on another mesh, a designed start)."""
        start = time.perf_counter()
        origin = guess.climb.states[0, XH]  # the guess in the frame of its lowest point
        for seg, r in ((self.dv, guess.dive), (self.cl, guess.climb)):
            states = r.states.copy()
            states[:, XH] -= origin
            seg.set_initial(self.opti, r.t / r.t_final, states, r.controls, r.t_final)
        d, c = solve_segments(self.opti, [self.dv, self.cl], ["dive", "climb"], [self.drop, self.undershoot])
        perch_xy = c.states[-1, XH].copy()
        wall = time.perf_counter() - start
        out = []
        for r in (d, c):
            states = r.states.copy()
            states[:, XH] -= perch_xy
            extra = {
                **r.extra,
                "method": "joint",
                "build_time_s": self.build_time_s,
                "dive_weight": self.problem.dive_weight,
                "undershoot_cap": self.problem.undershoot_cap,
            }
            out.append(replace(r, states=states, wall_time_s=wall, extra=extra))
        return PerchResult(out[0], out[1], self.cruise, method="joint")


def node_mesh(r: AircraftTrajectory) -> FloatArray:
    """A phase's mesh nodes normalised to [0, 1] (its samples alternate node, midpoint)."""
    return r.t[0::2] / r.t_final


def _defects(model, problem, r, interpolants) -> FloatArray:
    return local_defects(aircraft_system(model, problem, r, interpolants))


def _mesh_entry(n_pass: int, r: PerchResult, dive_defects: FloatArray, climb_defects: FloatArray) -> dict[str, Any]:
    """One mesh of the refinement record: its intervals, optimum and per-interval defects."""
    return {
        "pass": n_pass,
        "n_dive": int(dive_defects.shape[0]),
        "n_climb": int(climb_defects.shape[0]),
        "undershoot": r.undershoot,
        "dive_altitude": r.dive_altitude,
        "status": r.climb.status,
        "iterations": r.climb.iterations,
        "dive_defect": phase_defect(dive_defects),
        "climb_defect": phase_defect(climb_defects),
    }


def lexicographic_dive(
    model: AircraftModel,
    problem: AircraftProblem,
    interpolants: Mapping[str, Any],
    cruise: CruiseState,
    result: PerchResult,
    transcription: TranscriptionSettings,
    solver: SolverSettings,
    *,
    tolerance: float = 1e-3,
) -> tuple[PerchResult, dict[str, Any]]:
    """The dissertation's priority exactly (the undershoot first, then the distance from
    cruise): from the joint optimum ``result``, the least dive altitude with the undershoot held
    within ``tolerance`` (l) of its optimum, on ``result``'s meshes, started where it is
    (:data:`perchpipe.ocp.solver.WARM_START_IPOPT_OPTIONS`): the limit dive_weight → 0.

    Returns the better of the two (the second stage only if it solved and lowered the dive)
    and a record: the cap, both dive altitudes and undershoots, IPOPT's status and iterations."""
    cap = result.undershoot + tolerance
    warm = replace(solver, ipopt_options={**WARM_START_IPOPT_OPTIONS, **solver.ipopt_options})
    meshes = transcription.with_meshes(node_mesh(result.dive), node_mesh(result.climb))
    second = perch_joint(model, replace(problem, undershoot_cap=cap), interpolants, cruise, result, meshes, warm)
    used = bool(second.success and second.dive_altitude < result.dive_altitude - 1e-6)
    record = {
        "tolerance": tolerance,
        "undershoot_cap": cap,
        "status": second.climb.status,
        "iterations": second.climb.iterations,
        "wall_time_s": second.climb.wall_time_s,
        "weighted": {"undershoot": result.undershoot, "dive_altitude": result.dive_altitude},
        "lexicographic": {"undershoot": second.undershoot, "dive_altitude": second.dive_altitude},
        "used": used,
    }
    _log.info(
        "%s lexicographic dive: %s, dive altitude %.4f -> %.4f (undershoot %.4f -> %.4f), %d iterations, %.1f s",
        problem.configuration,
        second.climb.status,
        result.dive_altitude,
        second.dive_altitude,
        result.undershoot,
        second.undershoot,
        second.climb.iterations,
        second.climb.wall_time_s,
    )
    if not used:
        return result, record
    keep: dict[str, Any] = {}
    refinement = result.climb.extra.get("mesh_refinement")
    if refinement is not None:
        # the final mesh's defects are the new optimum's: measure them, and judge the tolerance on them
        dd, dc = (_defects(model, problem, r, interpolants) for r in (second.dive, second.climb))
        entry = {**_mesh_entry(refinement["meshes"][-1]["pass"], second, dd, dc), "stage": "lexicographic"}
        tolerance_pair = tuple(refinement["tolerance"])
        met = all(meets(d, tolerance_pair) for d in (dd, dc))
        note = refinement["note"]
        if met != refinement["met"]:
            note += ("; " if note else "") + (
                f"the lexicographic optimum {'meets' if met else 'does not meet'} the tolerance on the final mesh"
            )
        keep["mesh_refinement"] = {**refinement, "met": met, "note": note, "meshes": [*refinement["meshes"], entry]}
    return replace(
        second,
        dive=replace(second.dive, extra={**second.dive.extra, **keep}),
        climb=replace(second.climb, extra={**second.climb.extra, **keep}),
        climb_only=result.climb_only,
        joint_status=result.joint_status,
    ), record


def refine_perch(
    model: AircraftModel,
    problem: AircraftProblem,
    interpolants: Mapping[str, Any],
    cruise: CruiseState,
    result: PerchResult,
    transcription: TranscriptionSettings,
    solver: SolverSettings,
    refinement: RefinementSettings,
) -> PerchResult:
    """Mesh refinement of a joint optimum on its per-interval defects.

    Each pass measures the per-interval defects of both phases, splits the intervals above the
    tolerance (:func:`perchpipe.ocp.refinement.refine_mesh`) and solves :func:`perch_joint` again
    on the finer meshes from the previous optimum (warm IPOPT start), up to
    ``refinement.max_passes`` times and ``max_intervals`` per phase. The result carries
    ``extra["mesh_refinement"]`` in both phases: one entry per mesh and whether the tolerance was
    met. A re-solve that fails, or lands in another local optimum (its cost above the previous
    one's by more than ``basin_tolerance``), ends the refinement; the last successful optimum is
    returned, its record saying so."""
    history: list[dict[str, Any]] = []
    best, met, note = result, False, ""
    tolerance, max_passes = refinement.tolerance, refinement.max_passes
    warm = replace(solver, ipopt_options={**WARM_START_IPOPT_OPTIONS, **solver.ipopt_options})

    def cost(r: PerchResult) -> float:
        return r.undershoot + problem.dive_weight * r.dive_altitude

    for n_pass in range(max_passes + 1):
        dd = _defects(model, problem, best.dive, interpolants)
        dc = _defects(model, problem, best.climb, interpolants)
        history.append(_mesh_entry(n_pass, best, dd, dc))
        meshes = [refine_mesh(node_mesh(r), d, tolerance) for r, d in ((best.dive, dd), (best.climb, dc))]
        if meshes[0] is None and meshes[1] is None:
            met = True
            break
        if n_pass == max_passes:
            note = f"tolerance not met after {max_passes} passes"
            break
        meshes = [m if m is not None else node_mesh(r) for m, r in zip(meshes, (best.dive, best.climb))]
        if max(m.size - 1 for m in meshes) > refinement.max_intervals:
            note = f"tolerance not met: the next mesh would exceed {refinement.max_intervals} intervals"
            break
        trial = perch_joint(model, problem, interpolants, cruise, best, transcription.with_meshes(*meshes), warm)
        _log.info(
            "%s mesh refinement pass %d: %d + %d intervals, %s, undershoot %.4f, %d iterations, %.1f s",
            problem.configuration,
            n_pass + 1,
            meshes[0].size - 1,
            meshes[1].size - 1,
            trial.climb.status,
            trial.undershoot,
            trial.climb.iterations,
            trial.climb.wall_time_s,
        )
        if not trial.success:
            note = f"refinement pass {n_pass + 1} failed ({trial.climb.status}); the previous mesh's optimum is kept"
            break
        if cost(trial) > cost(best) + refinement.basin_tolerance:
            # a finer mesh only moves an optimum slightly; a jump up is another basin of this
            # non-convex NLP, and the coarser optimum is the better answer
            note = (
                f"refinement pass {n_pass + 1} fell into another optimum (cost {cost(trial):.4f} against "
                f"{cost(best):.4f}); the previous mesh's optimum is kept"
            )
            break
        best = trial
    record = {"tolerance": list(tolerance), "met": met, "note": note, "meshes": history}
    return replace(
        best,
        dive=replace(best.dive, extra={**best.dive.extra, "mesh_refinement": record}),
        climb=replace(best.climb, extra={**best.climb.extra, "mesh_refinement": record}),
        climb_only=result.climb_only,
        joint_status=result.joint_status,
    )
