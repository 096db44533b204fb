"""The dissertation's method for the point-mass climb: direct single shooting.

PCHIP controls on normalised time, optional simulated annealing (scipy ``dual_annealing``) on a
penalty form, then SLSQP with forward-difference gradients of RK45 runs. :func:`climb_shooting`
starts from a guess (e.g. a collocation optimum); :func:`climb_shooting_search` is the
dissertation's global method, annealing then SQP from its own seeded random starts.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import PchipInterpolator
from scipy.optimize import dual_annealing, minimize

from perchpipe.ocp.point_mass import ALPHA, GAMMA, T_FINAL_MAX, THRUST, ClimbProblem, H, TrajectoryResult, V, X
from perchpipe.ocp.resimulation import simulate_point_mass
from perchpipe.ocp.transcription import graded_mesh

FloatArray = NDArray[np.float64]
logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class ShootingSettings:
    """The shooting transcription and its solver: ``n_nodes`` PCHIP nodes graded toward the end
    like the collocation mesh, ε of the smoothing penalty, ``n_path`` points of the h ≥ 0
    constraint; RK45 tolerance ``rtol``, forward-difference step ``fd_step``, SLSQP's
    ``maxiter``; ``annealing`` (seeded, ``annealing_maxiter``) before SLSQP, its RK45 at
    ``annealing_rtol`` (None: ``rtol``; the penalty form only ranks candidates). The random
    starts of :func:`climb_shooting_search` draw t_f, and the annealing searches it, in
    ``search_final_time`` (the SLSQP keeps the collocation's bounds 0.05 to ``T_FINAL_MAX``).
    ``integrator``: "rk45" (the dissertation's: scipy RK45, forward differences) or "rk4"
    (``n_steps`` fixed RK4 steps in CasADi with exact Jacobians, :class:`_RK4Shooting`; the
    result's trajectory and undershoot are still RK45's at ``rtol``)."""

    n_nodes: int = 16
    node_grading: float = 0.5
    control_smoothing: float = 1e-3
    n_path: int = 20
    rtol: float = 1e-10
    fd_step: float = 1e-6
    maxiter: int = 200
    annealing: bool = False
    seed: int = 0
    annealing_maxiter: int = 50
    annealing_rtol: float | None = None
    search_final_time: tuple[float, float] = (0.5, 20.0)
    integrator: str = "rk45"
    n_steps: int = 1000


def _pchip_controls(tau_nodes: FloatArray, tf: float, alpha: FloatArray, thrust: FloatArray):
    a = PchipInterpolator(tau_nodes * tf, alpha)
    T = PchipInterpolator(tau_nodes * tf, thrust)
    return lambda t: (float(a(t)), float(T(t)))  # noqa: E731


class _Shooting:
    """The shooting NLP of ``problem``: decision vector z = [t_f, α nodes (, T nodes)] on
    normalised time τ = t/t_f, its outputs (cost, constraints) from one RK45 run, their
    forward-difference Jacobian, and the bounds. Counts the RK45 runs (``evaluations``)."""

    def __init__(self, problem: ClimbProblem, settings: ShootingSettings):
        s = self.settings = settings
        self.problem = problem
        self.tau = graded_mesh(s.n_nodes - 1, s.node_grading)
        self.with_thrust = problem.thrust_max > 0
        self.tau_path = np.linspace(0.0, 1.0, s.n_path + 2)[1:-1]
        self.tau_quad = np.linspace(0.0, 1.0, 4001)
        amax, tmax = problem.alpha_max_rad, problem.thrust_max
        self.bounds = (
            [(0.05, T_FINAL_MAX)]
            + [(-amax, amax)] * s.n_nodes
            + ([(0.0, tmax)] * s.n_nodes if self.with_thrust else [])
        )
        self.evaluations = 0
        self._cache: dict[str, Any] = {"z": None, "zJ": None}

    def smoothing_penalty(self, alpha: FloatArray) -> float:
        d = PchipInterpolator(self.tau, alpha).derivative()(self.tau_quad)
        return self.settings.control_smoothing * float(np.trapezoid(d**2, self.tau_quad))

    def unpack(self, z: FloatArray) -> tuple[float, FloatArray, FloatArray]:
        n = self.settings.n_nodes
        thrust = z[1 + n :] if self.with_thrust else np.zeros(n)
        return float(z[0]), z[1 : 1 + n], thrust

    def outputs(self, z: FloatArray, rtol: float | None = None) -> FloatArray:
        """[h_f + penalty, V_f − V_f*, θ_f − lo, hi − θ_f, h(path)...]; a run that stops early is penalised."""
        self.evaluations += 1
        problem, n_path = self.problem, self.settings.n_path
        tf, alpha, thrust = self.unpack(z)
        sol = simulate_point_mass(
            problem,
            tf,
            _pchip_controls(self.tau, tf, alpha, thrust),
            rtol=self.settings.rtol if rtol is None else rtol,
            t_eval=np.append(self.tau_path * tf, tf),
        )
        if sol.status != 0 or sol.t.size < n_path + 1:
            return np.concatenate([[10.0, -1.0, -1.0, -1.0], -np.ones(n_path)])
        xf = sol.y[:, -1]
        theta = alpha[-1] + xf[GAMMA]
        lo, hi = problem.final_pitch_rad
        return np.concatenate(
            [[xf[H] + self.smoothing_penalty(alpha), xf[V] - problem.Vf, theta - lo, hi - theta], sol.y[H, :-1]]
        )

    def value(self, z: FloatArray) -> FloatArray:
        c = self._cache
        if c["z"] is None or not np.array_equal(z, c["z"]):
            c.update(z=z.copy(), f=self.outputs(z))
        return c["f"]

    def jac(self, z: FloatArray) -> FloatArray:
        c = self._cache
        if c["zJ"] is None or not np.array_equal(z, c["zJ"]):
            f0 = self.value(z)
            J = np.empty((f0.size, z.size))
            for j in range(z.size):
                zj = z.copy()
                step = self.settings.fd_step * max(1.0, abs(z[j]))
                upper = self.bounds[j][1]
                zj[j] = z[j] + step if z[j] + step <= upper else z[j] - step  # stay inside the bounds
                J[:, j] = (self.outputs(zj) - f0) / (zj[j] - z[j])
            c.update(zJ=z.copy(), J=J)
        return c["J"]

    def penalty(self, z: FloatArray) -> float:
        """The annealing's penalty form: cost + 100 (|V_f miss| + Σ inequality violations)."""
        f = self.outputs(z, self.settings.annealing_rtol)
        return float(f[0] + 100.0 * (abs(f[1]) + np.sum(np.maximum(-f[2:], 0.0))))

    def clip(self, z: FloatArray) -> FloatArray:
        return np.clip(z, [b[0] for b in self.bounds], [b[1] for b in self.bounds])


def pchip_slopes(tau: FloatArray, y: Any) -> list[Any]:
    """PCHIP node slopes (scipy's :class:`~scipy.interpolate.PchipInterpolator`: weighted harmonic
    mean inside, the one-sided three-point formula at the ends, zero at extrema) of node values
    ``y`` (a CasADi column) on the numeric nodes ``tau``, as CasADi expressions."""
    import casadi as ca

    h = np.diff(tau)
    n = tau.size
    m = [(y[k + 1] - y[k]) / h[k] for k in range(n - 1)]

    def edge(h0, h1, m0, m1):
        d = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
        limited = ca.if_else(ca.logic_and(m0 * m1 <= 0, ca.fabs(d) > 3 * ca.fabs(m0)), 3 * m0, d)
        return ca.if_else(d * m0 > 0, limited, 0)

    d = [edge(h[0], h[1], m[0], m[1])]
    for k in range(1, n - 1):
        w1, w2 = 2 * h[k] + h[k - 1], h[k] + 2 * h[k - 1]
        same = m[k - 1] * m[k] > 0
        den = ca.if_else(same, w1 * m[k] + w2 * m[k - 1], 1)
        d.append(ca.if_else(same, (w1 + w2) * m[k - 1] * m[k] / den, 0))
    d.append(edge(h[-1], h[-2], m[-1], m[-2]))
    return d


def _hermite(tau: FloatArray, y: Any, d: list[Any], k: int, s: Any, h: float, derivative: int) -> Any:
    """Interval ``k``'s cubic Hermite (or its τ-derivative of order 1 or 2) at local s ∈ [0, 1]."""
    if derivative == 0:
        basis = (2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2)
        scale = 1.0
    elif derivative == 1:
        basis = (6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1, -6 * s**2 + 6 * s, 3 * s**2 - 2 * s)
        scale = 1.0 / h
    else:
        basis = (12 * s - 6, 6 * s - 4, -12 * s + 6, 6 * s - 2)
        scale = 1.0 / h**2
    return scale * (basis[0] * y[k] + basis[1] * h * d[k] + basis[2] * y[k + 1] + basis[3] * h * d[k + 1])


def pchip_at(tau: FloatArray, y: Any, at: Any, derivative: int = 0) -> Any:
    """The PCHIP through (``tau``, ``y``) at ``at``: a numeric array (one expression per point,
    the interval known) or a CasADi scalar (the intervals selected by masks)."""
    import casadi as ca

    d = pchip_slopes(tau, y)
    h = np.diff(tau)
    if isinstance(at, np.ndarray):
        ks = np.clip(np.searchsorted(tau, at, side="right") - 1, 0, tau.size - 2)
        return ca.vertcat(*[_hermite(tau, y, d, int(k), (a - tau[k]) / h[k], h[k], derivative) for k, a in zip(ks, at)])
    out = 0
    last = tau.size - 2
    for k in range(last + 1):
        lower = 1 if k == 0 else at >= tau[k]
        inside = ca.logic_and(lower, 1 if k == last else at < tau[k + 1])
        out += ca.if_else(inside, _hermite(tau, y, d, k, (at - tau[k]) / h[k], h[k], derivative), 0)
    return out


class _RK4Shooting(_Shooting):
    """:class:`_Shooting` with its outputs by ``n_steps`` fixed RK4 steps of τ written in CasADi
    (the PCHIP too, :func:`pchip_at`), so the Jacobian is exact and costs about one RK45 run;
    a run whose speed leaves the model (not finite) is penalised as an RK45 run that stops."""

    def __init__(self, problem: ClimbProblem, settings: ShootingSettings):
        import casadi as ca

        from perchpipe.backend import CASADI
        from perchpipe.flight.point_mass import point_mass_rhs

        super().__init__(problem, settings)
        n, N = settings.n_nodes, settings.n_steps
        z = ca.SX.sym("z", len(self.bounds))
        alpha = z[1 : 1 + n]
        thrust = z[1 + n :] if self.with_thrust else ca.DM.zeros(n)
        half = np.linspace(0.0, 1.0, 2 * N + 1)
        U = ca.horzcat(pchip_at(self.tau, alpha, half), pchip_at(self.tau, thrust, half)).T
        xs, ua, um, ub, tfs = (ca.SX.sym(k, d) for k, d in (("x", 4), ("ua", 2), ("um", 2), ("ub", 2), ("tf", 1)))

        def f(x, w):
            return ca.vertcat(*point_mass_rhs(x, (w[0], w[1]), problem.aero, CASADI))

        dt = tfs / N
        k1 = f(xs, ua)
        k2 = f(xs + 0.5 * dt * k1, um)
        k3 = f(xs + 0.5 * dt * k2, um)
        k4 = f(xs + dt * k3, ub)
        step = ca.Function("step", [xs, ua, um, ub, tfs], [xs + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])
        zm = ca.MX.sym("z", z.shape[0])
        U_m = ca.Function("U", [z], [U])(zm)
        X_ = step.mapaccum("roll", N)(
            ca.DM([problem.V0, 0.0, 0.0, 0.0]), U_m[:, 0 : 2 * N : 2], U_m[:, 1 : 2 * N : 2], U_m[:, 2::2], zm[0]
        )
        path = [int(round(t * N)) - 1 for t in self.tau_path]
        self.tau_path = (np.array(path) + 1.0) / N  # the path points snapped to the RK4 grid
        d_alpha = pchip_at(self.tau, alpha, self.tau_quad, 1)
        w = np.full(self.tau_quad.size, 1.0 / (self.tau_quad.size - 1))
        w[[0, -1]] *= 0.5
        penalty = ca.Function("penalty", [z], [settings.control_smoothing * ca.dot(ca.DM(w), d_alpha**2)])(zm)
        lo, hi = problem.final_pitch_rad
        theta = zm[n] + X_[GAMMA, -1]
        out = ca.vertcat(X_[H, -1] + penalty, X_[V, -1] - problem.Vf, theta - lo, hi - theta, X_[H, path].T)
        self._f = ca.Function("outputs", [zm], [out])
        self._J = ca.Function("jacobian", [zm], [ca.jacobian(out, zm)])

    def outputs(self, z: FloatArray, rtol: float | None = None) -> FloatArray:
        self.evaluations += 1
        f = np.array(self._f(z)).ravel()
        if not np.all(np.isfinite(f)):
            return np.concatenate([[10.0, -1.0, -1.0, -1.0], -np.ones(self.settings.n_path)])
        return f

    def jac(self, z: FloatArray) -> FloatArray:
        c = self._cache
        if c["zJ"] is None or not np.array_equal(z, c["zJ"]):
            self.evaluations += 1
            J = np.array(self._J(z))
            c.update(zJ=z.copy(), J=J if np.all(np.isfinite(J)) else np.zeros_like(J))
        return c["J"]


def _nlp(problem: ClimbProblem, settings: ShootingSettings) -> _Shooting:
    """The shooting NLP with the settings' integrator."""
    if settings.integrator not in ("rk45", "rk4"):
        raise ValueError(f"integrator must be 'rk45' or 'rk4', got {settings.integrator!r}")
    return _RK4Shooting(problem, settings) if settings.integrator == "rk4" else _Shooting(problem, settings)


def _solve(nlp: _Shooting, z0: FloatArray) -> TrajectoryResult:
    """[SA +] SLSQP from ``z0``; the result translated so the perch is at (0, 0)."""
    s, problem, tau = nlp.settings, nlp.problem, nlp.tau
    z0 = nlp.clip(z0)
    start = time.perf_counter()
    nit, sa_nfev = 0, 0
    if s.annealing:
        lo, hi = s.search_final_time
        sa_bounds = [(max(lo, nlp.bounds[0][0]), min(hi, nlp.bounds[0][1]))] + nlp.bounds[1:]
        z0[0] = np.clip(z0[0], *sa_bounds[0])
        sa = dual_annealing(
            nlp.penalty, sa_bounds, x0=z0, seed=s.seed, maxiter=s.annealing_maxiter, no_local_search=True
        )
        z0, nit, sa_nfev = sa.x, int(sa.nit), int(sa.nfev)
    res = minimize(
        lambda z: nlp.value(z)[0],
        z0,
        jac=lambda z: nlp.jac(z)[0],
        method="SLSQP",
        bounds=nlp.bounds,
        constraints=[
            {"type": "eq", "fun": lambda z: nlp.value(z)[1:2], "jac": lambda z: nlp.jac(z)[1:2]},
            {"type": "ineq", "fun": lambda z: nlp.value(z)[2:], "jac": lambda z: nlp.jac(z)[2:]},
        ],
        options={"maxiter": s.maxiter, "ftol": 1e-12},
    )
    wall = time.perf_counter() - start
    tf, alpha, thrust = nlp.unpack(res.x)
    ctrl = _pchip_controls(tau, tf, alpha, thrust)
    sol = simulate_point_mass(problem, tf, ctrl, rtol=s.rtol, t_eval=np.linspace(0.0, tf, 201))
    states = sol.y.T.copy()
    climb = float(states[-1, H])
    states[:, X] -= states[-1, X]
    states[:, H] -= states[-1, H]
    controls = np.array([ctrl(ti) for ti in sol.t])
    optimiser = nlp.outputs(res.x)
    f = _Shooting.outputs(nlp, res.x)  # judged by RK45 at rtol, whichever integrator optimised
    # h >= 0 is imposed at n_path points; the dense re-integration must not dip below the start between them
    dip = float(max(0.0, -np.min(sol.y[H]))) if sol.status == 0 else float("inf")
    violation = float(max(abs(f[1]), np.max(np.maximum(-f[2:], 0.0)), dip))
    return TrajectoryResult(
        method="shooting",
        success=bool(res.success) and violation < 1e-6,
        status=str(res.message),
        undershoot=climb,
        t_final=float(tf),
        t=sol.t,
        states=states,
        controls=controls,
        iterations=int(res.nit) + nit,
        wall_time_s=wall,
        constraint_violation=violation,
        control_fn=ctrl,
        extra={
            "n_nodes": s.n_nodes,
            "node_grading": s.node_grading,
            "control_smoothing": s.control_smoothing,
            "smoothing_penalty": nlp.smoothing_penalty(alpha),
            "objective": climb + nlp.smoothing_penalty(alpha),
            "tau_nodes": tau,
            "alpha_nodes": alpha,
            "thrust_nodes": thrust,
            "annealing": s.annealing,
            "seed": s.seed,
            "rtol": s.rtol,
            "annealing_iterations": nit,
            "annealing_evaluations": sa_nfev,
            "sqp_iterations": int(res.nit),
            "evaluations": nlp.evaluations,
            "start_vector": z0.tolist(),
            "integrator": s.integrator if s.integrator == "rk45" else f"rk4, {s.n_steps} steps (RK45 trajectory)",
            "optimiser_objective": float(optimiser[0]),  # the optimiser's own integration (rk4: its fixed steps)
        },
    )


def climb_shooting(
    problem: ClimbProblem, settings: ShootingSettings, guess: TrajectoryResult | None = None
) -> TrajectoryResult:
    """Direct single shooting: PCHIP controls, [SA +] SLSQP, RK45.

    Decision vector z = [t_f, α nodes (, T nodes)] on normalised time τ = t/t_f. Cost:
    h(t_f) + ε ∫ (dα/dτ)² dτ, the regularised objective of the collocation. Range bounds are
    node bounds (PCHIP does not overshoot its data). Constraints: V(t_f) = V_f, θ(t_f) ∈ bounds,
    h ≥ 0 on ``n_path`` points. Gradients: forward differences of one RK45 run per component.
    Without ``guess`` a constant-α guess is used.
    """
    nlp = _nlp(problem, settings)
    n_nodes, tau, tmax = settings.n_nodes, nlp.tau, problem.thrust_max
    if guess is not None:
        tg = guess.t / guess.t_final
        if guess.control_fn is not None:
            a_nodes = np.array([guess.control_fn(x * guess.t_final)[0] for x in tau])
            t_nodes = np.array([guess.control_fn(x * guess.t_final)[1] for x in tau])
        else:
            a_nodes = np.interp(tau, tg, guess.controls[:, ALPHA])
            t_nodes = np.interp(tau, tg, guess.controls[:, THRUST])
        z0 = np.concatenate([[guess.t_final], a_nodes] + ([t_nodes] if nlp.with_thrust else []))
    else:
        z0 = np.concatenate(
            [[1.5], np.full(n_nodes, min(np.radians(15.0), problem.alpha_max_rad))]
            + ([np.full(n_nodes, 0.5 * tmax)] if nlp.with_thrust else [])
        )
    return _solve(nlp, z0)


def random_starts(
    bounds: list[tuple[float, float]], final_time: tuple[float, float], n_starts: int, seed: int
) -> tuple[list[FloatArray], list[int]]:
    """``n_starts`` start vectors [t_f, nodes...] (t_f uniform in ``final_time``, every node
    uniform in its bounds) and one annealing seed each, from ``numpy.random.default_rng(seed)``:
    the same seed gives the same starts."""
    rng = np.random.default_rng(seed)
    lo = np.array([final_time[0]] + [b[0] for b in bounds[1:]])
    hi = np.array([final_time[1]] + [b[1] for b in bounds[1:]])
    starts, seeds = [], []
    for _ in range(n_starts):
        starts.append(lo + (hi - lo) * rng.random(lo.size))
        seeds.append(int(rng.integers(0, 2**31 - 1)))
    return starts, seeds


#: a start whose constraints hold within this is feasible, converged or not (SLSQP's iteration cap
#: proves no stationarity, but a feasible point of lower cost is what a hole in a search needs)
FEASIBLE = 1e-6


def search_rows(results: list[Any], undershoot: Callable[[Any], float]) -> list[dict[str, Any]]:
    """The per-start rows of a search (no wall times: they go to the timing file)."""
    return [
        {
            "start": i,
            "undershoot": float(undershoot(r)),
            "objective": float(r.extra["objective"]),
            "success": bool(r.success),
            "feasible": bool(r.constraint_violation < FEASIBLE),
            "status": str(r.status),
            "iterations": int(r.iterations),
            "annealing_iterations": int(r.extra["annealing_iterations"]),
            "evaluations": int(r.extra["evaluations"]),
            "constraint_violation": float(r.constraint_violation),
            "t_final": float(r.t_final),
        }
        for i, r in enumerate(results)
    ]


def best_of(results: list[Any]) -> int:
    """Index of the best start: the least objective among the feasible ones, else the least violation."""
    ok = [i for i, r in enumerate(results) if r.constraint_violation < FEASIBLE]
    if ok:
        return min(ok, key=lambda i: results[i].extra["objective"])
    return min(range(len(results)), key=lambda i: results[i].constraint_violation)


def climb_shooting_search(
    problem: ClimbProblem, settings: ShootingSettings, n_starts: int, seed: int
) -> tuple[TrajectoryResult, list[dict[str, Any]]]:
    """The dissertation's global method on the point-mass climb at the fixed start speed
    ``problem.V0``: from each of ``n_starts`` random starts (:func:`random_starts`, seeded),
    ``dual_annealing`` on the penalty form (its own seed; none if ``annealing_maxiter`` is 0),
    then SLSQP. Returns the best result (its ``extra["start_wall_times_s"]`` the wall time of
    every start) and one row per start."""
    bounds = _Shooting(problem, settings).bounds  # no CasADi build for the bounds alone
    starts, seeds = random_starts(bounds, settings.search_final_time, n_starts, seed)
    results = []
    for z0, sa_seed in zip(starts, seeds):
        nlp = _nlp(problem, replace(settings, annealing=settings.annealing_maxiter > 0, seed=sa_seed))
        results.append(_solve(nlp, z0))
        r = results[-1]
        logger.info(
            "shooting start %d/%d: J = %.6f (%s, violation %.2g), %d iterations, %.1f s",
            len(results),
            n_starts,
            r.undershoot,
            r.status,
            r.constraint_violation,
            r.iterations,
            r.wall_time_s,
        )
    best = results[best_of(results)]
    rows = search_rows(results, lambda r: r.undershoot)
    best = replace(best, extra={**best.extra, "start_wall_times_s": [r.wall_time_s for r in results]})
    return best, rows
