"""Optimal perching trajectories (spec §3.1, §3.4): direct collocation and direct shooting.

Nondimensional point-mass dynamics (spec §3.1 eqs. 1, 2, 5, 6; l = 2m/(ρS), V in √(gl),
t in √(l/g), T in mg, x and h in l)::

    V̇ = T cos α − C_D V² − sin γ,   γ̇ = T sin α / V + C_L V − cos γ / V,
    ẋ = V cos γ,                      ḣ = V sin γ,

with α and T the controls and quasi-steady stall, C = C_att p0(α) + C_sep (1 − p0(α))
(spec §3.2). The optimisers need smooth aerodynamics, so the point-mass aero defaults to the
logistic mixing function ``StallModel(p0_form="smooth")``; collocation, shooting and
re-simulation all evaluate the same :class:`PointMassAero`.

The climb phase (spec §3.4) starts at the lowest point (γ = 0) and ends on the perch at
(0, 0) with V = V_f and θ = α + γ ∈ [0°, 90°]; its cost is the undershoot −h(t0). Since the
dynamics do not depend on x and h, the climb is solved from (0, 0) and translated: the
undershoot is the climb height h(t_f) − h(t0). With T = 0 energy gives the bound
undershoot ≤ (V0² − V_f²)/2.

* :func:`climb_collocation`: Hermite–Simpson direct collocation (CasADi + IPOPT, exact Hessian,
  free final time) on a mesh graded toward the stiff low-speed flare, piecewise-linear
  controls, started from a simulated feedback-law guess. A small control-smoothing penalty
  ε ∫ (dα/dτ)² dτ is added to both optimisers: the stall polar is non-convex, so the pure
  problem has chattering (relaxed-control) optima and many local minima;
* :func:`climb_shooting`: the dissertation's method, direct single shooting with PCHIP controls
  on normalised time, optional simulated annealing (scipy ``dual_annealing``) then SLSQP, RK45;
* :func:`resimulate`: integrates an optimum's controls with adaptive RK and reports the defect
  against the optimiser's final state;
* :func:`climb_best`: the robust study solver, a V0 scan (J(V0) is flat and multimodal, §3.4)
  with cold, warm (nested-problem) and neighbouring-V0 starts; :func:`climb_nested` chains
  nested problems so the undershoot is monotone in α_max and T/W by construction;
  :func:`undershoot_vs_start_speed` its J(V0) table;
* :func:`vary_start_speed`: Fig. 3.8, an optimum's open-loop controls flown from scaled V0.

Failures never raise: every result carries the solver status, iteration count, wall time
and the constraint violation.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp
from scipy.interpolate import PchipInterpolator
from scipy.optimize import dual_annealing, minimize

from perchpipe.aero import stall

FloatArray = NDArray[np.float64]


def _smooth_stall() -> stall.StallModel:
    return stall.StallModel(p0_form="smooth")


@dataclass(frozen=True)
class PointMassAero:
    """Attached polar C_L = C_Lα (α − α0), C_D = C_D0 + K C_L², blended with flat-plate flow."""

    lift_slope_per_rad: float = 4.3
    alpha_zero_lift_rad: float = float(np.radians(-2.9))
    cd0: float = 0.012
    induced_factor: float = 0.06
    stall_model: stall.StallModel = field(default_factory=_smooth_stall)

    def coefficients(self, alpha: Any, xp: Any = stall.NUMPY) -> tuple[Any, Any]:
        cl_att = self.lift_slope_per_rad * (alpha - self.alpha_zero_lift_rad)
        cd_att = self.cd0 + self.induced_factor * cl_att**2
        cl_sep, cd_sep, _ = stall.separated_coefficients(alpha, self.stall_model, xp)
        p = stall.steady_mixing(alpha, self.stall_model, xp)
        return stall.blend(cl_att, cl_sep, p), stall.blend(cd_att, cd_sep, p)


def point_mass_aero(flat_plate: str = "dissertation", **kwargs: Any) -> PointMassAero:
    """Point-mass aero with the smooth mixing function and the chosen flat-plate model."""
    return PointMassAero(stall_model=stall.StallModel(p0_form="smooth", flat_plate=flat_plate), **kwargs)


def point_mass_rhs(state: Any, control: Any, aero: PointMassAero, xp: Any = stall.NUMPY) -> list[Any]:
    """Nondimensional point-mass EOM (spec §3.1): d/dt [V, γ, x, h] for controls [α, T]."""
    V, gamma = state[0], state[1]
    alpha, thrust = control[0], control[1]
    cl, cd = aero.coefficients(alpha, xp)
    return [
        thrust * xp.cos(alpha) - cd * V**2 - xp.sin(gamma),
        thrust * xp.sin(alpha) / V + cl * V - xp.cos(gamma) / V,
        V * xp.cos(gamma),
        V * xp.sin(gamma),
    ]


def steady_glide(alpha: float, aero: PointMassAero) -> tuple[float, float]:
    """Equilibrium glide (T = 0) at constant α: γ = −atan(C_D/C_L), V² = cos γ / C_L."""
    cl, cd = aero.coefficients(alpha)
    gamma = -float(np.arctan2(cd, cl))
    return float(np.sqrt(np.cos(gamma) / cl)), gamma


@dataclass(frozen=True)
class ClimbProblem:
    """Point-mass climb phase: start speed, final speed, α and thrust bounds (nondimensional)."""

    V0: float
    Vf: float = 0.1
    alpha_max_rad: float = float(np.radians(60.0))
    thrust_max: float = 0.0
    aero: PointMassAero = field(default_factory=PointMassAero)
    final_pitch_rad: tuple[float, float] = (0.0, float(np.pi / 2))


@dataclass(frozen=True)
class TrajectoryResult:
    """One optimum: time histories, cost, solver record (status never hidden).

    ``t``, ``states`` and ``controls`` are the optimiser's own samples (collocation: mesh
    points and Hermite–Simpson midpoints interleaved; shooting: a dense RK45 output).
    ``control_fn(t) -> (α, T)`` is the control history the optimiser actually assumed
    (piecewise quadratic for Hermite–Simpson, PCHIP for shooting).
    """

    method: str
    success: bool
    status: str
    undershoot: float
    t_final: float
    t: FloatArray
    states: FloatArray  # (n, 4): V, γ, x, h with the perch at (0, 0)
    controls: FloatArray  # (n, 2): α, T
    iterations: int
    wall_time_s: float
    constraint_violation: float
    control_fn: Callable[[float], tuple[float, float]] | None = field(default=None, repr=False, compare=False)
    extra: Mapping[str, Any] = field(default_factory=dict)


#: upper bound of a point-mass phase's duration (√(l/g)); an optimum that reaches it (a
#: near-stall "hover") depends on this bound, and the study flags it (``t_final_at_bound``)
T_FINAL_MAX = 50.0

SOLVED = ("Solve_Succeeded", "Solved_To_Acceptable_Level")


@dataclass(frozen=True)
class SolverRecord:
    """What IPOPT did: status, iterations, wall time, largest constraint violation."""

    status: str
    iterations: int
    wall_time_s: float
    violation: float

    @property
    def ok(self) -> bool:
        return self.status in SOLVED


def solve_opti(opti: Any) -> tuple[Any, SolverRecord]:
    """Solve a CasADi ``Opti`` without raising: a failed solve returns IPOPT's last iterate
    (``opti.debug``) and its status, with the violation max(lbg − g, g − ubg, 0)."""
    start = time.perf_counter()
    try:
        sol = opti.solve()
    except RuntimeError:
        sol = opti.debug
    wall = time.perf_counter() - start
    stats = opti.stats()
    g = np.array(sol.value(opti.g)).ravel()
    lbg, ubg = np.array(sol.value(opti.lbg)).ravel(), np.array(sol.value(opti.ubg)).ravel()
    violation = float(np.max(np.maximum(lbg - g, 0.0) + np.maximum(g - ubg, 0.0), initial=0.0))
    return sol, SolverRecord(
        str(stats.get("return_status", "unknown")), int(stats.get("iter_count", -1)), wall, violation
    )


def graded_mesh(n_intervals: int, grading: float) -> FloatArray:
    """Normalised mesh τ_k ∈ [0, 1], refined toward τ = 1: τ = (1−g) s + g (1 − (1−s)²).

    The last interval is (1−g)/(1+g) times the first (g = 0: uniform).
    """
    if not 0.0 <= grading < 1.0:
        raise ValueError("grading must be in [0, 1)")
    s = np.linspace(0.0, 1.0, n_intervals + 1)
    return (1.0 - grading) * s + grading * (1.0 - (1.0 - s) ** 2)


def _hermite_simpson_control_fn(t_nodes: FloatArray, u_nodes: FloatArray, u_mid: FloatArray):
    """Piecewise-quadratic control through (u_k, u_{k+1/2}, u_{k+1}) on each interval."""

    def fn(t: float) -> tuple[float, float]:
        k = int(np.clip(np.searchsorted(t_nodes, t, side="right") - 1, 0, t_nodes.size - 2))
        hk = t_nodes[k + 1] - t_nodes[k]
        s = (t - t_nodes[k]) / hk
        u = (
            (2 * (s - 0.5) * (s - 1)) * u_nodes[k]
            + (-4 * s * (s - 1)) * u_mid[k]
            + (2 * s * (s - 0.5)) * u_nodes[k + 1]
        )
        return float(u[0]), float(u[1])

    return fn


class _Collocation:
    """Hermite–Simpson NLP built once; V0 and V_f are parameters so a V0 scan or a continuation
    re-uses the solver (the NLP is otherwise that of ``problem``)."""

    def __init__(
        self,
        problem: ClimbProblem,
        n_intervals: int,
        grading: float,
        ipopt_options: Mapping[str, Any] | None,
        smoothing: float = 0.0,
    ):
        import casadi as ca

        self.ca, self.problem, self.N = ca, problem, n_intervals
        self.grading, self.smoothing = grading, smoothing
        self.tau = graded_mesh(n_intervals, grading)
        dtau = np.diff(self.tau)
        xp = stall.CASADI
        N = n_intervals
        with_thrust = problem.thrust_max > 0
        opti = ca.Opti()
        X, Xm = opti.variable(4, N + 1), opti.variable(4, N)
        # controls continuous and piecewise linear (midpoint value = mean of the ends): a
        # midpoint control free of the mesh values is only weakly determined and chatters
        A = opti.variable(1, N + 1)
        T = opti.variable(1, N + 1) if with_thrust else ca.DM.zeros(1, N + 1)
        Am, Tm = 0.5 * (A[:, :N] + A[:, 1:]), 0.5 * (T[:, :N] + T[:, 1:])
        tf = opti.variable()
        Vf, V0 = opti.parameter(), opti.parameter()

        xs, us = ca.MX.sym("x", 4), ca.MX.sym("u", 2)
        f = ca.Function("f", [xs, us], [ca.vertcat(*point_mass_rhs(xs, us, problem.aero, xp))])
        Uall = ca.vertcat(A, T)
        Umall = ca.vertcat(Am, Tm)
        F = f.map(N + 1)(X, Uall)
        Fm = f.map(N)(Xm, Umall)
        H = ca.repmat(ca.DM(dtau).T, 4, 1) * tf
        Fk, Fk1 = F[:, :N], F[:, 1:]
        opti.subject_to(Xm == 0.5 * (X[:, :N] + X[:, 1:]) + H / 8 * (Fk - Fk1))
        opti.subject_to(X[:, 1:] == X[:, :N] + H / 6 * (Fk + 4 * Fm + Fk1))
        amax = problem.alpha_max_rad
        opti.subject_to(opti.bounded(-amax, A, amax))
        if with_thrust:
            opti.subject_to(opti.bounded(0.0, T, problem.thrust_max))
        vmin = 0.25 * min(problem.Vf, 0.1)
        opti.subject_to(opti.bounded(vmin, X[0, :], 10.0))
        opti.subject_to(opti.bounded(vmin, Xm[0, :], 10.0))
        opti.subject_to(X[:, 0] == ca.vertcat(V0, 0.0, 0.0, 0.0))
        opti.subject_to(X[0, N] == Vf)
        opti.subject_to(opti.bounded(problem.final_pitch_rad[0], A[0, N] + X[1, N], problem.final_pitch_rad[1]))
        opti.subject_to(X[3, 1:] >= 0.0)  # the start is the lowest point
        opti.subject_to(opti.bounded(0.05, tf, T_FINAL_MAX))
        # ε ∫ (dα/dτ)² dτ: the stall polar is non-convex in (C_L, C_D), so without it the
        # optimum chatters between high-lift and high-drag α (a relaxed control) and direct
        # transcriptions return mesh-dependent spikes. ε is small (see ``control_smoothing``).
        dA = A[:, 1:] - A[:, :N]
        self.penalty = smoothing * ca.sum2(dA**2 / ca.DM(dtau).T)
        opti.minimize(X[3, N] + self.penalty)
        options = {
            "expand": True,
            "print_time": False,
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "ipopt.max_iter": 1000,
            "ipopt.tol": 1e-9,
            "ipopt.acceptable_tol": 1e-7,
            **(ipopt_options or {}),
        }
        opti.solver("ipopt", options)
        self.opti, self.X, self.Xm, self.A, self.Am, self.T, self.Tm, self.tf, self.Vf = (
            opti,
            X,
            Xm,
            A,
            Am,
            T,
            Tm,
            tf,
            Vf,
        )
        self.V0 = V0
        self.with_thrust = with_thrust

    def set_initial(self, tau_g: FloatArray, states_g: FloatArray, controls_g: FloatArray, tf_g: float) -> None:
        taum = 0.5 * (self.tau[:-1] + self.tau[1:])
        for var, grid in ((self.X, self.tau), (self.Xm, taum)):
            self.opti.set_initial(var, np.array([np.interp(grid, tau_g, states_g[:, i]) for i in range(4)]))
        self.opti.set_initial(self.A, np.interp(self.tau, tau_g, controls_g[:, 0])[None, :])
        if self.with_thrust:
            self.opti.set_initial(self.T, np.interp(self.tau, tau_g, controls_g[:, 1])[None, :])
        self.opti.set_initial(self.tf, tf_g)

    def initial_point(self, Vf: float, V0: float) -> tuple[float, float]:
        """(objective, constraint violation) of the current initial guess, without solving."""
        opti = self.opti
        opti.set_value(self.Vf, Vf)
        opti.set_value(self.V0, V0)
        at = opti.initial() + opti.value_parameters()
        g = np.array(opti.value(opti.g, at), dtype=float).ravel()
        lbg = np.array(opti.value(opti.lbg, at), dtype=float).ravel()
        ubg = np.array(opti.value(opti.ubg, at), dtype=float).ravel()
        violation = float(np.max(np.maximum(lbg - g, 0.0) + np.maximum(g - ubg, 0.0), initial=0.0))
        return float(opti.value(opti.f, at)), violation

    def solve(self, Vf: float, V0: float | None = None) -> dict[str, Any]:
        self.opti.set_value(self.Vf, Vf)
        self.opti.set_value(self.V0, self.problem.V0 if V0 is None else V0)
        sol, rec = solve_opti(self.opti)
        val = lambda v: np.atleast_2d(np.array(sol.value(v), dtype=float))  # noqa: E731
        out = {
            "status": rec.status,
            "iterations": rec.iterations,
            "wall": rec.wall_time_s,
            "violation": rec.violation,
            "X": val(self.X),
            "Xm": val(self.Xm),
            "A": val(self.A),
            "tf": float(sol.value(self.tf)),
            "Vf": Vf,
            "penalty": float(sol.value(self.penalty)),
        }
        out["T"] = val(self.T) if self.with_thrust else np.zeros((1, self.N + 1))
        out["Am"] = 0.5 * (out["A"][:, :-1] + out["A"][:, 1:])
        out["Tm"] = 0.5 * (out["T"][:, :-1] + out["T"][:, 1:])
        out["ok"] = rec.ok
        return out

    def interleaved(self, s: dict[str, Any]) -> tuple[FloatArray, FloatArray, FloatArray]:
        N = self.N
        tau2 = np.empty(2 * N + 1)
        tau2[0::2], tau2[1::2] = self.tau, 0.5 * (self.tau[:-1] + self.tau[1:])
        states = np.empty((2 * N + 1, 4))
        states[0::2], states[1::2] = s["X"].T, s["Xm"].T
        controls = np.empty((2 * N + 1, 2))
        controls[0::2, 0], controls[1::2, 0] = s["A"].ravel(), s["Am"].ravel()
        controls[0::2, 1], controls[1::2, 1] = s["T"].ravel(), s["Tm"].ravel()
        return tau2, states, controls


def _cold_guesses(
    problem: ClimbProblem, Vf: float, n: int = 201, n_laws: int = 3
) -> list[tuple[str, FloatArray, FloatArray, FloatArray, float]]:
    """Initial guesses (label, τ, states, controls, t_f) from simulating simple feedback laws
    (T = T_max/2), stopped at V = V_f.

    Pull up at the α of maximum C_L, then either (a) hold γ ≈ 85° with
    α = α_0L + 3 (γ_ref − γ) (a near-vertical zero-lift climb that bleeds speed), or (b) switch
    to α_max (maximum drag) once γ first passes 30° or 50° (latched). The optimum has (b)'s shape (high lift,
    then high drag, spec §3.5) but (a) is the guess that stays feasible at small V_f.
    """
    aero, amax = problem.aero, problem.alpha_max_rad
    grid = np.linspace(-amax, amax, 481)
    a_star = float(grid[np.argmax(aero.coefficients(grid)[0])])
    a_zero = float(np.clip(aero.alpha_zero_lift_rad, -amax, amax))
    thrust = 0.5 * problem.thrust_max
    g_ref = np.radians(85.0)

    def hold(x):
        return float(np.clip(a_zero + 3.0 * (g_ref - x[1]), -amax, a_star)), thrust

    def high_lift(x):
        return a_star, thrust

    def high_drag(x):
        return amax, thrust

    stop = lambda t, x: x[0] - Vf  # noqa: E731
    stop.terminal = True

    def simulate(law, then=None, g_sw=0.0):
        """``law`` until V = V_f, or (with ``then``) until γ first reaches ``g_sw``, then ``then``.
        The switch is latched (an event and a second integration): a state-dependent switch
        chatters where γ re-crosses g_sw and RK45 grinds through it."""
        events = [stop]
        if then is not None:
            sw = lambda t, x: x[1] - g_sw  # noqa: E731
            sw.terminal, sw.direction = True, 1.0
            events.append(sw)
        opts = {"rtol": 1e-8, "atol": 1e-10, "dense_output": True}
        pieces = [
            (
                solve_ivp(
                    lambda t, x: point_mass_rhs(x, law(x), aero),
                    (0.0, 20.0),
                    [problem.V0, 0.0, 0.0, 0.0],
                    events=events,
                    **opts,
                ),
                law,
            )
        ]
        first = pieces[0][0]
        if then is not None and first.t_events[1].size and first.t[-1] < 20.0:
            pieces.append(
                (
                    solve_ivp(
                        lambda t, x: point_mass_rhs(x, then(x), aero),
                        (first.t[-1], 20.0),
                        first.y[:, -1],
                        events=stop,
                        **opts,
                    ),
                    then,
                )
            )
        tf = float(pieces[-1][0].t[-1])
        t = np.linspace(0.0, 1.0, n) * tf
        k = (t > first.t[-1]).astype(int) if len(pieces) > 1 else np.zeros(n, dtype=int)
        states = np.where(
            k[:, None] == 0,
            first.sol(np.minimum(t, first.t[-1])).T,
            pieces[-1][0].sol(np.maximum(t, pieces[-1][0].t[0])).T,
        )
        controls = np.array([pieces[ki][1](x) for ki, x in zip(k, states)])
        return t / tf, states, controls, tf

    laws = (
        ("hold", lambda: simulate(hold)),
        ("switch30", lambda: simulate(high_lift, high_drag, np.radians(30.0))),
        ("switch50", lambda: simulate(high_lift, high_drag, np.radians(50.0))),
    )
    return [(label, *make()) for label, make in laws[:n_laws]]


def climb_collocation(
    problem: ClimbProblem,
    *,
    n_intervals: int = 60,
    mesh_grading: float = 0.5,
    guess: TrajectoryResult | None = None,
    control_smoothing: float = 1e-3,
    n_starts: int = 1,
    ipopt_options: Mapping[str, Any] | None = None,
) -> TrajectoryResult:
    """Hermite–Simpson collocation of the climb phase (CasADi Opti + IPOPT, exact Hessian, free t_f).

    Mesh graded toward the final low-speed flare (:func:`graded_mesh`); controls piecewise
    linear. Cost: climb height h(t_f) + ε ∫ (dα/dτ)² dτ with ε = ``control_smoothing`` (the
    undershoot is reported without the penalty, the penalty in ``extra``). The NLP is built
    once; without ``guess`` it is solved from the first ``n_starts`` simulated feedback-law
    guesses of :func:`_cold_guesses` (the problem is multimodal) and the best converged optimum
    is returned; iterations and wall time are summed over the starts (``extra["starts"]``).
    A failure never raises: the result carries IPOPT's status.
    """
    start = time.perf_counter()
    nlp = _Collocation(problem, n_intervals, mesh_grading, ipopt_options, control_smoothing)
    build = time.perf_counter() - start
    inits = (
        [_init_from(guess)]
        if guess is not None
        else [g[1:] for g in _cold_guesses(problem, problem.Vf, n_laws=n_starts)]
    )
    runs: list[dict[str, Any]] = []
    for init in inits:
        nlp.set_initial(*init)
        runs.append(nlp.solve(problem.Vf))
    ok = [r for r in runs if r["ok"]]
    s = min(ok, key=lambda r: r["X"][3, -1] + r["penalty"]) if ok else min(runs, key=lambda r: r["violation"])
    return _collocation_result(nlp, s, runs, wall=time.perf_counter() - start, build=build)


def _init_from(guess: TrajectoryResult) -> tuple[FloatArray, FloatArray, FloatArray, float]:
    """A collocation initial guess (τ, states from (0, 0), controls, t_f) from an optimum."""
    return guess.t / guess.t_final, guess.states - np.r_[0.0, 0.0, guess.states[0, 2:]], guess.controls, guess.t_final


def _collocation_result(
    nlp: _Collocation,
    s: Mapping[str, Any],
    runs: Sequence[Mapping[str, Any]],
    *,
    wall: float,
    build: float,
    extra: Mapping[str, Any] | None = None,
) -> TrajectoryResult:
    """The :class:`TrajectoryResult` of run ``s`` of ``nlp`` (iterations summed over ``runs``)."""
    tau2, states, controls = nlp.interleaved(s)
    t = tau2 * s["tf"]
    ctrl_fn = _hermite_simpson_control_fn(
        nlp.tau * s["tf"], np.vstack([s["A"], s["T"]]).T, np.vstack([s["Am"], s["Tm"]]).T
    )
    climb = float(states[-1, 3])
    states = states - np.array([0.0, 0.0, states[-1, 2], states[-1, 3]])
    return TrajectoryResult(
        method="collocation",
        success=bool(s["ok"]),
        status=s["status"],
        undershoot=climb,
        t_final=s["tf"],
        t=t,
        states=states,
        controls=controls,
        iterations=int(sum(r["iterations"] for r in runs)),
        wall_time_s=wall,
        constraint_violation=s["violation"],
        control_fn=ctrl_fn,
        extra={
            "n_intervals": nlp.N,
            "mesh_grading": nlp.grading,
            "build_time_s": build,
            "control_smoothing": nlp.smoothing,
            "smoothing_penalty": s["penalty"],
            "objective": climb + s["penalty"],
            "transcription": "hermite-simpson, piecewise-linear controls",
            "starts": [
                {
                    "status": r["status"],
                    "iterations": r["iterations"],
                    "wall_time_s": r["wall"],
                    "climb": float(r["X"][3, -1]),
                    "penalty": r["penalty"],
                }
                for r in runs
            ],
            **(extra or {}),
        },
    )


def _simulate(
    problem: ClimbProblem,
    t_final: float,
    control_fn,
    *,
    rtol: float = 1e-10,
    atol: float | None = None,
    method: str = "RK45",
    dense: bool = False,
    t_eval: FloatArray | None = None,
):
    """Integrate the EOM from (V0, 0, 0, 0) under ``control_fn(t) -> (α, T)``; stops if V → 0."""
    aero = problem.aero

    def rhs(t, x):
        return point_mass_rhs(x, control_fn(t), aero)

    stop = lambda t, x: x[0] - 1e-4  # noqa: E731  V -> 0: the model is singular there
    stop.terminal = True
    return solve_ivp(
        rhs,
        (0.0, t_final),
        [problem.V0, 0.0, 0.0, 0.0],
        method=method,
        rtol=rtol,
        atol=rtol * 1e-2 if atol is None else atol,
        events=stop,
        dense_output=dense,
        t_eval=t_eval,
    )


def _pchip_controls(tau_nodes: FloatArray, tf: float, alpha: FloatArray, thrust: FloatArray):
    a = PchipInterpolator(tau_nodes * tf, alpha)
    T = PchipInterpolator(tau_nodes * tf, thrust)
    return lambda t: (float(a(t)), float(T(t)))  # noqa: E731


def climb_shooting(
    problem: ClimbProblem,
    *,
    n_nodes: int = 16,
    node_grading: float = 0.5,
    guess: TrajectoryResult | None = None,
    annealing: bool = False,
    seed: int = 0,
    annealing_maxiter: int = 50,
    rtol: float = 1e-10,
    fd_step: float = 1e-6,
    n_path: int = 20,
    maxiter: int = 200,
    control_smoothing: float = 1e-3,
) -> TrajectoryResult:
    """Direct single shooting (the dissertation's method): PCHIP controls, [SA +] SLSQP, RK45.

    Decision vector z = [t_f, α nodes (, T nodes)] on normalised time τ = t/t_f, nodes graded
    toward the end like the collocation mesh. Cost: h(t_f) + ε ∫ (dα/dτ)² dτ, the same
    regularised objective as :func:`climb_collocation` (ε = ``control_smoothing``). Range bounds are node bounds (PCHIP does not
    overshoot its data). Constraints: V(t_f) = V_f, θ(t_f) ∈ bounds, h ≥ 0 on ``n_path``
    points. Gradients: forward differences of one RK45 run per component (step ``fd_step``,
    tolerance ``rtol``). Without ``guess`` a constant-α guess is used; ``annealing`` runs
    ``dual_annealing`` on a penalty form first (seeded).
    """
    tau = graded_mesh(n_nodes - 1, node_grading)
    amax, tmax = problem.alpha_max_rad, problem.thrust_max
    with_thrust = tmax > 0
    tau_path = np.linspace(0.0, 1.0, n_path + 2)[1:-1]
    tau_quad = np.linspace(0.0, 1.0, 4001)

    def smoothing_penalty(alpha):
        d = PchipInterpolator(tau, alpha).derivative()(tau_quad)
        return control_smoothing * float(np.trapezoid(d**2, tau_quad))

    def unpack(z):
        alpha = z[1 : 1 + n_nodes]
        thrust = z[1 + n_nodes :] if with_thrust else np.zeros(n_nodes)
        return z[0], alpha, thrust

    def outputs(z) -> FloatArray:
        """[h_f, V_f − V_f*, θ_f − lo, hi − θ_f, h(path)...]; a run that stops early is penalised."""
        tf, alpha, thrust = unpack(z)
        sol = _simulate(
            problem, tf, _pchip_controls(tau, tf, alpha, thrust), rtol=rtol, t_eval=np.append(tau_path * tf, tf)
        )
        if sol.status != 0 or sol.t.size < n_path + 1:
            return np.concatenate([[10.0, -1.0, -1.0, -1.0], -np.ones(n_path)])
        xf = sol.y[:, -1]
        theta = alpha[-1] + xf[1]
        lo, hi = problem.final_pitch_rad
        return np.concatenate(
            [[xf[3] + smoothing_penalty(alpha), xf[0] - problem.Vf, theta - lo, hi - theta], sol.y[3, :-1]]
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
                step = fd_step * max(1.0, abs(z[j]))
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
            a_nodes, t_nodes = np.interp(tau, tg, guess.controls[:, 0]), np.interp(tau, tg, guess.controls[:, 1])
        z0 = np.concatenate([[guess.t_final], a_nodes] + ([t_nodes] if with_thrust else []))
    else:
        z0 = np.concatenate(
            [[1.5], np.full(n_nodes, min(np.radians(15.0), amax))]
            + ([np.full(n_nodes, 0.5 * tmax)] if with_thrust else [])
        )
    z0 = np.clip(z0, [b[0] for b in bounds], [b[1] for b in bounds])
    start = time.perf_counter()
    nit = 0
    if annealing:

        def penalty(z):
            f = outputs(z)
            return f[0] + 100.0 * (abs(f[1]) + np.sum(np.maximum(-f[2:], 0.0)))

        sa = dual_annealing(penalty, bounds, x0=z0, seed=seed, maxiter=annealing_maxiter, no_local_search=True)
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
        options={"maxiter": maxiter, "ftol": 1e-12},
    )
    wall = time.perf_counter() - start
    tf, alpha, thrust = unpack(res.x)
    ctrl = _pchip_controls(tau, tf, alpha, thrust)
    sol = _simulate(problem, tf, ctrl, rtol=rtol, t_eval=np.linspace(0.0, tf, 201))
    states = sol.y.T.copy()
    climb = float(states[-1, 3])
    states[:, 2] -= states[-1, 2]
    states[:, 3] -= states[-1, 3]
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
            "node_grading": node_grading,
            "control_smoothing": control_smoothing,
            "smoothing_penalty": smoothing_penalty(alpha),
            "objective": climb + smoothing_penalty(alpha),
            "tau_nodes": tau,
            "alpha_nodes": alpha,
            "thrust_nodes": thrust,
            "annealing": annealing,
            "seed": seed,
            "rtol": rtol,
        },
    )


@dataclass(frozen=True)
class Resimulation:
    """Re-integration of an optimum's controls from its initial state."""

    final_state: FloatArray  # re-simulated V, γ, Δx, Δh at t_f (Δ: relative to the start)
    optimizer_final_state: FloatArray  # the optimiser's V, γ, Δx, Δh at t_f
    defect: FloatArray  # |difference| per state
    defect_max: float
    completed: bool  # the integration reached t_f (V stayed positive)


def resimulate(
    problem: ClimbProblem, result: TrajectoryResult, *, rtol: float = 1e-11, method: str = "DOP853"
) -> Resimulation:
    """Integrate the optimum's own control history (``result.control_fn``; linear interpolation
    of the samples if absent) with an adaptive RK method and compare the final state."""
    ctrl = result.control_fn
    if ctrl is None:
        ctrl = lambda t: (
            float(np.interp(t, result.t, result.controls[:, 0])),  # noqa: E731
            float(np.interp(t, result.t, result.controls[:, 1])),
        )
    sol = _simulate(problem, result.t_final, ctrl, rtol=rtol, method=method)
    sim = sol.y[:, -1].copy()
    ref = result.states[-1].copy()
    ref[2:] -= result.states[0, 2:]
    defect = np.abs(sim - ref)
    return Resimulation(
        final_state=sim,
        optimizer_final_state=ref,
        defect=defect,
        defect_max=float(defect.max()),
        completed=bool(sol.status == 0),
    )


#: Columns of the J(V0) table of :func:`climb_best` (one row per start speed).
SCAN_COLUMNS = (
    "V0",
    "undershoot",
    "objective",
    "status",
    "success",
    "t_final",
    "iterations",
    "wall_time_s",
    "constraint_violation",
    "winner",
    "n_candidates",
)
#: Largest constraint violation of a warm start that is kept as a candidate without re-solving.
FEASIBLE_TOL = 1e-7


class ClimbScan(NamedTuple):
    """Result of :func:`climb_best`: the best optimum over the V0 scan, the J(V0) table and the
    best successful optimum at each V0 (the warm starts of a more capable problem)."""

    best: TrajectoryResult
    rows: list[dict[str, Any]]
    optima: dict[float, TrajectoryResult]


def _problem_label(problem: ClimbProblem) -> str:
    return f"alpha_max={np.degrees(problem.alpha_max_rad):g}deg,T/W={problem.thrust_max:g}"


def _start_speed(result: TrajectoryResult) -> float:
    return float(result.states[0, 0])


def climb_best(
    problem: ClimbProblem,
    V0_values: Sequence[float],
    *,
    warm_starts: Sequence[TrajectoryResult] = (),
    n_starts: int = 3,
    neighbours: bool = True,
    n_intervals: int = 60,
    mesh_grading: float = 0.5,
    control_smoothing: float = 1e-3,
    ipopt_options: Mapping[str, Any] | None = None,
) -> ClimbScan:
    """Robust point-mass climb over a scan of start speeds (spec §3.4: J(V0) is flat and multimodal).

    One Hermite–Simpson NLP (:func:`climb_collocation`'s transcription, V0 a parameter) is
    built once and, at every V0 of ``V0_values``, solved from

    * the first ``n_starts`` cold feedback-law guesses (labels ``cold:hold``, ``cold:switch30``,
      ``cold:switch50``);
    * every warm start whose start speed is that V0 (``warm:<its problem>``). A warm start is
      typically the optimum of a *nested*, less capable problem (smaller α_max or T_max at the
      same V0 and V_f, same mesh): a feasible point of this one. If it is feasible here
      (violation ≤ :data:`FEASIBLE_TOL`) it is also kept as a candidate as it is
      (``warm:<its problem>:as-is``), so the result is never worse than the nested optimum;
    * with ``neighbours``, the optimum of the neighbouring V0 of the scan when that one is lower
      (``neighbour:V0=…``; one forward then one backward sweep, so a better basin propagates).

    At each V0 the successful candidate (IPOPT converged, or a feasible warm start) with the
    least undershoot (eq. 9; the smoothing penalty only regularises) is kept. Returns the best
    over the scan, the table (columns :data:`SCAN_COLUMNS`, in scan order) and the per-V0
    optima. Deterministic: fixed guesses, fixed order. Never raises on a failed solve; if no V0
    converges, ``best`` is the candidate of least constraint violation with its status.
    """
    V0s = [float(v) for v in V0_values]
    if not V0s:
        raise ValueError("climb_best: V0_values is empty")
    if len(set(V0s)) != len(V0s):
        raise ValueError(f"climb_best: repeated start speeds in {V0s}")
    if min(V0s) <= problem.Vf:
        raise ValueError(f"climb_best: start speeds {V0s} must exceed the final speed {problem.Vf}")
    warm_at: dict[float, list[TrajectoryResult]] = {V0: [] for V0 in V0s}
    for w in warm_starts:
        match = [V0 for V0 in V0s if np.isclose(_start_speed(w), V0, rtol=0.0, atol=1e-9)]
        if not match:
            raise ValueError(f"climb_best: warm start with V0 = {_start_speed(w):g} matches no start speed of {V0s}")
        warm_at[match[0]].append(w)
    start = time.perf_counter()
    nlp = _Collocation(problem, n_intervals, mesh_grading, ipopt_options, control_smoothing)
    build = time.perf_counter() - start
    label = _problem_label(problem)
    # per V0: every candidate as (winner label, run dict); a run dict is _Collocation.solve's
    cands: dict[float, list[tuple[str, dict[str, Any]]]] = {V0: [] for V0 in V0s}
    best_run: dict[float, tuple[str, dict[str, Any]] | None] = {}

    def run(V0: float, name: str, init: tuple[FloatArray, FloatArray, FloatArray, float]) -> dict[str, Any]:
        nlp.set_initial(*init)
        r = nlp.solve(problem.Vf, V0)
        cands[V0].append((name, r))
        return r

    def pick(V0: float) -> tuple[str, dict[str, Any]] | None:
        ok = [c for c in cands[V0] if c[1]["ok"]]
        return min(ok, key=lambda c: (c[1]["X"][3, -1], c[1]["penalty"])) if ok else None

    for V0 in V0s:
        p = replace(problem, V0=V0)
        for name, *init in _cold_guesses(p, p.Vf, n_laws=n_starts):
            run(V0, f"cold:{name}", tuple(init))
        for w in warm_at[V0]:
            wl = w.extra.get("problem", "?")
            init = _init_from(w)
            nlp.set_initial(*init)
            objective, violation = nlp.initial_point(problem.Vf, V0)
            in_bounds = np.all(np.abs(w.controls[:, 0]) <= problem.alpha_max_rad + FEASIBLE_TOL) and np.all(
                w.controls[:, 1] <= problem.thrust_max + FEASIBLE_TOL
            )
            same_mesh = (
                w.method == "collocation"
                and w.extra.get("n_intervals") == nlp.N
                and w.extra.get("mesh_grading") == nlp.grading
                and w.states.shape[0] == 2 * nlp.N + 1
            )
            if w.success and same_mesh and in_bounds and violation <= FEASIBLE_TOL:  # feasible here: kept as it is
                cands[V0].append((f"warm:{wl}:as-is", _run_from_result(w, nlp, objective, violation)))
            run(V0, f"warm:{wl}", init)
        best_run[V0] = pick(V0)
    if neighbours and len(V0s) > 1:
        order = sorted(V0s)
        for sweep in (order, order[::-1]):
            for prev, V0 in zip(sweep[:-1], sweep[1:]):
                bp, b = best_run[prev], best_run[V0]
                if bp is not None and (b is None or bp[1]["X"][3, -1] < b[1]["X"][3, -1]):
                    g = _collocation_result(nlp, bp[1], [bp[1]], wall=0.0, build=0.0)
                    run(V0, f"neighbour:V0={prev:g}", _init_from(g))
                    best_run[V0] = pick(V0)
    optima: dict[float, TrajectoryResult] = {}
    rows: list[dict[str, Any]] = []
    for V0 in V0s:
        c = best_run[V0] or min(cands[V0], key=lambda c: c[1]["violation"])
        runs = [r for _, r in cands[V0]]
        res = _collocation_result(
            nlp,
            c[1],
            runs,
            wall=float(sum(r["wall"] for r in runs)),
            build=build,
            extra={"problem": label, "winner": c[0], "V0": V0},
        )
        res = replace(res, success=best_run[V0] is not None)
        if res.success:
            optima[V0] = res
        rows.append(
            {
                "V0": V0,
                "undershoot": res.undershoot,
                "objective": res.extra["objective"],
                "status": res.status,
                "success": res.success,
                "t_final": res.t_final,
                "iterations": res.iterations,
                "wall_time_s": res.wall_time_s,
                "constraint_violation": res.constraint_violation,
                "winner": c[0],
                "n_candidates": len(runs),
            }
        )
        cands[V0] = [(n, r) for n, r in cands[V0] if r is c[1]]  # free the losers
    ok_rows = [r for r in rows if r["success"]]
    if ok_rows:
        best = optima[min(ok_rows, key=lambda r: r["undershoot"])["V0"]]
    else:
        V0 = min(rows, key=lambda r: r["constraint_violation"])["V0"]
        c = min(cands[V0], key=lambda c: c[1]["violation"])
        best = _collocation_result(
            nlp, c[1], [c[1]], wall=0.0, build=build, extra={"problem": label, "winner": c[0], "V0": V0}
        )
    best = replace(
        best,
        wall_time_s=time.perf_counter() - start,
        extra={**best.extra, "scan_wall_time_s": time.perf_counter() - start},
    )
    return ClimbScan(best, rows, optima)


def _run_from_result(w: TrajectoryResult, nlp: _Collocation, objective: float, violation: float) -> dict[str, Any]:
    """A feasible warm start on the same mesh as a run dict of ``nlp`` (no solve: its own values)."""
    N = nlp.N
    X, Xm = w.states[0::2].T.copy(), w.states[1::2].T.copy()
    X[2:] -= w.states[0, 2:, None]
    Xm[2:] -= w.states[0, 2:, None]
    A, T = w.controls[0::2, 0][None, :], w.controls[0::2, 1][None, :]
    return {
        "status": w.status,
        "iterations": 0,
        "wall": 0.0,
        "violation": violation,
        "X": X,
        "Xm": Xm,
        "A": A,
        "T": T,
        "Am": 0.5 * (A[:, :-1] + A[:, 1:]),
        "Tm": 0.5 * (T[:, :-1] + T[:, 1:]),
        "tf": w.t_final,
        "Vf": nlp.problem.Vf,
        "penalty": objective - float(X[3, N]),
        "ok": True,
    }


def climb_nested(problems: Sequence[ClimbProblem], V0_values: Sequence[float], **kwargs: Any) -> list[ClimbScan]:
    """:func:`climb_best` on nested problems, least capable first, each fed the optima of the one before.

    ``problems`` must share aero, V_f and final-pitch bounds, with α_max and T_max
    non-decreasing (then every feasible trajectory of a problem is feasible for the next, spec
    §3.4/§3.5: larger α_max or T/W cannot increase the undershoot). Each level is warm-started
    from the previous level's per-V0 optima, kept as candidates when feasible, so the scan
    optima are monotone (non-increasing undershoot) by construction. ``kwargs`` go to
    :func:`climb_best` (``warm_starts`` only to the first level). Returns one scan per level.
    """
    problems = list(problems)
    if not problems:
        raise ValueError("climb_nested: no problems")
    for a, b in zip(problems[:-1], problems[1:]):
        same = a.aero == b.aero and a.Vf == b.Vf and a.final_pitch_rad == b.final_pitch_rad
        if not same or b.alpha_max_rad < a.alpha_max_rad or b.thrust_max < a.thrust_max:
            raise ValueError(
                f"climb_nested: {_problem_label(b)} does not contain {_problem_label(a)} "
                "(same aero, V_f and pitch bounds, α_max and T_max non-decreasing required)"
            )
    warm = list(kwargs.pop("warm_starts", ()))
    scans: list[ClimbScan] = []
    for p in problems:
        scan = climb_best(p, V0_values, warm_starts=warm, **kwargs)
        scans.append(scan)
        warm = list(scan.optima.values())
    return scans


def undershoot_vs_start_speed(problem: ClimbProblem, V0_values: Sequence[float], **kwargs: Any) -> list[dict[str, Any]]:
    """Table of the optimal climb undershoot J(V0) (spec §3.4: V0 is swept rather than freed):
    the rows of :func:`climb_best` (columns :data:`SCAN_COLUMNS`)."""
    return climb_best(problem, V0_values, **kwargs).rows


@dataclass(frozen=True)
class OpenLoopRun:
    """One open-loop re-run of an optimum's controls from a scaled start speed (Fig. 3.8).

    ``states`` (n, 4): V, γ, x, h in the optimum's frame (the perch at (0, 0), the same start
    point); ``end`` is ``"V=0"`` (the speed fell to ``V_stop``) or ``"time cap"``;
    ``state_at_t_final`` is the state at the optimum's t_f (NaN if the run ended before it);
    ``i_min_speed`` the sample of least speed.
    """

    factor: float
    V0: float
    t: FloatArray
    states: FloatArray
    end: str
    state_at_t_final: FloatArray
    i_min_speed: int


def vary_start_speed(
    problem: ClimbProblem,
    result: TrajectoryResult,
    factors: Sequence[float] = (0.9, 1.0, 1.1),
    *,
    t_cap_factor: float = 1.6,
    V_stop: float = 1e-3,
    rtol: float = 1e-10,
    n_samples: int = 400,
) -> list[OpenLoopRun]:
    """Fig. 3.8 (spec §3.5): the optimum's open-loop control history α(t), T(t) flown from
    V0 = factor · V* (V* the optimum's start speed), same start point, γ0 = 0.

    Integrated with RK45 (``rtol``) until V falls to ``V_stop`` (terminal event) or
    t = ``t_cap_factor`` · t_f; after t_f the final control is held. V* (factor 1) retraces the
    optimum to the perch; V0 > V* arrives with energy to spare and overshoots (climbs past the
    perch, loops); V0 < V* runs out of speed short of the perch, stalls and drops.
    """
    if result.t_final <= 0 or not np.all(np.isfinite(result.states[0])):
        raise ValueError("vary_start_speed: the optimum has no valid start state or final time")
    factors = [float(f) for f in factors]
    if not factors or min(factors) <= 0:
        raise ValueError(f"vary_start_speed: factors {factors} must be positive")
    ctrl = result.control_fn
    if ctrl is None:
        ctrl = lambda t: (
            float(np.interp(t, result.t, result.controls[:, 0])),  # noqa: E731
            float(np.interp(t, result.t, result.controls[:, 1])),
        )
    tf = float(result.t_final)
    u_final = ctrl(tf)
    aero = problem.aero

    def rhs(t, x):
        return point_mass_rhs(x, ctrl(t) if t <= tf else u_final, aero)

    stop = lambda t, x: x[0] - V_stop  # noqa: E731
    stop.terminal, stop.direction = True, -1.0
    x0, h0 = float(result.states[0, 2]), float(result.states[0, 3])
    V_star = float(result.states[0, 0])
    runs = []
    for f in factors:
        sol = solve_ivp(
            rhs,
            (0.0, t_cap_factor * tf),
            [f * V_star, 0.0, x0, h0],
            method="RK45",
            rtol=rtol,
            atol=rtol * 1e-2,
            events=stop,
            dense_output=True,
        )
        t_end = float(sol.t[-1])
        t = np.union1d(np.linspace(0.0, t_end, n_samples), [min(tf, t_end)])
        states = sol.sol(t).T
        at_tf = sol.sol(tf) if t_end >= tf else np.full(4, np.nan)
        runs.append(
            OpenLoopRun(
                factor=f,
                V0=f * V_star,
                t=t,
                states=states,
                end="V=0" if sol.status == 1 else "time cap",
                state_at_t_final=np.asarray(at_tf, dtype=float),
                i_min_speed=int(np.argmin(states[:, 0])),
            )
        )
    return runs


def fit_point_mass_aero(alpha_rad: Any, CL: Any, CD: Any, stall_model: stall.StallModel | None = None) -> PointMassAero:
    """The point-mass polar fitted to trimmed aircraft data (least squares):
    C_L = C_Lα (α − α0) and C_D = C_D0 + K C_L², so the point mass flies the aircraft's polar."""
    alpha, CL, CD = (np.asarray(v, dtype=float) for v in (alpha_rad, CL, CD))
    slope, intercept = np.polyfit(alpha, CL, 1)
    K, cd0 = np.polyfit(CL**2, CD, 1)
    return PointMassAero(
        lift_slope_per_rad=float(slope),
        alpha_zero_lift_rad=float(-intercept / slope),
        cd0=float(cd0),
        induced_factor=float(K),
        stall_model=stall_model or _smooth_stall(),
    )


def point_mass_cruise(aero: PointMassAero, alpha_rad: float, thrust_max: float) -> tuple[float, float]:
    """Level flight at α: V and T from V̇ = γ̇ = 0 with γ = 0 (T may exceed ``thrust_max``: the
    cruise is trimmed by definition; a warning-free caller checks it)."""
    cl, cd = aero.coefficients(alpha_rad)
    # T cos α = C_D V²  and  T sin α + C_L V² = 1  ->  V² = 1 / (C_L + C_D tan α)
    V2 = 1.0 / (cl + cd * np.tan(alpha_rad))
    return float(np.sqrt(V2)), float(cd * V2 / np.cos(alpha_rad))


def dive_collocation(
    problem: ClimbProblem,
    cruise_alpha_rad: float,
    *,
    n_intervals: int = 30,
    control_smoothing: float = 1e-3,
    ipopt_options: Mapping[str, Any] | None = None,
    start: str = "trim",
    max_time: float = 4.0,
) -> TrajectoryResult:
    """Point-mass dive phase (spec §3.4): to the climb's start (V = problem.V0, γ = 0) with the
    least altitude change |h_f| (Fig. 3.13), in at most ``max_time``. ``start="cruise"``: from
    level cruise at ``cruise_alpha_rad``; ``"trim"``: from level, unaccelerated flight at any
    speed the thrust holds (V̇ = γ̇ = 0 at γ = 0), reached from cruise by a quasi-steady
    acceleration the dissertation leaves unmodelled (as
    :func:`perchpipe.ocp.optimize_aircraft.perch_joint`). Hermite–Simpson on a uniform mesh,
    piecewise-linear α and T; states start at (0, 0)."""
    if start not in ("trim", "cruise"):
        raise ValueError(f"start must be 'trim' or 'cruise', got {start!r}")
    if problem.thrust_max <= 0.0:
        start = "cruise"  # a glider has no unaccelerated level flight: it starts from the cruise state
    import casadi as ca

    t_start = time.perf_counter()
    aero, N = problem.aero, n_intervals
    Vc, Tc = point_mass_cruise(aero, cruise_alpha_rad, problem.thrust_max)
    opti = ca.Opti()
    X, Xm = opti.variable(4, N + 1), opti.variable(4, N)
    A = opti.variable(1, N + 1)
    T = opti.variable(1, N + 1) if problem.thrust_max > 0 else ca.DM.zeros(1, N + 1)
    tf = opti.variable()
    xs, us = ca.MX.sym("x", 4), ca.MX.sym("u", 2)
    f = ca.Function("f", [xs, us], [ca.vertcat(*point_mass_rhs(xs, us, aero, stall.CASADI))])
    U, Um = ca.vertcat(A, T), 0.5 * (ca.vertcat(A, T)[:, :N] + ca.vertcat(A, T)[:, 1:])
    F, Fm = f.map(N + 1)(X, U), f.map(N)(Xm, Um)
    h = tf / N
    opti.subject_to(Xm == 0.5 * (X[:, :N] + X[:, 1:]) + h / 8 * (F[:, :N] - F[:, 1:]))
    opti.subject_to(X[:, 1:] == X[:, :N] + h / 6 * (F[:, :N] + 4 * Fm + F[:, 1:]))
    opti.subject_to(opti.bounded(-problem.alpha_max_rad, A, problem.alpha_max_rad))
    if problem.thrust_max > 0:
        # the start may hold the cruise's thrust where it exceeds T_max (the cruise is trimmed by
        # definition; below the least thrust of level flight no trim exists otherwise)
        opti.subject_to(opti.bounded(0.0, T[0, 1:], problem.thrust_max))
        opti.subject_to(opti.bounded(0.0, T[0, 0], max(problem.thrust_max, Tc)))
    opti.subject_to(opti.bounded(0.05, X[0, :], 10.0))
    if start == "cruise":
        opti.subject_to(X[:, 0] == ca.vertcat(Vc, 0.0, 0.0, 0.0))
    else:
        opti.subject_to(X[1:, 0] == 0.0)
        opti.subject_to(F[:2, 0] == 0.0)
    opti.subject_to(X[0, N] == problem.V0)
    opti.subject_to(X[1, N] == 0.0)
    opti.subject_to(opti.bounded(0.05, tf, max_time))
    drop = opti.variable()
    opti.subject_to(drop >= X[3, N])
    opti.subject_to(drop >= -X[3, N])
    penalty = control_smoothing * ca.sumsqr(A[:, 1:] - A[:, :N]) * N
    opti.minimize(drop + penalty)
    opti.solver(
        "ipopt",
        {
            "expand": True,
            "print_time": False,
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "ipopt.max_iter": 2000,
            "ipopt.tol": 1e-9,
            **(ipopt_options or {}),
        },
    )
    tau = np.linspace(0.0, 1.0, N + 1)
    tf_g = min(3.0, 0.75 * max_time)
    V_g = Vc + (problem.V0 - Vc) * tau
    opti.set_initial(
        X,
        np.vstack(
            [
                V_g,
                -0.3 * np.sin(np.pi * tau),
                0.5 * (Vc + problem.V0) * tf_g * tau,
                -0.5 * max(problem.V0**2 - Vc**2, 0.0) * tau,
            ]
        ),
    )
    opti.set_initial(
        Xm,
        np.vstack([0.5 * (V_g[:-1] + V_g[1:]), -0.3 * np.sin(np.pi * (tau[:-1] + 0.5 / N)), np.zeros(N), np.zeros(N)]),
    )
    opti.set_initial(A, np.full((1, N + 1), cruise_alpha_rad))
    if problem.thrust_max > 0:
        opti.set_initial(T, np.full((1, N + 1), min(Tc, problem.thrust_max)))
    opti.set_initial(tf, tf_g)
    sol, rec = solve_opti(opti)
    Xv, Xmv = np.array(sol.value(X)), np.array(sol.value(Xm))
    Av = np.atleast_2d(np.array(sol.value(A), dtype=float))
    Tv = np.atleast_2d(np.array(sol.value(T), dtype=float)) if problem.thrust_max > 0 else np.zeros((1, N + 1))
    states = np.empty((2 * N + 1, 4))
    states[0::2], states[1::2] = Xv.T, Xmv.T
    controls = np.empty((2 * N + 1, 2))
    controls[0::2, 0], controls[1::2, 0] = Av.ravel(), 0.5 * (Av[0, :-1] + Av[0, 1:])
    controls[0::2, 1], controls[1::2, 1] = Tv.ravel(), 0.5 * (Tv[0, :-1] + Tv[0, 1:])
    tfv = float(sol.value(tf))
    return TrajectoryResult(
        method="collocation",
        success=rec.ok,
        status=rec.status,
        undershoot=float(abs(Xv[3, -1])),
        t_final=tfv,
        t=np.linspace(0.0, tfv, 2 * N + 1),
        states=states,
        controls=controls,
        iterations=rec.iterations,
        wall_time_s=time.perf_counter() - t_start,
        constraint_violation=rec.violation,
        extra={"phase": "dive", "cruise_speed": Vc, "cruise_thrust": Tc, "n_intervals": N, "start": start},
    )
