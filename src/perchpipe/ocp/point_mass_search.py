"""The point-mass perch for the global search (:mod:`perchpipe.ocp.search`): one NLP of the dive and
the climb, its starts from a design of control shapes, and its basin hops.

:class:`PerchNLP` is the climb alone from a fixed V0 (``joint=False``, the subproblem an independent
solver checks), or the dive from level trim (or cruise) and the climb as one NLP with V0 free
(``joint=True``): cost = undershoot + dive_weight · dive altitude (docs/decisions.md, "The dive's
priority"). The phases meet at the lowest point (γ = 0); the point mass's dive and climb share
only V0 there. Starts (:class:`PointMassSearch`) fly a PCHIP α history of four nodes, a constant
thrust and a climb time from V0 with fixed-step RK4, so every guess is dynamically consistent.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import PchipInterpolator

from perchpipe.flight.point_mass import point_mass_rhs
from perchpipe.ocp import search
from perchpipe.ocp.point_mass import (
    ALPHA,
    GAMMA,
    T_FINAL_MAX,
    THRUST,
    ClimbProblem,
    H,
    TrajectoryResult,
    V,
    X,
    _hermite_simpson_control_fn,
    _phase,
    climb_constraints,
    dive_constraints,
    dive_guess_values,
    dive_start_of,
    speed_floor,
)
from perchpipe.ocp.refinement import double_until_resolved
from perchpipe.ocp.resimulation import local_defects, point_mass_system
from perchpipe.ocp.solver import ipopt_options, solve_opti
from perchpipe.ocp.transcription import graded_mesh

FloatArray = NDArray[np.float64]

#: the design coordinates of a point-mass start
DIMENSIONS = ("climb_time", "alpha_0", "alpha_1", "alpha_2", "alpha_3", "thrust", "start_speed", "dive_time")
#: range of the design's climb time (√(l/g)), log-uniform
CLIMB_TIME_RANGE = (0.5, 8.0)
#: range of the design's dive time (√(l/g)), log-uniform (clipped to the dive's bound)
DIVE_TIME_RANGE = (0.5, 8.0)
#: samples of a simulated guess
GUESS_SAMPLES = 201


@dataclass(frozen=True)
class PerchSettings:
    """The NLP's meshes and weights: climb and dive intervals (coarse, fine), the climb mesh's
    grading, ε, the dive weight, the start-speed bounds of the joint NLP, IPOPT's iteration caps,
    and the per-interval defect a fine optimum must meet."""

    climb_intervals: tuple[int, int] = (30, 60)
    dive_intervals: tuple[int, int] = (20, 40)
    climb_grading: float = 0.5
    control_smoothing: float = 1e-4
    dive_weight: float = 1e-2
    V0_bounds: tuple[float, float] = (0.3, 9.0)
    max_iter: tuple[int, int] = (300, 1000)
    #: per-interval RK defect (V, γ, x, h) a fine climb must meet; the climb mesh is doubled, up to
    #: ``max_climb_intervals``, until it does (:meth:`PointMassSearch.resolve`)
    defect_tolerance: float = 1e-2
    max_climb_intervals: int = 160


class PerchNLP:
    """The point-mass climb (from a fixed V0) or dive + climb (V0 free), built once, solved often
    (IPOPT ``overrides`` over the family's and the iteration cap ``max_iter``)."""

    def __init__(
        self,
        problem: ClimbProblem,
        n_climb: int,
        n_dive: int,
        settings: PerchSettings,
        *,
        joint: bool,
        cruise_alpha_rad: float,
        max_iter: int,
        overrides: dict[str, Any] | None = None,
    ):
        import casadi as ca

        self.problem, self.joint, self.settings = problem, joint, settings
        self.cruise_alpha_rad = float(cruise_alpha_rad)
        opti = ca.Opti()
        self.climb = cl = _phase(opti, problem, graded_mesh(n_climb, settings.climb_grading))
        eps = settings.control_smoothing
        self.V0 = opti.variable() if joint else problem.V0
        self.climb_penalty = climb_constraints(opti, cl, problem, self.V0, problem.Vf, eps)
        cost = cl.Z[H, -1] + self.climb_penalty
        self.dive = None
        if joint:
            lo, hi = settings.V0_bounds
            opti.subject_to(opti.bounded(max(lo, problem.Vf + 1e-3), self.V0, hi))
            self.dive = dv = _phase(opti, problem, np.linspace(0.0, 1.0, n_dive + 1), uniform_step=True)
            self.start = dive_start_of(problem)
            self.drop, pen, self.Vc, self.Tc = dive_constraints(
                opti, dv, problem, cruise_alpha_rad, self.V0, eps, start=self.start
            )
            opti.subject_to(dv.Z[H, :] >= dv.Z[H, -1])  # the junction is the lowest point
            cost = cost + settings.dive_weight * self.drop + pen
        opti.minimize(cost)
        opti.solver("ipopt", ipopt_options("point_mass_climb", {"ipopt.max_iter": max_iter, **(overrides or {})}))
        self.opti = opti

    def solve(self, guess: dict[str, Any]) -> search.Solve:
        """One IPOPT run from ``guess`` ({"climb": (τ, states, controls, t_f), "dive": ... or None, "V0"})."""
        self.climb.set_initial(*guess["climb"])
        if self.joint:
            self.opti.set_initial(self.V0, guess["V0"])
            if guess.get("dive") is not None:
                self.dive.set_initial(*guess["dive"])
            else:
                tf_g = guess.get("dive_time", 2.0)
                self.dive.set_initial_values(
                    *dive_guess_values(
                        self.problem, self.dive.tau, self.Vc, self.Tc, self.cruise_alpha_rad, guess["V0"], tf_g
                    ),
                    tf_g,
                )
        sol, rec = solve_opti(self.opti)
        climb = self.climb.solution(*self.climb.values(sol))
        dive = self.dive.solution(*self.dive.values(sol)) if self.joint else None
        undershoot = float(climb.states[-1, H])
        drop = float(abs(dive.states[-1, H])) if dive is not None else float("nan")
        objective = float(sol.value(self.opti.f))
        solution = {
            "climb": (climb.tau, climb.states, climb.controls, climb.t_final),
            "dive": None if dive is None else (dive.tau, dive.states, dive.controls, dive.t_final),
            "V0": float(climb.states[0, V]),
            "violation": rec.violation,
        }
        return search.Solve(
            success=rec.ok,
            status=rec.status,
            undershoot=undershoot,
            dive_altitude=drop,
            objective=objective,
            start_speed=float(climb.states[0, V]),
            climb_time=float(climb.t_final),
            iterations=rec.iterations,
            wall_time_s=rec.wall_time_s,
            solution=solution,
            active_bounds=active_bounds(self.problem, self.settings, solution, joint=self.joint),
        )


#: the bounds of the point-mass NLP that are neither physics nor the dissertation's
ARTIFICIAL_BOUNDS = (
    "t_final_max",
    "V0_min",
    "V0_max",
    "dive_time_max",
    "speed_floor",
    "speed_ceiling",
    "mesh_resolution",
)


def active_bounds(problem: ClimbProblem, settings: PerchSettings, solution: dict[str, Any], *, joint: bool) -> tuple:
    """Names of the bounds active at a solution (within 1e-4 relative): α_max, T_max and the final
    pitch are the dissertation's; the rest (:data:`ARTIFICIAL_BOUNDS`) are the NLP's own."""
    tau, states, controls, tf = solution["climb"]
    out = []
    tol = 1e-4
    if np.max(np.abs(controls[:, ALPHA])) >= problem.alpha_max_rad * (1 - tol):
        out.append("alpha_max")
    if problem.thrust_max > 0 and np.max(controls[:, THRUST]) >= problem.thrust_max * (1 - tol):
        out.append("thrust_max")
    theta_f = controls[-1, ALPHA] + states[-1, GAMMA]
    if min(abs(theta_f - b) for b in problem.final_pitch_rad) < tol:
        out.append("final_pitch")
    if tf >= T_FINAL_MAX * (1 - tol):
        out.append("t_final_max")
    if np.min(states[:-1, V]) <= speed_floor(problem) * (1 + tol):
        out.append("speed_floor")
    if joint:
        V0 = solution["V0"]
        lo, hi = settings.V0_bounds
        if V0 <= max(lo, problem.Vf + 1e-3) * (1 + tol):
            out.append("V0_min")
        if V0 >= hi * (1 - tol):
            out.append("V0_max")
        d_tau, d_states, d_controls, d_tf = solution["dive"]
        if d_tf >= problem.dive_max_time * (1 - tol):
            out.append("dive_time_max")
    return tuple(out)


def _rk4_climb(
    problem: ClimbProblem, V0: float, tf: float, alpha_of_tau: Any, thrust: Any, n: int = GUESS_SAMPLES
) -> tuple[FloatArray, FloatArray, FloatArray, float]:
    """A guess (τ, states, controls, t_f) flown from (V0, 0, 0, 0) under α(τ) and T(τ) by fixed-step
    RK4 (deterministic and cheap; V held above the speed floor), its speed then blended to end at V_f
    and its altitude kept ≥ 0, as the NLP's boundary conditions demand."""
    tau = np.linspace(0.0, 1.0, n)
    h = tf / (n - 1)
    vmin = max(speed_floor(problem), 0.05)
    X_ = np.zeros((n, 4))
    X_[0] = [V0, 0.0, 0.0, 0.0]

    def rhs(t: float, x: FloatArray) -> FloatArray:
        x = x.copy()
        x[V] = max(x[V], vmin)
        s = min(max(t / tf, 0.0), 1.0)
        return np.array(point_mass_rhs(x, (float(alpha_of_tau(s)), float(thrust(s))), problem.aero))

    for k in range(n - 1):
        t, x = k * h, X_[k]
        k1 = rhs(t, x)
        k2 = rhs(t + h / 2, x + h / 2 * k1)
        k3 = rhs(t + h / 2, x + h / 2 * k2)
        k4 = rhs(t + h, x + h * k3)
        X_[k + 1] = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        X_[k + 1, V] = max(X_[k + 1, V], vmin)
    X_[:, V] = np.clip(X_[:, V] + (problem.Vf - X_[-1, V]) * tau, vmin, None)
    X_[:, H] = np.maximum(X_[:, H], 0.0)
    controls = np.column_stack([alpha_of_tau(tau), thrust(tau)])
    return tau, X_, controls, tf


def _log_range(u: float, lo_hi: tuple[float, float]) -> float:
    lo, hi = lo_hi
    return float(lo * (hi / lo) ** u)


class PointMassSearch:
    """The point-mass perch as a :class:`perchpipe.ocp.search.Adapter`: coarse and fine NLPs built
    once, design points mapped to simulated guesses, hops that perturb the α history, the thrust,
    the climb time and V0 and fly the result again."""

    dimensions = DIMENSIONS

    def __init__(self, problem: ClimbProblem, settings: PerchSettings, *, joint: bool, cruise_alpha_rad: float):
        self.problem, self.settings, self.joint = problem, settings, joint
        self.nlp = {
            stage: PerchNLP(
                problem,
                settings.climb_intervals[k],
                settings.dive_intervals[k],
                settings,
                joint=joint,
                cruise_alpha_rad=cruise_alpha_rad,
                max_iter=settings.max_iter[k],
            )
            for k, stage in enumerate(("coarse", "fine"))
        }
        self.alpha_range = (float(problem.aero.alpha_zero_lift_rad) - 0.1, float(problem.alpha_max_rad))
        self.cruise_alpha_rad = float(cruise_alpha_rad)
        self._finer: dict[int, PerchNLP] = {}

    def _V0(self, u: float) -> float:
        if not self.joint:
            return self.problem.V0
        lo, hi = self.settings.V0_bounds
        lo = max(lo, self.problem.Vf + 0.2)
        return float(lo + (min(hi, 6.0) - lo) * u)

    def guess(self, u: FloatArray) -> dict[str, Any]:
        """The design point's guess: α through four PCHIP nodes, a constant thrust, a climb time,
        V0 (joint only) and a dive time."""
        lo, hi = self.alpha_range
        nodes = lo + (hi - lo) * np.asarray(u[1:5])
        alpha = PchipInterpolator(np.linspace(0.0, 1.0, 4), nodes)
        thrust_value = self.problem.thrust_max * float(u[5])
        V0 = self._V0(float(u[6]))
        climb = _rk4_climb(
            self.problem, V0, _log_range(float(u[0]), CLIMB_TIME_RANGE), alpha, lambda s: np.full_like(s, thrust_value)
        )
        dive_time = min(_log_range(float(u[7]), DIVE_TIME_RANGE), 0.9 * self.problem.dive_max_time)
        return {"climb": climb, "dive": None, "V0": V0, "dive_time": dive_time}

    def solve(self, guess: dict[str, Any], stage: str) -> search.Solve:
        """A coarse solve, or a fine one made to meet the defect tolerance (:meth:`resolve`)."""
        s = self.nlp[stage].solve(guess)
        return self.resolve(s) if stage == "fine" else s

    def climb_defect(self, s: search.Solve) -> float:
        """The largest per-interval RK defect of the solve's climb (V, γ, x, h; their units)."""
        climb = to_result(self.problem, s, "climb")
        system = point_mass_system(replace(self.problem, V0=float(s.start_speed)), climb)
        return float(local_defects(system).max())

    def resolve(self, s: search.Solve) -> search.Solve:
        """A fine optimum whose climb meets ``defect_tolerance`` on every interval: re-solved from
        itself on a climb mesh of twice the intervals while it does not, up to
        ``max_climb_intervals``. A long climb on a fixed mesh can otherwise "find" a trajectory that
        does not exist (docs/decisions.md, "Long loops are mesh artefacts"). One that still misses
        is no result: status ``mesh_unresolved``, bound ``mesh_resolution`` active. The solution
        records its climb intervals and defect; wall time and iterations are summed."""
        if not s.success:
            return s
        tol = self.settings.defect_tolerance
        first = s
        s, n, defect, tried = double_until_resolved(
            s,
            self.settings.climb_intervals[1],
            self.climb_defect(s),
            lambda n, s: self._finer_nlp(n).solve(
                {"climb": s.solution["climb"], "dive": s.solution["dive"], "V0": s.start_speed}
            ),
            self.climb_defect,
            lambda f: f.success,
            tol,
            self.settings.max_climb_intervals,
        )
        s = replace(
            s,
            wall_time_s=first.wall_time_s + sum(f.wall_time_s for f in tried),
            iterations=first.iterations + sum(f.iterations for f in tried),
            solution={**s.solution, "climb_intervals": n, "climb_defect": defect},
        )
        if defect > tol:
            return replace(
                s, success=False, status="mesh_unresolved", active_bounds=(*s.active_bounds, "mesh_resolution")
            )
        return s

    def _finer_nlp(self, n_climb: int) -> PerchNLP:
        if n_climb not in self._finer:
            self._finer[n_climb] = PerchNLP(
                self.problem,
                n_climb,
                self.settings.dive_intervals[1],
                self.settings,
                joint=self.joint,
                cruise_alpha_rad=self.cruise_alpha_rad,
                max_iter=self.settings.max_iter[1],
            )
        return self._finer[n_climb]

    def perturb(self, solve: search.Solve, rng: np.random.Generator, scale: float) -> dict[str, Any]:
        """A hop: the solution's α history plus a smooth random PCHIP offset (``scale`` of the α range),
        its thrust plus noise, t_f and V0 scaled by exp(``scale`` · N(0, 1)), flown again; the dive kept."""
        tau, states, controls, tf = solve.solution["climb"]
        lo, hi = self.alpha_range
        offset = PchipInterpolator(np.linspace(0.0, 1.0, 5), scale * (hi - lo) * rng.standard_normal(5))
        alpha_new = np.clip(controls[:, ALPHA] + offset(tau), -self.problem.alpha_max_rad, self.problem.alpha_max_rad)
        thrust_new = np.clip(
            controls[:, THRUST] + scale * self.problem.thrust_max * rng.standard_normal(), 0.0, self.problem.thrust_max
        )
        tf_new = float(np.clip(tf * np.exp(scale * rng.standard_normal()), 0.1, 0.95 * T_FINAL_MAX))
        V0 = solve.solution["V0"]
        if self.joint:
            lo_v, hi_v = self.settings.V0_bounds
            V0 = float(np.clip(V0 * np.exp(scale * rng.standard_normal()), max(lo_v, self.problem.Vf + 0.05), hi_v))
        climb = _rk4_climb(
            self.problem,
            V0,
            tf_new,
            lambda s: np.interp(s, tau, alpha_new),
            lambda s: np.interp(s, tau, thrust_new),
        )
        return {"climb": climb, "dive": solve.solution["dive"], "V0": V0}


def to_result(problem: ClimbProblem, solve: search.Solve, phase: str = "climb") -> TrajectoryResult:
    """A solve's climb (the perch at (0, 0)) or dive (from (0, 0)) as a :class:`TrajectoryResult`."""
    tau, states, controls, tf = solve.solution[phase]
    states = states.copy()
    if phase == "climb":
        states[:, [X, H]] -= states[-1, [X, H]]
    nodes, W = tau[0::2] * tf, controls[0::2]
    return TrajectoryResult(
        method="collocation",
        success=solve.success,
        status=solve.status,
        undershoot=solve.undershoot if phase == "climb" else solve.dive_altitude,
        t_final=float(tf),
        t=tau * tf,
        states=states,
        controls=controls,
        iterations=solve.iterations,
        wall_time_s=solve.wall_time_s,
        constraint_violation=float(solve.solution["violation"]),
        control_fn=_hermite_simpson_control_fn(nodes, W, 0.5 * (W[:-1] + W[1:])) if phase == "climb" else None,
        extra={"objective": solve.objective, "active_bounds": list(solve.active_bounds), "phase": phase},
    )


#: the dive durations (√(l/g)) the dive of a point-mass optimum is restarted from
DIVE_RESTART_TIMES = (0.3, 1.0, 3.0, 10.0)


def restart_dive(
    adapter: PointMassSearch, best: search.Solve, first_index: int, parent: int, tolerance: float
) -> tuple[search.Solve, list[dict[str, Any]], list[float]]:
    """The point mass's dive shares only V0 with its climb, so the best optimum's dive must be the
    least dive to its V0: the joint NLP is solved again from the optimum's climb and V0 with fresh
    dive guesses of :data:`DIVE_RESTART_TIMES` durations (rows ``source="dive_restart"``), and a
    result better by more than ``tolerance`` replaces it. Returns the best, the rows and times."""
    guesses = [
        {"climb": best.solution["climb"], "V0": best.start_speed, "dive": None, "dive_time": tf}
        for tf in DIVE_RESTART_TIMES
    ]
    return search.restart(adapter, best, guesses, first_index, parent, tolerance, "dive_restart")


@dataclass(frozen=True)
class SearchOutcome:
    """The result of :func:`run_search`: the best solve, every row of its local-optimum table, the
    rows' solve times (s, same order) and the search record."""

    best: search.Solve
    rows: list[dict[str, Any]]
    times_s: list[float]
    record: dict[str, Any]


def run_search(adapter: search.Adapter, settings: search.SearchSettings, log=lambda _: None) -> SearchOutcome:
    """The whole search in one process: every batch, then the basin hopping from the best."""
    rows, times, best = [], [], None
    for b in range(settings.batches):
        res = search.run_batch(adapter, settings, b, log)
        rows += res.rows
        times += res.times_s
        if res.best is not None and res.best.better_than(best):
            best = res.best
    parent = min((r for r in rows if r["stage"] == "fine"), key=lambda r: (not r["success"], r["objective"]))["start"]
    best, hop_rows, hop_times, improved = search.basin_hop(adapter, settings, best, settings.starts, parent, log)
    rows = search.mark_best(rows + hop_rows, best.objective, settings.tolerance)
    return SearchOutcome(best, rows, times + hop_times, search.summary(rows, settings, improved))


#: the search of :func:`climb_search` when none is given: 48 starts in one batch, 3 refined, 12 hops
DEFAULT_CLIMB_SEARCH = search.SearchSettings(
    starts=48, batches=1, refine=4, hops=12, patience=6, hop_scale=0.15, tolerance=1e-3, seed=19
)


def climb_search(
    problem: ClimbProblem,
    settings: PerchSettings = PerchSettings(),
    search_settings: search.SearchSettings = DEFAULT_CLIMB_SEARCH,
) -> tuple[TrajectoryResult, SearchOutcome]:
    """The point-mass climb from the fixed start speed ``problem.V0``, searched globally: the public
    entry point for the climb alone (an independent solver's check). Returns the best climb (the
    perch at (0, 0); ``undershoot`` without the smoothing penalty) and the search's outcome."""
    start = time.perf_counter()
    adapter = PointMassSearch(problem, settings, joint=False, cruise_alpha_rad=0.0)
    outcome = run_search(adapter, search_settings)
    result = to_result(problem, outcome.best)
    return replace(result, wall_time_s=time.perf_counter() - start), outcome
