"""The dissertation's method for the point-mass climb: direct single shooting.

PCHIP controls on normalised time, optional simulated annealing (scipy ``dual_annealing``) on a
penalty form, then SLSQP with forward-difference gradients of RK45 runs.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import PchipInterpolator
from scipy.optimize import dual_annealing, minimize

from perchpipe.ocp.point_mass import ALPHA, GAMMA, T_FINAL_MAX, THRUST, ClimbProblem, H, TrajectoryResult, V, X
from perchpipe.ocp.resimulation import simulate_point_mass
from perchpipe.ocp.transcription import graded_mesh

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ShootingSettings:
    """The shooting transcription and its solver: ``n_nodes`` PCHIP nodes graded toward the end
    like the collocation mesh, ε of the smoothing penalty, ``n_path`` points of the h ≥ 0
    constraint; RK45 tolerance ``rtol``, forward-difference step ``fd_step``, SLSQP's
    ``maxiter``; ``annealing`` (seeded, ``annealing_maxiter``) before SLSQP."""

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


def _pchip_controls(tau_nodes: FloatArray, tf: float, alpha: FloatArray, thrust: FloatArray):
    a = PchipInterpolator(tau_nodes * tf, alpha)
    T = PchipInterpolator(tau_nodes * tf, thrust)
    return lambda t: (float(a(t)), float(T(t)))  # noqa: E731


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
    s = settings
    n_nodes, rtol, n_path = s.n_nodes, s.rtol, s.n_path
    tau = graded_mesh(n_nodes - 1, s.node_grading)
    amax, tmax = problem.alpha_max_rad, problem.thrust_max
    with_thrust = tmax > 0
    tau_path = np.linspace(0.0, 1.0, n_path + 2)[1:-1]
    tau_quad = np.linspace(0.0, 1.0, 4001)

    def smoothing_penalty(alpha):
        d = PchipInterpolator(tau, alpha).derivative()(tau_quad)
        return s.control_smoothing * float(np.trapezoid(d**2, tau_quad))

    def unpack(z):
        alpha = z[1 : 1 + n_nodes]
        thrust = z[1 + n_nodes :] if with_thrust else np.zeros(n_nodes)
        return z[0], alpha, thrust

    def outputs(z) -> FloatArray:
        """[h_f, V_f − V_f*, θ_f − lo, hi − θ_f, h(path)...]; a run that stops early is penalised."""
        tf, alpha, thrust = unpack(z)
        sol = simulate_point_mass(
            problem, tf, _pchip_controls(tau, tf, alpha, thrust), rtol=rtol, t_eval=np.append(tau_path * tf, tf)
        )
        if sol.status != 0 or sol.t.size < n_path + 1:
            return np.concatenate([[10.0, -1.0, -1.0, -1.0], -np.ones(n_path)])
        xf = sol.y[:, -1]
        theta = alpha[-1] + xf[GAMMA]
        lo, hi = problem.final_pitch_rad
        return np.concatenate(
            [[xf[H] + smoothing_penalty(alpha), xf[V] - problem.Vf, theta - lo, hi - theta], sol.y[H, :-1]]
        )

    cache: dict[str, Any] = {"z": None, "zJ": None}

    def value(z):
        if cache["z"] is None or not np.array_equal(z, cache["z"]):
            cache.update(z=z.copy(), f=outputs(z))
        return cache["f"]

    def jac(z):
        if cache["zJ"] is None or not np.array_equal(z, cache["zJ"]):
            f0 = value(z)
            J = np.empty((f0.size, z.size))
            for j in range(z.size):
                zj = z.copy()
                step = s.fd_step * max(1.0, abs(z[j]))
                zj[j] = z[j] + step if z[j] + step <= bounds[j][1] else z[j] - step  # stay inside the bounds
                J[:, j] = (outputs(zj) - f0) / (zj[j] - z[j])
            cache.update(zJ=z.copy(), J=J)
        return cache["J"]

    bounds = [(0.05, T_FINAL_MAX)] + [(-amax, amax)] * n_nodes + ([(0.0, tmax)] * n_nodes if with_thrust else [])
    if guess is not None:
        tg = guess.t / guess.t_final
        if guess.control_fn is not None:
            a_nodes = np.array([guess.control_fn(x * guess.t_final)[0] for x in tau])
            t_nodes = np.array([guess.control_fn(x * guess.t_final)[1] for x in tau])
        else:
            a_nodes = np.interp(tau, tg, guess.controls[:, ALPHA])
            t_nodes = np.interp(tau, tg, guess.controls[:, THRUST])
        z0 = np.concatenate([[guess.t_final], a_nodes] + ([t_nodes] if with_thrust else []))
    else:
        z0 = np.concatenate(
            [[1.5], np.full(n_nodes, min(np.radians(15.0), amax))]
            + ([np.full(n_nodes, 0.5 * tmax)] if with_thrust else [])
        )
    z0 = np.clip(z0, [b[0] for b in bounds], [b[1] for b in bounds])
    start = time.perf_counter()
    nit = 0
    if s.annealing:

        def penalty(z):
            f = outputs(z)
            return f[0] + 100.0 * (abs(f[1]) + np.sum(np.maximum(-f[2:], 0.0)))

        sa = dual_annealing(penalty, bounds, x0=z0, seed=s.seed, maxiter=s.annealing_maxiter, no_local_search=True)
        z0, nit = sa.x, int(sa.nit)
    res = minimize(
        lambda z: value(z)[0],
        z0,
        jac=lambda z: jac(z)[0],
        method="SLSQP",
        bounds=bounds,
        constraints=[
            {"type": "eq", "fun": lambda z: value(z)[1:2], "jac": lambda z: jac(z)[1:2]},
            {"type": "ineq", "fun": lambda z: value(z)[2:], "jac": lambda z: jac(z)[2:]},
        ],
        options={"maxiter": s.maxiter, "ftol": 1e-12},
    )
    wall = time.perf_counter() - start
    tf, alpha, thrust = unpack(res.x)
    ctrl = _pchip_controls(tau, tf, alpha, thrust)
    sol = simulate_point_mass(problem, tf, ctrl, rtol=rtol, t_eval=np.linspace(0.0, tf, 201))
    states = sol.y.T.copy()
    climb = float(states[-1, H])
    states[:, X] -= states[-1, X]
    states[:, H] -= states[-1, H]
    controls = np.array([ctrl(ti) for ti in sol.t])
    f = outputs(res.x)
    violation = float(max(abs(f[1]), np.max(np.maximum(-f[2:], 0.0))))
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
            "n_nodes": n_nodes,
            "node_grading": s.node_grading,
            "control_smoothing": s.control_smoothing,
            "smoothing_penalty": smoothing_penalty(alpha),
            "objective": climb + smoothing_penalty(alpha),
            "tau_nodes": tau,
            "alpha_nodes": alpha,
            "thrust_nodes": thrust,
            "annealing": s.annealing,
            "seed": s.seed,
            "rtol": rtol,
        },
    )
