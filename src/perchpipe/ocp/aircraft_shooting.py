"""Direct single shooting of the conventional aircraft's climb phase: the dissertation's method.

The same climb as :func:`perchpipe.ocp.aircraft_phases.climb` at a fixed start speed V0: γ0 = 0,
θ0 and q0 free with the settled pull-up α̇(t0) = 0 (q0 = γ̇0) and the mixing states at p0 of
each surface's angle, perch at (0, 0) with V = V_f and θ_f in the problem's bounds, h ≥ 0 relative
to the start, |α| ≤ α_max, V above the collocation's least climb speed. Controls: T/W and the
elevator δe as PCHIP node values on normalised time (graded toward the end like the collocation
mesh); PCHIP does not overshoot its nodes, so the ranges are node bounds, and the elevator's rate
limit is a constraint on a dense grid. Cost: h(t_f) plus the collocation's smoothing functional
ε ∫ [(dT/dτ)/T_max)² + ((dδė/dτ)/δė_max)²] dτ (its discrete sum is that integral for piecewise
linear controls).

Integration: fixed-step RK4 in CasADi on the NLP's own SX-expanded right-hand side, with the
PCHIP written in CasADi, so the SLSQP gets exact gradients (CVODES's forward sensitivities took
2.5-8 s per Jacobian, docs/methods/crosscheck.md); every optimum is re-integrated by scipy's
adaptive RK45 and the fixed-step error reported.
Global phase: ``dual_annealing`` on a penalty form from seeded random starts, then SLSQP.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp
from scipy.interpolate import PchipInterpolator
from scipy.optimize import OptimizeResult, dual_annealing, minimize

from perchpipe.aero import stall
from perchpipe.aircraft.loads import AircraftModel
from perchpipe.backend import CASADI
from perchpipe.ocp.aircraft import FLIGHT, AircraftProblem, AircraftTrajectory, full_controls
from perchpipe.ocp.aircraft_phases import casadi_rhs
from perchpipe.ocp.shooting import best_of, pchip_at, random_starts, search_rows
from perchpipe.ocp.transcription import graded_mesh

FloatArray = NDArray[np.float64]
logger = logging.getLogger(__name__)
V, GAMMA, Q, THETA, X, H = FLIGHT.rows("V", "gamma", "q", "theta", "x", "h")
#: decision vector z = [t_f, θ0, q0, T/W nodes, δe nodes]
TF, THETA0, Q0, NODES = 0, 1, 2, 3
#: the longest climb (the collocation's ``tf_max``) and the bounds of the free pitch rate q0
T_FINAL_MAX = 40.0
Q0_BOUNDS = (-3.0, 3.0)


@dataclass(frozen=True)
class AircraftShootingSettings:
    """``n_nodes`` PCHIP nodes per control (graded by ``node_grading``), ε of the smoothing
    functional, ``n_steps`` fixed RK4 steps (h ≥ 0 at each), ``n_path`` points of the speed and α
    constraints, ``n_rate``
    of the rate limit and the quadrature; SLSQP's ``maxiter``, the annealing's
    ``annealing_maxiter``; random t_f in ``search_final_time``; the RK45 check at ``rk45_rtol``."""

    n_nodes: int = 8
    node_grading: float = 0.5
    control_smoothing: float = 1e-3
    n_steps: int = 240
    n_path: int = 120
    n_rate: int = 120
    maxiter: int = 200
    annealing_maxiter: int = 40
    search_final_time: tuple[float, float] = (0.5, 5.0)
    rk45_rtol: float = 1e-9


class AircraftClimbShooting:
    """The shooting NLP of the conventional aircraft's climb from start speed ``V0``: a CasADi
    function of z for the outputs [cost, equalities (V_f, settled pull-up), inequalities (θ_f,
    path h/V/α, rate limit)] by fixed-step RK4 on ``n_steps`` equal steps of τ, its exact
    Jacobian, and the trajectory of a solution re-integrated by adaptive RK45 (scipy, the PCHIP
    of scipy: independent of the CasADi one) to measure the fixed-step error."""

    def __init__(
        self,
        model: AircraftModel,
        problem: AircraftProblem,
        interpolants: Mapping[str, Any],
        V0: float,
        settings: AircraftShootingSettings,
    ):
        import casadi as ca

        if problem.configuration != "conventional":
            raise ValueError("aircraft shooting covers the conventional aircraft (thrust and elevator) only")
        s = self.settings = settings
        self.problem, self.V0 = problem, float(V0)
        n, N = s.n_nodes, s.n_steps
        self.tau = tau = graded_mesh(n - 1, s.node_grading)
        self.nz = NODES + 2 * n
        self.rhs = rhs = casadi_rhs(model, problem, interpolants).expand()
        rhs_c = casadi_rhs(model, problem, interpolants, with_coefficients=True).expand()
        z = ca.SX.sym("z", self.nz)
        t_node, e_node = z[NODES : NODES + n], z[NODES + n :]
        tf = z[TF]
        # the start: V0, γ0 = 0, θ0, q0, (x, h) = 0, each surface's mixing state at its p0
        sm = problem.stall_model
        theta0, q0 = z[THETA0], z[Q0]
        x0 = ca.vertcat(self.V0, 0.0, q0, theta0, 0.0, 0.0, 1.0, 1.0, 1.0)
        u0 = self.controls(ca, t_node[0], e_node[0])
        for _ in range(2):  # α_tail does not depend on p; twice to be safe
            xdot0, coeffs0 = rhs_c(x0, u0)
            p0 = [stall.steady_mixing(a, sm, CASADI) for a in (theta0, theta0 + u0[1], coeffs0[3])]
            x0 = ca.vertcat(x0[:6], *p0)
        xdot0, _ = rhs_c(x0, u0)
        self.x0 = ca.Function("x0", [z], [x0])
        # RK4 on τ: controls at every half step, one step function rolled N times
        half = np.linspace(0.0, 1.0, 2 * N + 1)
        U = ca.horzcat(pchip_at(tau, t_node, half), pchip_at(tau, e_node, half)).T  # 2 × (2N+1)
        xs, ua, um, ub, tfs = (ca.SX.sym(k, d) for k, d in (("x", 9), ("ua", 2), ("um", 2), ("ub", 2), ("tf", 1)))
        dt = tfs / N

        def f(x, w):
            return rhs(x, self.controls(ca, w[0], w[1]))

        k1 = f(xs, ua)
        k2 = f(xs + 0.5 * dt * k1, um)
        k3 = f(xs + 0.5 * dt * k2, um)
        k4 = f(xs + dt * k3, ub)
        step = ca.Function("step", [xs, ua, um, ub, tfs], [xs + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])
        roll = step.mapaccum("roll", N)
        zm = ca.MX.sym("z", self.nz)
        U_m = ca.Function("U", [z], [U])(zm)
        X_ = roll(self.x0(zm), U_m[:, 0 : 2 * N : 2], U_m[:, 1 : 2 * N : 2], U_m[:, 2 : 2 * N + 1 : 2], zm[TF])
        every = max(1, N // s.n_path)
        self.path_steps = np.arange(every - 1, N, every)
        if self.path_steps[-1] != N - 1:
            self.path_steps = np.append(self.path_steps, N - 1)
        Xp = X_[:, list(self.path_steps)]
        # rate limit on a dense grid and the collocation's smoothing functional (trapezoid rule)
        tau_rate = np.linspace(0.0, 1.0, s.n_rate + 1)
        rate = pchip_at(tau, e_node, tau_rate, 1) / tf
        d_thrust = pchip_at(tau, t_node, tau_rate, 1) / max(problem.thrust_max, 1e-3)
        d_rate = pchip_at(tau, e_node, tau_rate, 2) / tf / problem.rates["elevator_rad"]
        w = np.full(tau_rate.size, 1.0 / s.n_rate)
        w[[0, -1]] *= 0.5
        penalty = s.control_smoothing * ca.dot(ca.DM(w), d_thrust**2 + d_rate**2)
        self.penalty = ca.Function("penalty", [z], [penalty])
        static = ca.Function("static", [z], [xdot0[GAMMA], rate, penalty, x0[Q]])
        gam0, rate_m, pen_m, q0_m = static(zm)
        p = problem
        lo, hi = p.final_pitch_rad
        vmin = 0.5 * min(p.Vf, 0.1)
        alpha = Xp[THETA, :] - Xp[GAMMA, :]
        xf = Xp[:, -1]
        out = ca.vertcat(
            xf[H] + pen_m,
            xf[V] - p.Vf,
            q0_m - gam0,  # settled pull-up: α̇(t0) = q0 − γ̇0 = 0
            xf[THETA] - lo,
            hi - xf[THETA],
            X_[H, :-1].T,  # h >= 0 at every RK4 step (between path points it dipped by 1e-4)
            (Xp[V, :] - vmin).T,
            (p.alpha_max_rad - alpha).T,
            (p.alpha_max_rad + alpha).T,
            p.rates["elevator_rad"] - rate_m,
            p.rates["elevator_rad"] + rate_m,
        )
        self.f = ca.Function("outputs", [zm], [out])
        self.J = ca.Function("jacobian", [zm], [ca.jacobian(out, zm)])
        self.roll = ca.Function("states", [zm], [ca.horzcat(self.x0(zm), X_)])
        amax, (e_lo, e_hi) = problem.alpha_max_rad, problem.ranges["elevator_rad"]
        self.bounds = (
            [(0.05, T_FINAL_MAX), (-amax, amax), Q0_BOUNDS]
            + [(0.0, problem.thrust_max)] * n
            + [(float(e_lo), float(e_hi))] * n
        )
        self.n_eq = 2
        self.evaluations = 0

    def controls(self, ca: Any, thrust: Any, elevator: Any) -> Any:
        """The 8 controls of the EOM through the collocation's own mapping (fixed angles from the
        problem; the conventional aircraft's EOM has no elevator-rate input)."""
        x = ca.SX.zeros(len(FLIGHT), 1)
        return full_controls(ca, self.problem, ca.vertcat(x, elevator), ca.vertcat(thrust, 0.0))

    def outputs(self, z: FloatArray) -> FloatArray | None:
        """The output vector at z (None if it is not finite, e.g. the speed reaching zero)."""
        self.evaluations += 1
        f = np.array(self.f(z)).ravel()
        return f if np.all(np.isfinite(f)) else None

    def jacobian(self, z: FloatArray) -> FloatArray | None:
        self.evaluations += 1
        J = np.array(self.J(z))
        return J if np.all(np.isfinite(J)) else None

    def penalty_form(self, z: FloatArray) -> float:
        """The annealing's cost: cost + 100 (Σ |equality| + Σ inequality violations); 1e3 if not finite."""
        f = self.outputs(z)
        if f is None:
            return 1e3
        e = 1 + self.n_eq
        return float(min(1e3, f[0] + 100.0 * (np.sum(np.abs(f[1:e])) + np.sum(np.maximum(-f[e:], 0.0)))))

    def violation(self, f: FloatArray | None) -> float:
        if f is None:
            return float("inf")
        e = 1 + self.n_eq
        return float(max(np.max(np.abs(f[1:e])), np.max(np.maximum(-f[e:], 0.0))))

    def trajectory(self, z: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(t, states with δe appended, controls [T/W, δė]) of z on the RK4 grid, the start at (0, 0)."""
        N, n_nodes, tf = self.settings.n_steps, self.settings.n_nodes, float(z[TF])
        tau_d = np.linspace(0.0, 1.0, N + 1)
        thrust = PchipInterpolator(self.tau, z[NODES : NODES + n_nodes])
        elevator = PchipInterpolator(self.tau, z[NODES + n_nodes :])
        states = np.vstack([np.array(self.roll(z)), elevator(tau_d)[None, :]]).T
        return tau_d * tf, states, np.vstack([thrust(tau_d), elevator.derivative()(tau_d) / tf]).T

    def rk45(self, z: FloatArray, rtol: float = 1e-9) -> FloatArray:
        """The final state of z by scipy's adaptive RK45 (scipy's PCHIP, the rhs evaluated
        numerically): the fixed-step error of the optimisation is its difference from RK4's."""
        import casadi as ca

        n_nodes, tf = self.settings.n_nodes, float(z[TF])
        thrust = PchipInterpolator(self.tau * tf, z[NODES : NODES + n_nodes])
        elevator = PchipInterpolator(self.tau * tf, z[NODES + n_nodes :])
        T_s, e_s = ca.SX.sym("T"), ca.SX.sym("e")
        u = ca.Function("u", [T_s, e_s], [self.controls(ca, T_s, e_s)])

        def rhs(t, x):
            return np.array(self.rhs(x, u(float(thrust(t)), float(elevator(t))))).ravel()

        sol = solve_ivp(rhs, (0.0, tf), np.array(self.x0(z)).ravel(), method="RK45", rtol=rtol, atol=rtol * 1e-2)
        return sol.y[:, -1]


def _solve(nlp: AircraftClimbShooting, z0: FloatArray, seed: int) -> AircraftTrajectory:
    """Annealing (seeded) then SLSQP with exact gradients from ``z0``; the perch put at (0, 0)."""
    s = nlp.settings
    start = time.perf_counter()
    nlp.evaluations = 0
    lo_t, hi_t = s.search_final_time
    sa_bounds = [(lo_t, hi_t)] + nlp.bounds[1:]
    z0 = np.clip(z0, [b[0] for b in sa_bounds], [b[1] for b in sa_bounds])
    if s.annealing_maxiter > 0:
        sa = dual_annealing(
            nlp.penalty_form, sa_bounds, x0=z0, seed=seed, maxiter=s.annealing_maxiter, no_local_search=True
        )
    else:  # SLSQP from the random start itself
        sa = OptimizeResult(x=z0, nit=0, nfev=0, fun=nlp.penalty_form(z0))
    e = 1 + nlp.n_eq
    cache: dict[str, Any] = {}

    def value(z):
        if cache.get("z") is None or not np.array_equal(z, cache["z"]):
            f = nlp.outputs(z)
            cache.update(z=z.copy(), f=f if f is not None else np.full(cache.get("size", 1), np.nan))
        return cache["f"]

    def jac(z):
        if cache.get("zJ") is None or not np.array_equal(z, cache["zJ"]):
            J = nlp.jacobian(z)
            cache.update(zJ=z.copy(), J=J if J is not None else np.zeros((value(z).size, z.size)))
        return cache["J"]

    f0 = nlp.outputs(sa.x)
    cache["size"] = f0.size if f0 is not None else 1
    res = minimize(
        lambda z: value(z)[0],
        sa.x,
        jac=lambda z: jac(z)[0],
        method="SLSQP",
        bounds=nlp.bounds,
        constraints=[
            {"type": "eq", "fun": lambda z: value(z)[1:e], "jac": lambda z: jac(z)[1:e]},
            {"type": "ineq", "fun": lambda z: value(z)[e:], "jac": lambda z: jac(z)[e:]},
        ],
        options={"maxiter": s.maxiter, "ftol": 1e-10},
    )
    z = res.x
    f = nlp.outputs(z)
    violation = nlp.violation(f)
    if f is not None:  # h >= 0 at every RK4 step, not only at the path points
        violation = max(violation, float(max(0.0, -np.min(np.array(nlp.roll(z))[H]))))
    finite = f is not None and np.all(np.isfinite(f))
    rk45 = {"rk45_undershoot": None, "rk45_final_speed_error": None}
    if finite:
        t, states, controls = nlp.trajectory(z)
        climb = float(states[-1, H])
        states[:, [X, H]] -= states[-1, [X, H]]
        xf = nlp.rk45(z, s.rk45_rtol)
        rk45 = {"rk45_undershoot": float(xf[H]), "rk45_final_speed_error": float(xf[V] - nlp.problem.Vf)}
    else:
        t, states, controls, climb = np.zeros(1), np.full((1, 10), np.nan), np.full((1, 2), np.nan), float("nan")
    penalty = float(nlp.penalty(z))
    return AircraftTrajectory(
        phase="climb",
        configuration="conventional",
        success=bool(res.success) and violation < 1e-6,
        status=str(res.message),
        cost=climb,
        t_final=float(z[TF]),
        t=t,
        states=states,
        controls=controls,
        actuators=("elevator_rad",),
        iterations=int(res.nit) + int(sa.nit),
        wall_time_s=time.perf_counter() - start,
        constraint_violation=violation,
        extra={
            "method": "shooting",
            "objective": climb + penalty,
            "smoothing_penalty": penalty,
            "annealing_iterations": int(sa.nit),
            "annealing_evaluations": int(sa.nfev),
            "annealing_penalty": float(sa.fun),
            "sqp_iterations": int(res.nit),
            "evaluations": nlp.evaluations,
            "z": z.tolist(),
            "tau_nodes": nlp.tau.tolist(),
            "integrator": f"RK4, {s.n_steps} fixed steps",
            **rk45,
        },
    )


def climb_shooting_search(
    model: AircraftModel,
    problem: AircraftProblem,
    interpolants: Mapping[str, Any],
    V0: float,
    settings: AircraftShootingSettings,
    n_starts: int,
    seed: int,
) -> tuple[AircraftTrajectory, list[dict[str, Any]], AircraftClimbShooting]:
    """The dissertation's global method on the conventional climb from start speed ``V0``: from
    each of ``n_starts`` seeded random starts (t_f, θ0, q0 and every node uniform in its bounds),
    annealing then SLSQP. Returns the best (``extra["start_wall_times_s"]``: each start's wall
    time), one row per start (no times) and the NLP (for re-simulation)."""
    nlp = AircraftClimbShooting(model, problem, interpolants, V0, settings)
    starts, seeds = random_starts(nlp.bounds, settings.search_final_time, n_starts, seed)
    results = []
    for z0, sa_seed in zip(starts, seeds):
        r = _solve(nlp, z0, sa_seed)
        results.append(r)
        logger.info(
            "aircraft shooting start %d/%d: J = %.6f (%s, violation %.2g), %d iterations, %.1f s",
            len(results),
            n_starts,
            r.cost,
            r.status,
            r.constraint_violation,
            r.iterations,
            r.wall_time_s,
        )
    best = results[best_of(results)]
    best = replace(best, extra={**best.extra, "start_wall_times_s": [r.wall_time_s for r in results]})
    return best, search_rows(results, lambda r: r.cost), nlp


def collocation_guess(result: AircraftTrajectory) -> tuple[FloatArray, FloatArray, FloatArray, float]:
    """A guess for :func:`perchpipe.ocp.aircraft_phases.climb` from a shooting optimum (start at (0, 0))."""
    states = result.states.copy()
    states[:, [X, H]] -= states[0, [X, H]]
    return result.t / result.t_final, states, result.controls, result.t_final
