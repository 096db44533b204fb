"""The aircraft's phases as collocation phases: bounds of Table 3.1, the dive's start, guesses, climb and dive.

Each phase is one :class:`perchpipe.ocp.transcription.CollocationPhase` on the aircraft's state
and control layouts; the mixing states are transcribed exponentially (:mod:`perchpipe.ocp.mixing`)
unless ``transcription.mixing`` says "hermite-simpson". A small control-smoothing penalty
ε Σ (ΔW/Δτ)² Δτ on the normalised controls regularises the chattering optima of the stall
polar. Every result carries IPOPT's status, iterations, wall time and violation; a failed
solve is returned, never raised.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from perchpipe.aero import stall
from perchpipe.aircraft.loads import AircraftModel
from perchpipe.backend import CASADI
from perchpipe.ocp.aircraft import (
    FLIGHT,
    MIXING_ROWS,
    AircraftProblem,
    AircraftTrajectory,
    CruiseState,
    full_controls,
    mixing_tau1_hat,
    rate_name,
)
from perchpipe.ocp.mixing import ExponentialMixing
from perchpipe.ocp.settings import SolverSettings, TranscriptionSettings
from perchpipe.ocp.solver import SolverRecord, ipopt_options, solve_opti
from perchpipe.ocp.transcription import CollocationPhase

FloatArray = NDArray[np.float64]
Guess = tuple[FloatArray, FloatArray, FloatArray, float]
V, GAMMA, Q, THETA, X, H = FLIGHT.rows("V", "gamma", "q", "theta", "x", "h")
#: δe → θ_t scaling when a conventional optimum seeds a morphing guess: the flap effectiveness 0.6,
#: negative because θ_t (from the boom, leading edge down) lowers the tail's α (α_t = α + θ_b − θ_t − ε)
ELEVATOR_TO_TAIL_INCIDENCE = -0.6
#: least speed of the dive's states (the climb's is half its final speed, at most 0.05)
DIVE_MIN_SPEED = 0.2


def casadi_rhs(model: AircraftModel, problem: AircraftProblem, interpolants: Mapping[str, Any], **kwargs: Any) -> Any:
    """The CasADi Function of the Chapter 3 EOM on the NLP's tables (:mod:`perchpipe.flight.perching`)."""
    from perchpipe.flight import perching

    make = getattr(perching, "casadi_rhs", None) or perching.symbolic_rhs
    return make(model, problem.stall_model, interpolants, **kwargs)


def _tau1_hat(model: AircraftModel, problem: AircraftProblem, transcription: TranscriptionSettings):
    return mixing_tau1_hat(model, problem) if transcription.mixing == "exponential" else None


def _within(opti, expr, bounds: tuple[float, float]):
    """lower <= expr <= upper (``opti.bounded`` takes the expression in the middle)."""
    return opti.bounded(float(bounds[0]), expr, float(bounds[1]))


class Segment:
    """One aircraft phase: its collocation phase, the bounds of Table 3.1 and the smoothing penalty.

    ``vmin`` the least speed, ``tf_max`` the longest duration; the first node's thrust may reach
    ``start_thrust_max`` (the cruise is trimmed by definition, also where its thrust exceeds
    T_max); ``mixing_midpoint``: the exponential mixing defects through the midpoints (the dives)."""

    def __init__(
        self,
        opti: Any,
        rhs: Any,
        problem: AircraftProblem,
        tau: FloatArray,
        vmin: float,
        smoothing: float,
        tau1_hat: FloatArray | None = None,
        tf_max: float = 40.0,
        start_thrust_max: float | None = None,
        mixing_midpoint: bool = False,
    ):
        import casadi as ca

        n_flight = len(FLIGHT)

        def dynamics(Zc, Wc):
            xdot = rhs.map(Zc.shape[1])(Zc[:n_flight, :], full_controls(ca, problem, Zc, Wc))
            return ca.vertcat(xdot, Wc[1:, :])  # the actuator angles integrate their rates

        mixing = None
        if tau1_hat is not None:
            mixing = ExponentialMixing(MIXING_ROWS, V, tuple(float(v) for v in tau1_hat), mixing_midpoint)
        self.phase = ph = CollocationPhase(opti, problem.states, [problem.controls.names], tau, dynamics, mixing=mixing)
        self.problem, self.N, self.nx, self.tau = problem, ph.N, ph.nx, ph.tau
        self.Z, self.Zm, self.W, self.tf, self.F = ph.Z, ph.Zm, ph.W, ph.tf, ph.F
        S, C, N = problem.states, problem.controls, ph.N
        p_rows = slice(MIXING_ROWS[0], MIXING_ROWS[-1] + 1)
        for Zs in (ph.Z, ph.Zm):  # speed, mixing states, angle of attack, actuator ranges (Table 3.1)
            opti.subject_to(opti.bounded(vmin, Zs[V, :], 5.0))
            opti.subject_to(opti.bounded(0.0, Zs[p_rows, :], 1.0))
            opti.subject_to(opti.bounded(-problem.alpha_max_rad, Zs[THETA, :] - Zs[GAMMA, :], problem.alpha_max_rad))
            for name in problem.actuators:
                opti.subject_to(_within(opti, Zs[S[name], :], problem.ranges[name]))
        T = C["thrust_to_weight"]
        opti.subject_to(opti.bounded(0.0, ph.W[T, 1:], problem.thrust_max))
        opti.subject_to(opti.bounded(0.0, ph.W[T, 0], max(problem.thrust_max, start_thrust_max or 0.0)))
        for name in problem.actuators:
            opti.subject_to(opti.bounded(-problem.rates[name], ph.W[C[rate_name(name)], :], problem.rates[name]))
        opti.subject_to(opti.bounded(0.05, ph.tf, tf_max))
        scale = ca.DM([1.0 / max(problem.thrust_max, 1e-3)] + [1.0 / problem.rates[n] for n in problem.actuators])
        dW = ca.repmat(scale, 1, N) * (ph.W[:, 1:] - ph.W[:, :N])
        self.penalty = smoothing * ca.sum2(ca.sum1(dW**2) / ph.dtau)

    def start_in_level_trim(self, opti: Any) -> None:
        """The first node is straight, level, trimmed flight at a free speed: γ = 0 and
        V̇ = γ̇ = q̇ = θ̇ = 0, the mixing states settled (ṗ = 0) and the actuators at rest.
        Which trim (speed, configuration, throttle ≤ T_max) is left to the optimiser."""
        opti.subject_to(self.Z[GAMMA, 0] == 0.0)
        opti.subject_to(self.F[self.problem.states.without("x", "h"), 0] == 0.0)

    def set_initial(self, opti: Any, tau_g: FloatArray, states_g: FloatArray, controls_g: FloatArray, tf_g: float):
        self.phase.set_initial(tau_g, states_g, controls_g, tf_g)

    def trajectory(self, sol: Any, phase: str, rec: SolverRecord, cost: float) -> AircraftTrajectory:
        traj = self.phase.solution(*self.phase.values(sol))
        return AircraftTrajectory(
            phase=phase,
            configuration=self.problem.configuration,
            success=rec.ok,
            status=rec.status,
            cost=cost,
            t_final=traj.t_final,
            t=traj.t,
            states=traj.states,
            controls=traj.controls,
            actuators=self.problem.actuators,
            iterations=rec.iterations,
            wall_time_s=rec.wall_time_s,
            constraint_violation=rec.violation,
            extra={
                "n_intervals": self.N,
                "smoothing_penalty": float(sol.value(self.penalty)),
                "transcription": "hermite-simpson, piecewise-linear controls",
            },
        )


def dive_segment(
    opti: Any,
    rhs: Any,
    model: AircraftModel,
    problem: AircraftProblem,
    cruise: CruiseState,
    transcription: TranscriptionSettings,
) -> Segment:
    """The dive phase on ``transcription``'s dive mesh (its start: :func:`constrain_dive_start`).
    A dive descends, γ ≤ 0 at its nodes and midpoints, as the point mass's: without it thrust above
    the least drag buys a climb before the dive that cuts its net altitude (docs/decisions.md,
    "The aircraft's dive descends")."""
    seg = Segment(
        opti,
        rhs,
        problem,
        transcription.mesh("dive"),
        DIVE_MIN_SPEED,
        transcription.control_smoothing,
        _tau1_hat(model, problem, transcription),
        problem.dive_max_time,
        cruise.thrust_to_weight,
        mixing_midpoint=True,
    )
    opti.subject_to(seg.Z[GAMMA, :] <= 0.0)
    opti.subject_to(seg.Zm[GAMMA, :] <= 0.0)
    return seg


def climb_segment(
    opti: Any, rhs: Any, model: AircraftModel, problem: AircraftProblem, transcription: TranscriptionSettings
) -> Segment:
    """The climb phase on ``transcription``'s climb mesh (the mixing defects node to node)."""
    return Segment(
        opti,
        rhs,
        problem,
        transcription.mesh("climb"),
        0.5 * min(problem.Vf, 0.1),
        transcription.control_smoothing,
        _tau1_hat(model, problem, transcription),
    )


def constrain_dive_start(opti: Any, dv: Segment, cruise: CruiseState, problem: AircraftProblem) -> None:
    """``"cruise"``: the dive starts in the cruise trim itself, at any (x, h). ``"trim"``: in
    level trim at any speed (:meth:`Segment.start_in_level_trim`), i.e. after a quasi-steady
    acceleration along the trim curve from cruise, which costs no altitude, only time
    (Section 3.4: an unmodelled acceleration precedes the dive). From cruise itself the optimum
    dive is that acceleration, far longer than any mesh the NLP can afford resolves
    (docs/decisions.md). Either start may hold the cruise's thrust where it exceeds T_max:
    below the least thrust of level flight no trim exists otherwise."""
    if problem.dive_start == "trim":
        dv.start_in_level_trim(opti)
    else:
        x0 = cruise.phase_state(problem)
        not_position = problem.states.without("x", "h")
        opti.subject_to(dv.Z[not_position, 0] == x0[not_position])


def solve_segments(opti: Any, segments: Sequence[Segment], phases: Sequence[str], costs: Sequence[Any]):
    """Solve and return one :class:`AircraftTrajectory` per segment."""
    sol, rec = solve_opti(opti)
    return [seg.trajectory(sol, ph, rec, float(sol.value(c))) for seg, ph, c in zip(segments, phases, costs)]


def climb_guess(problem: AircraftProblem, cruise: CruiseState, n: int = 101) -> Guess:
    """A pull-up shape: speed bleeding to V_f while γ and θ rise to about 70°, attached flow,
    actuators at their cruise values, full thrust. IPOPT only needs the topology."""
    S = problem.states
    tau = np.linspace(0.0, 1.0, n)
    V0 = float(np.clip(1.5 * cruise.V, *problem.V0_bounds))
    gamma = 1.2 * np.sin(0.5 * np.pi * tau)
    states = np.zeros((n, len(S)))
    states[:, V] = V0 + (problem.Vf - V0) * tau
    states[:, GAMMA] = gamma
    states[:, Q] = 0.5
    states[:, THETA] = gamma + 0.1
    states[:, X] = 0.3 * tau
    states[:, H] = 0.4 * tau**1.5
    states[:, list(MIXING_ROWS)] = 1.0
    for name in problem.actuators:
        states[:, S[name]] = getattr(cruise.controls, name)
    controls = np.zeros((n, len(problem.controls)))
    controls[:, problem.controls["thrust_to_weight"]] = problem.thrust_max
    return tau, states, controls, 2.0


def dive_guess(
    problem: AircraftProblem,
    cruise: CruiseState,
    bottom: FloatArray,
    n: int = 81,
    *,
    drop: float | None = None,
    tf: float = 6.0,
) -> Guess:
    """A kinematically consistent dive of ``tf``: push over to a descent γ(τ) = γ_d sin(πτ) that
    spends ``drop`` (default: the speed gain's energy, plus 0.1; 0: a level acceleration), α
    blending from cruise to the bottom's, θ = α + γ and q = θ̇; mixing states and actuators
    interpolated, full thrust."""
    S, C = problem.states, problem.controls
    x0 = cruise.phase_state(problem)
    tau = np.linspace(0.0, 1.0, n)
    Vs = cruise.V + (bottom[V] - cruise.V) * tau
    if drop is None:
        drop = 0.5 * max(bottom[V] ** 2 - cruise.V**2, 0.0) + 0.1
    # ∫ V sin γ dt = −drop with γ = γ_d sin(πτ): mean of V sin(πτ) ≈ 2/π V̄
    gamma_d = -float(np.arcsin(min(0.9, drop / (tf * 2.0 / np.pi * Vs.mean()))))
    gamma = gamma_d * np.sin(np.pi * tau)
    alpha = cruise.alpha_rad + (bottom[THETA] - bottom[GAMMA] - cruise.alpha_rad) * tau
    theta = alpha + gamma
    states = x0[None, :] + (bottom - x0)[None, :] * tau[:, None]
    states[:, V], states[:, GAMMA], states[:, THETA] = Vs, gamma, theta
    states[:, Q] = np.gradient(theta, tau * tf)
    dt = np.diff(tau) * tf
    states[1:, X] = np.cumsum(0.5 * (Vs[1:] * np.cos(gamma[1:]) + Vs[:-1] * np.cos(gamma[:-1])) * dt)
    states[1:, H] = np.cumsum(0.5 * (Vs[1:] * np.sin(gamma[1:]) + Vs[:-1] * np.sin(gamma[:-1])) * dt)
    controls = np.zeros((n, len(C)))
    controls[:, C["thrust_to_weight"]] = problem.thrust_max
    for name in problem.actuators:
        controls[:, C[rate_name(name)]] = np.gradient(states[:, S[name]], tau * tf)
    return tau, states, controls, tf


def guess_from(
    other: AircraftTrajectory,
    problem: AircraftProblem,
    cruise: CruiseState,
    elevator_to_tail_incidence: float = ELEVATOR_TO_TAIL_INCIDENCE,
) -> Guess:
    """An initial guess for ``problem`` from another configuration's optimum (e.g. the
    conventional climb for the morphing one): flight states copied; an actuator the other
    configuration did not move starts at its cruise value, except that the tail incidence
    takes over the elevator's pitch command scaled by the flap effectiveness
    ``elevator_to_tail_incidence`` (both rotate the tail's lift curve)."""
    S, C = problem.states, problem.controls
    tau = other.t / other.t_final
    n = tau.size
    states = np.zeros((n, len(S)))
    states[:, : len(FLIGHT)] = other.states[:, : len(FLIGHT)]
    for name in problem.actuators:
        j = S[name]
        if name in other.actuators:
            states[:, j] = other.state(name)
        elif name == "tail_incidence_rad" and "elevator_rad" in other.actuators:
            de = other.state("elevator_rad")
            states[:, j] = getattr(cruise.controls, name) + elevator_to_tail_incidence * (de - de[0])
        else:
            states[:, j] = getattr(cruise.controls, name)
        states[:, j] = np.clip(states[:, j], *problem.ranges[name])
    controls = np.zeros((n, len(C)))
    controls[:, C["thrust_to_weight"]] = np.clip(other.control("thrust_to_weight"), 0.0, problem.thrust_max)
    for name in problem.actuators:
        rate = np.gradient(states[:, S[name]], other.t)
        controls[:, C[rate_name(name)]] = np.clip(rate, -problem.rates[name], problem.rates[name])
    return tau, states, controls, other.t_final


def _translated(r: AircraftTrajectory, offset: FloatArray) -> FloatArray:
    """The states with (x, h) shifted by ``offset``."""
    states = r.states.copy()
    states[:, [X, H]] += offset
    return states


def climb(
    model: AircraftModel,
    problem: AircraftProblem,
    interpolants: Mapping[str, Any],
    cruise: CruiseState,
    transcription: TranscriptionSettings,
    solver: SolverSettings,
    guess: Guess | None = None,
) -> AircraftTrajectory:
    """Climb phase (Section 3.4): from the lowest point to the perch, minimum undershoot.

    At the start γ = 0 and V0 ∈ ``problem.V0_bounds``; θ0, q0, the mixing states and the
    configuration are free except that the start is a *settled pull-up*: α̇(t0) = 0 and
    p_i(t0) = p0(α_i(t0)). Without that the optimiser starts from states no dive can deliver,
    and the dive phase is then infeasible. The result's states put the perch at (0, 0);
    ``cost`` is the undershoot (units of l)."""
    import casadi as ca

    start = time.perf_counter()
    rhs = casadi_rhs(model, problem, interpolants)
    rhs_c = casadi_rhs(model, problem, interpolants, with_coefficients=True)
    opti = ca.Opti()
    cl = climb_segment(opti, rhs, model, problem, transcription)
    Z, W = cl.Z, cl.W
    opti.subject_to(Z[GAMMA, 0] == 0.0)
    opti.subject_to(Z[X, 0] == 0.0)
    opti.subject_to(Z[H, 0] == 0.0)
    opti.subject_to(_within(opti, Z[V, 0], problem.V0_bounds))
    opti.subject_to(Z[V, -1] == problem.Vf)
    opti.subject_to(_within(opti, Z[THETA, -1], problem.final_pitch_rad))
    opti.subject_to(Z[H, 1:] >= 0.0)  # the start is the lowest point
    opti.subject_to(cl.Zm[H, :] >= 0.0)
    u0 = full_controls(ca, problem, Z[:, :1], W[:, :1])
    xdot0, coeffs0 = rhs_c(Z[: len(FLIGHT), 0], u0)
    opti.subject_to(Z[Q, 0] == xdot0[GAMMA])  # α̇ = q − γ̇ = 0
    alpha0 = Z[THETA, 0] - Z[GAMMA, 0]
    # p_body at α, p_wing at α + i_w, p_tail at the tail's angle of attack (coefficient 3 of rhs_c)
    for row, angle in zip(MIXING_ROWS, (alpha0, alpha0 + u0[1], coeffs0[3])):
        opti.subject_to(Z[row, 0] == stall.steady_mixing(angle, problem.stall_model, CASADI))
    opti.minimize(Z[H, -1] + cl.penalty)
    opti.solver("ipopt", ipopt_options("aircraft", solver.ipopt_options))
    cl.set_initial(opti, *(guess if guess is not None else climb_guess(problem, cruise)))
    build = time.perf_counter() - start
    (r,) = solve_segments(opti, [cl], ["climb"], [Z[H, -1]])
    states = _translated(r, -r.states[-1, [X, H]])
    return replace(r, states=states, wall_time_s=time.perf_counter() - start, extra={**r.extra, "build_time_s": build})


def dive(
    model: AircraftModel,
    problem: AircraftProblem,
    interpolants: Mapping[str, Any],
    cruise: CruiseState,
    climb_result: AircraftTrajectory,
    transcription: TranscriptionSettings,
    solver: SolverSettings,
    *,
    exact: bool = True,
) -> AircraftTrajectory:
    """Dive phase (Section 3.4): from ``cruise`` to exactly the climb's initial state (V, γ = 0,
    q, θ, configuration, throttle), minimising the altitude change |h_f|.

    The mesh is graded toward the pull-up at the end (the pitch dynamics need the short
    steps); the start is ``problem.dive_start`` (:func:`constrain_dive_start`) at (x, h) = (0, 0).
    The mixing states are matched within ``problem.mixing_tolerance``: the climb starts settled,
    and surfaces with different chords reach p0(α) together only asymptotically, so the exact
    equality is infeasible. The result's states end at the climb's start. With ``exact=False``
    only the soft stage is solved (a guess for :func:`perchpipe.ocp.perch.perch_joint`; it misses
    the junction by ``extra["junction_miss"]`` and is never a success)."""
    import casadi as ca

    start = time.perf_counter()
    rhs = casadi_rhs(model, problem, interpolants)
    target = climb_result.states[0]
    mix = list(MIXING_ROWS)
    keep = problem.states.without("x", "h", *problem.states.names[mix[0] : mix[-1] + 1])  # x, h free at the junction

    def solve(soft: bool, guess: Guess) -> AircraftTrajectory:
        opti = ca.Opti()
        dv = dive_segment(opti, rhs, model, problem, cruise, transcription)
        constrain_dive_start(opti, dv, cruise, problem)
        opti.subject_to(dv.Z[X : H + 1, 0] == 0.0)
        drop = opti.variable()
        opti.subject_to(drop >= dv.Z[H, -1])
        opti.subject_to(drop >= -dv.Z[H, -1])
        p_rows = slice(mix[0], mix[-1] + 1)
        if soft:  # the junction as a penalty: always feasible, a guess of the right shape
            miss = ca.sumsqr(dv.Z[keep, -1] - target[keep]) + ca.sumsqr(dv.Z[p_rows, -1] - target[p_rows])
            opti.minimize(drop + dv.penalty + problem.soft_weight * miss)
        else:
            tol = problem.mixing_tolerance
            opti.subject_to(dv.Z[keep, -1] == target[keep])
            opti.subject_to(opti.bounded(-tol, dv.Z[p_rows, -1] - target[p_rows], tol))
            throttle = problem.controls["thrust_to_weight"]
            opti.subject_to(dv.W[throttle, -1] == climb_result.controls[0, throttle])  # throttle continuous
            opti.minimize(drop + dv.penalty)
        opti.solver("ipopt", ipopt_options("aircraft", solver.ipopt_options))
        dv.set_initial(opti, *guess)
        return solve_segments(opti, [dv], ["dive"], [drop])[0]

    # Two stages: from a straight-line guess IPOPT often declares the exact junction
    # infeasible; the soft-junction optimum is a guess from which it converges.
    first = solve(True, dive_guess(problem, cruise, target))
    if not exact:
        return replace(
            first,
            states=_translated(first, target[[X, H]] - first.states[-1, [X, H]]),
            success=False,
            wall_time_s=time.perf_counter() - start,
            extra={**first.extra, "stage": "soft", "junction_miss": (first.states[-1] - target).tolist()},
        )
    r = solve(False, (first.t / first.t_final, first.states, first.controls, first.t_final))
    return replace(
        r,
        states=_translated(r, target[[X, H]] - r.states[-1, [X, H]]),
        wall_time_s=time.perf_counter() - start,
        iterations=r.iterations + first.iterations,
        extra={
            **r.extra,
            "soft_stage": {
                "status": first.status,
                "iterations": first.iterations,
                "junction_miss": (first.states[-1] - target).tolist(),
            },
        },
    )
