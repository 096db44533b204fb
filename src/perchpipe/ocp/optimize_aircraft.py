"""Optimal perching of the full aircraft (spec §3.1–3.4): conventional and morphing, climb and dive.

The state is the nondimensional Chapter 3 state of :mod:`perchpipe.flight.perching` (V, γ, q, θ, x, h,
p_body, p_wing, p_tail) extended by the *actuator angles* that the configuration moves; their
rates are the controls, so the range and rate limits of Table 3.1 (spec §3.3) are simple bounds:

* ``conventional``: the elevator δe (±20°, ±40°/s); wing incidence, boom and tail incidence
  held at the cruise configuration;
* ``morphing``: wing incidence i_w, boom θ_b and tail incidence θ_t (±20°/s each); δe held
  at 0 (spec §3.3, "the morphing runs hold δe = 0").

Thrust T/W ∈ [0, T_max/W] is a control without a rate limit. The two phases of spec §3.4:

* :func:`climb` — from the lowest point (γ = 0, V0 within bounds, every other state and the
  configuration free) to the perch, V(t_f) = V_f and θ(t_f) ∈ [0°, 90°]; cost the
  undershoot −h(t0) (solved from h = 0 and translated so the perch is the origin);
* :func:`dive` — from level trim (by default at any speed, reached from the cruise trim of
  :func:`cruise_trim` by a quasi-steady acceleration the dissertation leaves unmodelled; or
  the cruise trim itself) to the climb's initial state (V, γ = 0, q, θ, p's and
  configuration), minimising the altitude it takes, |h_f| (Fig. 3.13's vertical distance),
  in at most ``dive_max_time``;
* :func:`perch_joint` — both as one NLP, cost undershoot + ``dive_weight`` · dive altitude.

Transcription: Hermite–Simpson direct collocation (CasADi + IPOPT, exact derivatives through
the B-spline tables of :func:`perchpipe.aero.database.casadi_interpolants`, free final time) on a
mesh graded toward the low-speed end, controls piecewise linear, with the small
control-smoothing penalty ε Σ (ΔU/Δτ)² Δτ of the point-mass optimiser (the stall polar gives
chattering optima without it). The climb's speed bounds close the flat valley in V0 (spec §3.4).
Every result carries IPOPT's status, iterations, wall time and constraint violation; a failed
solve is returned, never raised. :func:`resimulate` integrates the collocated controls with an
adaptive RK method and reports the defect; :func:`local_defects` does so interval by interval,
and :func:`refine_perch` splits the intervals above tolerance and solves again.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp
from scipy.optimize import root

from perchpipe.aero import stall
from perchpipe.flight.dynamics import AircraftModel
from perchpipe.flight.perching import CONTROLS, PerchControls, Scales, perching_rhs, steady_mixing_states
from perchpipe.ocp.optimize import SolverRecord, graded_mesh, solve_opti

FloatArray = NDArray[np.float64]
_log = logging.getLogger(__name__)

CONFIGURATIONS = ("conventional", "morphing")
#: actuator angles that each configuration moves (names of :class:`PerchControls` fields)
ACTUATORS = {"conventional": ("elevator_rad",), "morphing": ("incidence_rad", "boom_rad", "tail_incidence_rad")}
_LIMIT_KEYS = {
    "elevator_rad": "elevator",
    "incidence_rad": "incidence",
    "boom_rad": "boom",
    "tail_incidence_rad": "tail_incidence",
}
_RATE_OF = {"incidence_rad": "incidence_rate", "boom_rad": "boom_rate", "tail_incidence_rad": "tail_incidence_rate"}


@dataclass(frozen=True)
class AircraftProblem:
    """One perching problem of the full aircraft (nondimensional, angles in rad).

    ``ranges`` and ``rates`` hold the actuator range (rad) and rate limit (rad per √(l/g)) of
    every actuator the configuration moves; ``fixed`` the angles of those it does not.
    """

    configuration: str
    thrust_max: float
    fixed: PerchControls
    ranges: Mapping[str, tuple[float, float]]
    rates: Mapping[str, float]
    Vf: float = 0.1
    V0_bounds: tuple[float, float] = (0.5, 2.5)
    alpha_max_rad: float = float(np.radians(90.0))
    final_pitch_rad: tuple[float, float] = (0.0, float(np.pi / 2))
    stall_model: stall.StallModel = field(default_factory=lambda: stall.StallModel(p0_form="smooth"))

    def __post_init__(self) -> None:
        if self.configuration not in CONFIGURATIONS:
            raise ValueError(f"configuration must be one of {CONFIGURATIONS}, got {self.configuration!r}")
        if not 0.0 < self.V0_bounds[0] <= self.V0_bounds[1]:
            raise ValueError(f"V0_bounds must satisfy 0 < lower <= upper, got {self.V0_bounds}")
        if self.thrust_max < 0 or self.Vf < 0 or self.alpha_max_rad <= 0:
            raise ValueError("thrust_max and Vf must be >= 0 and alpha_max_rad > 0")
        for name in self.actuators:
            lo, hi = self.ranges[name]
            if not lo < hi or self.rates[name] <= 0:
                raise ValueError(f"actuator {name}: need lower < upper range and a positive rate limit")

    @property
    def actuators(self) -> tuple[str, ...]:
        return ACTUATORS[self.configuration]

    @classmethod
    def from_aircraft(
        cls,
        model: AircraftModel,
        configuration: str,
        thrust_max: float,
        *,
        within_database: bool = False,
        **kwargs: Any,
    ) -> AircraftProblem:
        """Ranges and rate limits from the aircraft file (Table 3.1), the fixed angles from its
        cruise (nominal) configuration, δe = 0 for the morphing aircraft.

        ``within_database`` narrows the wing-incidence and boom ranges to the aerodynamic
        database's axes (Table 2.1: i_w −15° to 0°, θ_b −15° to 45°). Without it (the
        workflow's default) the ranges are Table 3.1's: beyond the incidence axis the table
        holds the centre body's share and continues the wings' linearly
        (:func:`perchpipe.aero.database.continue_incidence`), each blended with its own mixing
        state. (Before that split, the body's attached fraction of the whole continued table
        grew without bound, and the morphing optima sat at i_w = 60–85°.)"""
        ac = model.aircraft
        sc = Scales.of(model)
        nom, lim = ac.nominal, ac.limits
        fixed = PerchControls(
            incidence_rad=np.radians(nom["incidence_deg"]),
            boom_rad=np.radians(nom["boom_deg"]),
            tail_incidence_rad=np.radians(nom["tail_incidence_deg"]),
            elevator_rad=np.radians(nom["elevator_deg"]) if configuration == "conventional" else 0.0,
        )
        ranges = {n: tuple(np.radians(lim[f"{k}_deg"])) for n, k in _LIMIT_KEYS.items()}
        for name in ("incidence_rad", "boom_rad"):
            key = _LIMIT_KEYS[name]
            if within_database and key in model.bounds:
                lo, hi = np.radians(model.bounds[key])
                ranges[name] = (max(ranges[name][0], float(lo)), min(ranges[name][1], float(hi)))
        rates = {n: float(np.radians(lim["rate_dps"][k]) * sc.time_s) for n, k in _LIMIT_KEYS.items()}
        return cls(
            configuration=configuration, thrust_max=float(thrust_max), fixed=fixed, ranges=ranges, rates=rates, **kwargs
        )


def interpolants_for(
    database: Any,
    problem: AircraftProblem,
    method: str = "bspline",
    *,
    free_elevator: bool = False,
    components: tuple[str, ...] = ("wb", "tail"),
) -> dict[str, Any]:
    """CasADi table lookups sliced at the angles the configuration holds fixed (flaperon 0; for
    the conventional aircraft also i_w and θ_b; for the morphing aircraft δe): fewer spline
    dimensions, a much cheaper Hessian. ``free_elevator`` keeps the tail's δe axis (the
    elevator authority of Fig. 3.23 deflects δe away from the trajectory's)."""
    from perchpipe.aero.database import casadi_interpolants

    fixed = {"flaperon_deg": 0.0}
    if "elevator_rad" not in problem.actuators and not free_elevator:
        fixed["elevator_deg"] = float(np.degrees(problem.fixed.elevator_rad))
    if "incidence_rad" not in problem.actuators:
        fixed["incidence_deg"] = float(np.degrees(problem.fixed.incidence_rad))
    if "boom_rad" not in problem.actuators:
        fixed["boom_deg"] = float(np.degrees(problem.fixed.boom_rad))
    return casadi_interpolants(database, method, {k: round(v, 9) for k, v in fixed.items()}, components=components)


@dataclass(frozen=True)
class CruiseState:
    """Straight, level, trimmed flight: the dive's initial state (nondimensional)."""

    alpha_rad: float
    V: float
    thrust_to_weight: float
    controls: PerchControls
    state: FloatArray  # the 9 flight states
    residual: float
    converged: bool


def cruise_trim(model: AircraftModel, problem: AircraftProblem, alpha_rad: float) -> CruiseState:
    """Level trim at α with the full Chapter 3 model (mixing states at p0): solve V, T and the
    trimming actuator (δe for the conventional aircraft, θ_t for the morphing one, whose δe is
    0) from V̇ = γ̇ = q̇ = 0 at γ = 0, θ = α, q = 0 (spec §2.4 in the variables of §3.1)."""
    trim_name = "elevator_rad" if problem.configuration == "conventional" else "tail_incidence_rad"
    base = problem.fixed

    def controls(z) -> PerchControls:
        return replace(base, thrust_to_weight=float(z[1]), **{trim_name: float(z[2])})

    def state(z) -> FloatArray:
        c = controls(z)
        p = steady_mixing_states(model, problem.stall_model, alpha_rad, c, float(z[0]))
        return np.array([z[0], 0.0, 0.0, alpha_rad, 0.0, 0.0, *p])

    def residual(z):
        return perching_rhs(model, problem.stall_model, state(z), controls(z))[:3]

    sol = root(residual, [1.2, 0.05, getattr(base, trim_name)], method="hybr", options={"xtol": 1e-12})
    r = float(np.max(np.abs(residual(sol.x))))
    return CruiseState(
        alpha_rad, float(sol.x[0]), float(sol.x[1]), controls(sol.x), state(sol.x), r, bool(sol.success and r < 1e-8)
    )


@dataclass(frozen=True)
class AircraftTrajectory:
    """One phase's optimum: mesh and midpoint samples interleaved (time in √(l/g))."""

    phase: str
    configuration: str
    success: bool
    status: str
    cost: float  # climb: undershoot; dive: |altitude change|
    t_final: float
    t: FloatArray
    states: FloatArray  # (n, 9 + n_actuators): STATE then the actuator angles
    controls: FloatArray  # (n, 1 + n_actuators): T/W then the actuator rates
    actuators: tuple[str, ...]
    iterations: int
    wall_time_s: float
    constraint_violation: float
    extra: Mapping[str, Any] = field(default_factory=dict)

    @property
    def alpha(self) -> FloatArray:
        return self.states[:, 3] - self.states[:, 1]

    def perch_controls(self, k: int, fixed: PerchControls) -> PerchControls:
        """The :class:`PerchControls` at sample ``k`` (fixed angles from ``fixed``)."""
        values = {"thrust_to_weight": float(self.controls[k, 0])}
        for j, name in enumerate(self.actuators):
            values[name] = float(self.states[k, 9 + j])
            if name in _RATE_OF:
                values[_RATE_OF[name]] = float(self.controls[k, 1 + j])
        return replace(fixed, **values)


def full_controls(ca: Any, problem: AircraftProblem, Z: Any, W: Any) -> Any:
    """The 8 rows of :data:`perchpipe.flight.perching.CONTROLS` from states Z and controls W (columns)."""
    n = Z.shape[1]
    acts = problem.actuators
    rows = []
    for name in CONTROLS:
        if name == "thrust_to_weight":
            rows.append(W[0, :])
        elif name in acts:
            rows.append(Z[9 + acts.index(name), :])
        elif name.endswith("_rate"):
            angle = {v: k for k, v in _RATE_OF.items()}[name]
            rows.append(W[1 + acts.index(angle), :] if angle in acts else ca.DM.zeros(1, n))
        else:
            rows.append(ca.DM.ones(1, n) * float(getattr(problem.fixed, name)))
    return ca.vertcat(*rows)


#: rows of the mixing states p_body, p_wing, p_tail in a segment's state matrix
MIXING_ROWS = (6, 7, 8)
#: transcription of the mixing states: "exponential" (:func:`_exponential_mixing_defects`) or
#: "hermite-simpson" (as every other state)
MIXING_TRANSCRIPTIONS = ("exponential", "hermite-simpson")


def mixing_tau1_hat(model: AircraftModel, problem: AircraftProblem) -> FloatArray:
    """τ̂1 c_i / l per surface (body, wing, tail): τ1_i = this / V in nondimensional time (eq. 13)."""
    from perchpipe.flight.perching import Scales, surface_chords

    length = Scales.of(model).length_m
    return np.array([problem.stall_model.tau1_chords * c / length for c in surface_chords(model)])


def _tau1_hat(model: AircraftModel, problem: AircraftProblem, transcription: str) -> FloatArray | None:
    if transcription not in MIXING_TRANSCRIPTIONS:
        raise ValueError(f"mixing_transcription must be one of {MIXING_TRANSCRIPTIONS}, got {transcription!r}")
    return mixing_tau1_hat(model, problem) if transcription == "exponential" else None


def _exponential_mixing_defects(opti, ca, Z, Zm, F, h, tau1_hat, Fm=None) -> None:
    """Defects of the mixing states that integrate eq. 13 exactly over each interval.

    τ1 ṗ = p0(α − τ2 α̇) − p is linear in p with τ1 = τ̂1/V of order 0.1–0.2 √(l/g) (wing, tail),
    while a dive's mesh steps are 6–30 τ1 long. Hermite–Simpson is A- but not L-stable (its
    amplification tends to 1 as hλ → −∞), so there the mixing states ring, the bounds 0 ≤ p ≤ 1
    become active at many nodes and IPOPT stalls in restoration (measured: with the bounds
    removed the dive's p reached −0.12 and 1.12). Here p0 is taken piecewise linear through
    the node and midpoint values (p0 = p + τ1 ṗ from the derivatives there, ``F`` and ``Fm``)
    and τ1 at the interval's mean speed; each half step is then solved exactly,
    p(s) = p0(s) + (p_k − p0_k) e^{−s/τ} − (p0_{k+1} − p0_k)(τ/h)(1 − e^{−s/τ}) (:func:`exponential_mixing`):
    second order, L-stable (p → p0 as h/τ → ∞) and inside [0, 1] whenever p0 is. Through the
    midpoint the defect sees a surface that separates or reattaches inside an interval, which
    the optimiser otherwise hid there (conventional unstable c.g., per-interval RK45 defect
    in q after three refinement passes: 0.084 with p0 linear from node to node, 0.021 with
    it). ``Fm=None`` keeps the node-to-node form, which the climbs use: with the midpoint form
    there, the morphing unstable-c.g. climb converged to 1.23 l instead of 0.54 l (both resolved
    to 4e-3 per interval), so only the dives use it. A quadratic p0 through the same three values
    was tried and dropped: on the default study it converged worse (a morphing climb at
    IPOPT's 3000-iteration cap) and found poorer optima (0.742 against 0.573 l).
    """
    N = Zm.shape[1]
    rows = list(MIXING_ROWS)
    p, dp = Z[rows, :], F[rows, :]
    p0 = p + ca.mtimes(tau1_hat, 1.0 / Z[0, :]) * dp
    tau = ca.mtimes(tau1_hat, 1.0 / (0.5 * (Z[0, :N] + Z[0, 1:])))
    step = ca.repmat(h, len(rows), 1)
    if Fm is None:
        args = (p[:, :N], p0[:, :N], p0[:, 1:], tau, step)
        opti.subject_to(Z[rows, 1:] == exponential_mixing(*args, step, exp=ca.exp))
        opti.subject_to(Zm[rows, :] == exponential_mixing(*args, 0.5 * step, exp=ca.exp))
        return
    # composite: p0 piecewise linear through the midpoint's value as well (two exact half steps)
    pm = Zm[rows, :]
    p0m = pm + ca.mtimes(tau1_hat, 1.0 / Zm[0, :]) * Fm[rows, :]
    half = 0.5 * step
    opti.subject_to(pm == exponential_mixing(p[:, :N], p0[:, :N], p0m, tau, half, half, exp=ca.exp))
    opti.subject_to(Z[rows, 1:] == exponential_mixing(pm, p0m, p0[:, 1:], tau, half, half, exp=ca.exp))


def exponential_mixing(p_start: Any, p0_start: Any, p0_end: Any, tau: Any, h: Any, s: Any, *, exp: Any = np.exp) -> Any:
    """p(s), 0 ≤ s ≤ h, of τ ṗ = p0(t) − p with p(0) = ``p_start`` and p0 linear from
    ``p0_start`` (t = 0) to ``p0_end`` (t = h): the exact solution used by
    :func:`_exponential_mixing_defects` (numpy or CasADi arguments, ``exp`` to match)."""
    slope = (p0_end - p0_start) / h
    decay = exp(-s / tau)
    return p0_start + slope * s + (p_start - p0_start) * decay - slope * tau * (1.0 - decay)


class _Segment:
    """Hermite–Simpson variables and defect constraints of one phase on normalised time."""

    def __init__(
        self,
        opti,
        ca,
        rhs,
        problem: AircraftProblem,
        tau: FloatArray,
        vmin: float,
        smoothing: float,
        tau1_hat: FloatArray | None = None,
        tf_max: float = 40.0,
        start_thrust_max: float | None = None,
        mixing_midpoint: bool = False,
    ):
        N, na = len(tau) - 1, len(problem.actuators)
        self.nx, self.nu, self.N = 9 + na, 1 + na, N
        self.tau = np.asarray(tau, dtype=float)
        dtau = ca.DM(np.diff(self.tau)).T
        Z, Zm, W = opti.variable(self.nx, N + 1), opti.variable(self.nx, N), opti.variable(self.nu, N + 1)
        Wm = 0.5 * (W[:, :N] + W[:, 1:])
        tf = opti.variable()

        def dynamics(Zc, Wc):
            xdot = rhs.map(Zc.shape[1])(Zc[:9, :], full_controls(ca, problem, Zc, Wc))
            return ca.vertcat(xdot, Wc[1:, :])

        F, Fm = dynamics(Z, W), dynamics(Zm, Wm)
        H = ca.repmat(dtau, self.nx, 1) * tf
        hs = list(range(self.nx)) if tau1_hat is None else [i for i in range(self.nx) if i not in MIXING_ROWS]
        opti.subject_to(Zm[hs, :] == (0.5 * (Z[:, :N] + Z[:, 1:]) + H / 8 * (F[:, :N] - F[:, 1:]))[hs, :])
        opti.subject_to(Z[hs, 1:] == (Z[:, :N] + H / 6 * (F[:, :N] + 4 * Fm + F[:, 1:]))[hs, :])
        if tau1_hat is not None:
            _exponential_mixing_defects(opti, ca, Z, Zm, F, tf * dtau, ca.DM(tau1_hat), Fm if mixing_midpoint else None)
        for V in (Z, Zm):  # speed, mixing states, angle of attack, actuator ranges (Table 3.1)
            opti.subject_to(opti.bounded(vmin, V[0, :], 5.0))
            opti.subject_to(opti.bounded(0.0, V[6:9, :], 1.0))
            opti.subject_to(opti.bounded(-problem.alpha_max_rad, V[3, :] - V[1, :], problem.alpha_max_rad))
            for j, name in enumerate(problem.actuators):
                opti.subject_to(_within(opti, V[9 + j, :], problem.ranges[name]))
        # the first node may hold more (start_thrust_max): the cruise is trimmed by definition,
        # also where its thrust exceeds T_max (then every later node is limited to T_max)
        opti.subject_to(opti.bounded(0.0, W[0, 1:], problem.thrust_max))
        opti.subject_to(opti.bounded(0.0, W[0, 0], max(problem.thrust_max, start_thrust_max or 0.0)))
        for j, name in enumerate(problem.actuators):
            opti.subject_to(opti.bounded(-problem.rates[name], W[1 + j, :], problem.rates[name]))
        opti.subject_to(opti.bounded(0.05, tf, tf_max))
        # ε Σ (ΔW/Δτ)² Δτ on the normalised controls: the stall polar makes the pure problem's
        # optima chatter (see perchpipe.ocp.optimize)
        scale = ca.DM([1.0 / max(problem.thrust_max, 1e-3)] + [1.0 / problem.rates[n] for n in problem.actuators])
        dW = ca.repmat(scale, 1, N) * (W[:, 1:] - W[:, :N])
        self.penalty = smoothing * ca.sum2(ca.sum1(dW**2) / dtau)
        self.Z, self.Zm, self.W, self.Wm, self.tf, self.F = Z, Zm, W, Wm, tf, F

    def start_in_level_trim(self, opti) -> None:
        """The first node is straight, level, trimmed flight at a free speed: γ = 0 and
        V̇ = γ̇ = q̇ = θ̇ = 0, the mixing states settled (ṗ = 0) and the actuators at rest.
        Which trim (speed, configuration, throttle ≤ T_max) is left to the optimiser."""
        opti.subject_to(self.Z[1, 0] == 0.0)
        rows = [i for i in range(self.nx) if i not in (4, 5)]  # all but x and h
        opti.subject_to(self.F[rows, 0] == 0.0)

    def set_initial(self, opti, tau_g: FloatArray, states_g: FloatArray, controls_g: FloatArray, tf_g: float) -> None:
        taum = 0.5 * (self.tau[:-1] + self.tau[1:])
        for var, grid in ((self.Z, self.tau), (self.Zm, taum)):
            opti.set_initial(var, np.array([np.interp(grid, tau_g, states_g[:, i]) for i in range(self.nx)]))
        opti.set_initial(self.W, np.array([np.interp(self.tau, tau_g, controls_g[:, i]) for i in range(self.nu)]))
        opti.set_initial(self.tf, tf_g)

    def trajectory(
        self, sol, phase: str, problem: AircraftProblem, rec: SolverRecord, cost: float
    ) -> AircraftTrajectory:
        N = self.N
        Z, Zm = np.array(sol.value(self.Z)), np.array(sol.value(self.Zm))
        W = np.atleast_2d(np.array(sol.value(self.W)))
        tau2 = np.empty(2 * N + 1)
        tau2[0::2], tau2[1::2] = self.tau, 0.5 * (self.tau[:-1] + self.tau[1:])
        states = np.empty((2 * N + 1, self.nx))
        states[0::2], states[1::2] = Z.T, Zm.T
        controls = np.empty((2 * N + 1, self.nu))
        controls[0::2], controls[1::2] = W.T, 0.5 * (W[:, :-1] + W[:, 1:]).T
        tf = float(sol.value(self.tf))
        return AircraftTrajectory(
            phase=phase,
            configuration=problem.configuration,
            success=rec.ok,
            status=rec.status,
            cost=cost,
            t_final=tf,
            t=tau2 * tf,
            states=states,
            controls=controls,
            actuators=problem.actuators,
            iterations=rec.iterations,
            wall_time_s=rec.wall_time_s,
            constraint_violation=rec.violation,
            extra={
                "n_intervals": N,
                "smoothing_penalty": float(sol.value(self.penalty)),
                "transcription": "hermite-simpson, piecewise-linear controls",
            },
        )


@dataclass(frozen=True)
class PerchResult:
    """Both phases of one perching manoeuvre, the perch at (x, h) = (0, 0)."""

    dive: AircraftTrajectory
    climb: AircraftTrajectory
    cruise: CruiseState
    method: str = "joint"  # "joint" (one NLP, :func:`perch_joint`) or "sequential" (climb, then dive)
    climb_only: AircraftTrajectory | None = None  # the climb solved alone (its start may be unreachable)
    joint_status: str = "not_attempted"  # IPOPT's status of the joint NLP when it failed

    @property
    def undershoot(self) -> float:
        return self.climb.cost

    @property
    def dive_altitude(self) -> float:
        return self.dive.cost

    @property
    def success(self) -> bool:
        return self.climb.success and self.dive.success


def _climb_guess(
    problem: AircraftProblem, cruise: CruiseState, n: int = 101
) -> tuple[FloatArray, FloatArray, FloatArray, float]:
    """A pull-up shape: speed bleeding to V_f while γ and θ rise to about 70°, attached flow,
    actuators at their cruise values, full thrust. IPOPT only needs the topology."""
    tau = np.linspace(0.0, 1.0, n)
    V0 = float(np.clip(1.5 * cruise.V, *problem.V0_bounds))
    gamma = 1.2 * np.sin(0.5 * np.pi * tau)
    states = np.zeros((n, 9 + len(problem.actuators)))
    states[:, 0] = V0 + (problem.Vf - V0) * tau
    states[:, 1] = gamma
    states[:, 2] = 0.5
    states[:, 3] = gamma + 0.1
    states[:, 4] = 0.3 * tau
    states[:, 5] = 0.4 * tau**1.5
    states[:, 6:9] = 1.0
    for j, name in enumerate(problem.actuators):
        states[:, 9 + j] = getattr(cruise.controls, name)
    controls = np.zeros((n, 1 + len(problem.actuators)))
    controls[:, 0] = problem.thrust_max
    return tau, states, controls, 2.0


def _dive_guess(problem: AircraftProblem, cruise: CruiseState, bottom: FloatArray, n: int = 81):
    """A kinematically consistent dive: push over to a descent γ(τ) = γ_d sin(πτ) that trades
    the altitude for the speed gain (energy), α blending from cruise to the bottom's, θ = α + γ
    and q = θ̇; mixing states and actuators interpolated, full thrust."""
    x0 = np.concatenate([cruise.state, [getattr(cruise.controls, n) for n in problem.actuators]])
    tau = np.linspace(0.0, 1.0, n)
    V = cruise.V + (bottom[0] - cruise.V) * tau
    drop = 0.5 * max(bottom[0] ** 2 - cruise.V**2, 0.0) + 0.1
    tf = 6.0
    # ∫ V sin γ dt = −drop with γ = γ_d sin(πτ): mean of V sin(πτ) ≈ 2/π V̄
    gamma_d = -float(np.arcsin(min(0.9, drop / (tf * 2.0 / np.pi * V.mean()))))
    gamma = gamma_d * np.sin(np.pi * tau)
    alpha = cruise.alpha_rad + (bottom[3] - bottom[1] - cruise.alpha_rad) * tau
    theta = alpha + gamma
    states = x0[None, :] + (bottom - x0)[None, :] * tau[:, None]
    states[:, 0], states[:, 1], states[:, 3] = V, gamma, theta
    states[:, 2] = np.gradient(theta, tau * tf)
    dt = np.diff(tau) * tf
    states[1:, 4] = np.cumsum(0.5 * (V[1:] * np.cos(gamma[1:]) + V[:-1] * np.cos(gamma[:-1])) * dt)
    states[1:, 5] = np.cumsum(0.5 * (V[1:] * np.sin(gamma[1:]) + V[:-1] * np.sin(gamma[:-1])) * dt)
    controls = np.zeros((n, 1 + len(problem.actuators)))
    controls[:, 0] = problem.thrust_max
    for j in range(len(problem.actuators)):
        controls[:, 1 + j] = np.gradient(states[:, 9 + j], tau * tf)
    return tau, states, controls, tf


def _within(opti, expr, bounds: tuple[float, float]):
    """lower <= expr <= upper (``opti.bounded`` takes the expression in the middle)."""
    return opti.bounded(float(bounds[0]), expr, float(bounds[1]))


def _solve(opti, segments, phases, problem, costs) -> list[AircraftTrajectory]:
    sol, rec = solve_opti(opti)
    return [seg.trajectory(sol, ph, problem, rec, float(sol.value(c))) for seg, ph, c in zip(segments, phases, costs)]


def _opti_options(ipopt_options: Mapping[str, Any] | None) -> dict[str, Any]:
    # expand: the MX graph (B-spline lookups inside a mapped EOM) rewritten as one SX graph;
    # IPOPT's iterations then cost 3-6x less (bench_trajectories measures it)
    return {
        "expand": True,
        "print_time": False,
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "ipopt.max_iter": 3000,
        "ipopt.tol": 1e-8,
        "ipopt.acceptable_tol": 1e-6,
        **(ipopt_options or {}),
    }


#: IPOPT options for a solve that starts from an optimum (a nested case's, or the same case's
#: on a coarser mesh): a small initial barrier parameter and bound push keep the start where it
#: is, instead of pushing it 0.01 into the interior under μ = 0.1 and letting the iterates leave
#: its basin. Measured on the morphing T/W 0.25 case from the T/W 0.1 optimum (1.310 l, a
#: feasible point): 1.157 l in 168 iterations with these, 1.333 l in 135 with IPOPT's defaults.
WARM_START_IPOPT_OPTIONS: dict[str, float] = {"ipopt.mu_init": 1e-4, "ipopt.bound_push": 1e-6, "ipopt.bound_frac": 1e-6}
#: A barrier start between IPOPT's defaults (μ_init 0.1, bound push 0.01) and the warm one, for
#: a guess that is not a feasible point (another c.g.'s optimum): it moves the iterates off the
#: guess, but less far. Measured from the neutral c.g.'s optimum (joint NLP, default mesh):
#: morphing stable c.g. 1.065 l (default start 1.106, warm 1.195), morphing unstable 1.174
#: (1.158, warm 1.081), conventional unstable 1.323 (1.470, warm 1.323), in 120–150 iterations
#: where the default start took 127–270. No one start wins every case, so a guess runs from
#: this one and from the warm one (trajectory.best_start).
GUESS_IPOPT_OPTIONS: dict[str, float] = {"ipopt.mu_init": 1e-3, "ipopt.bound_push": 1e-4, "ipopt.bound_frac": 1e-4}


#: δe → θ_t scaling when a conventional optimum seeds a morphing guess (flap effectiveness)
ELEVATOR_TO_TAIL_INCIDENCE = 0.6


def guess_from(
    other: AircraftTrajectory,
    problem: AircraftProblem,
    cruise: CruiseState,
    elevator_to_tail_incidence: float = ELEVATOR_TO_TAIL_INCIDENCE,
) -> tuple[FloatArray, FloatArray, FloatArray, float]:
    """An initial guess for ``problem`` from another configuration's optimum (e.g. the
    conventional climb for the morphing one): flight states copied; an actuator the other
    configuration did not move starts at its cruise value, except that the tail incidence
    takes over the elevator's pitch command scaled by the flap effectiveness
    ``elevator_to_tail_incidence`` (both rotate the tail's lift curve)."""
    tau = other.t / other.t_final
    n = tau.size
    states = np.zeros((n, 9 + len(problem.actuators)))
    states[:, :9] = other.states[:, :9]
    for j, name in enumerate(problem.actuators):
        if name in other.actuators:
            states[:, 9 + j] = other.states[:, 9 + other.actuators.index(name)]
        elif name == "tail_incidence_rad" and "elevator_rad" in other.actuators:
            de = other.states[:, 9 + other.actuators.index("elevator_rad")]
            states[:, 9 + j] = getattr(cruise.controls, name) + elevator_to_tail_incidence * (de - de[0])
        else:
            states[:, 9 + j] = getattr(cruise.controls, name)
        states[:, 9 + j] = np.clip(states[:, 9 + j], *problem.ranges[name])
    controls = np.zeros((n, 1 + len(problem.actuators)))
    controls[:, 0] = np.clip(other.controls[:, 0], 0.0, problem.thrust_max)
    for j, name in enumerate(problem.actuators):
        rate = np.gradient(states[:, 9 + j], other.t)
        controls[:, 1 + j] = np.clip(rate, -problem.rates[name], problem.rates[name])
    return tau, states, controls, other.t_final


def climb(
    model: AircraftModel,
    problem: AircraftProblem,
    interpolants: Mapping[str, Any],
    cruise: CruiseState,
    *,
    n_intervals: int = 40,
    mesh_grading: float = 0.5,
    control_smoothing: float = 1e-3,
    guess: tuple[FloatArray, FloatArray, FloatArray, float] | None = None,
    ipopt_options: Mapping[str, Any] | None = None,
    mixing_transcription: str = "exponential",
) -> AircraftTrajectory:
    """Climb phase (spec §3.4): from the lowest point to the perch, minimum undershoot.

    At the start γ = 0 and V0 ∈ ``problem.V0_bounds``; θ0, q0, the mixing states and the
    configuration are free except that the start is a *settled pull-up*: α̇(t0) = 0 and
    p_i(t0) = p0(α_i(t0)). Without that the optimiser starts from states no dive can deliver
    (a pitch rate of 6, i.e. α̇ ≈ 6 per time unit, with the tail stalled, at the bottom), and
    the dive phase is then infeasible. The result's states put the perch at (0, 0); ``cost``
    is the undershoot (units of l).
    """
    import casadi as ca

    from perchpipe.flight.perching import casadi_rhs

    start = time.perf_counter()
    rhs = casadi_rhs(model, problem.stall_model, interpolants)
    rhs_c = casadi_rhs(model, problem.stall_model, interpolants, with_coefficients=True)
    opti = ca.Opti()
    cl = _Segment(
        opti,
        ca,
        rhs,
        problem,
        graded_mesh(n_intervals, mesh_grading),
        0.5 * min(problem.Vf, 0.1),
        control_smoothing,
        _tau1_hat(model, problem, mixing_transcription),
    )
    Z, W = cl.Z, cl.W
    opti.subject_to(Z[1, 0] == 0.0)
    opti.subject_to(Z[4, 0] == 0.0)
    opti.subject_to(Z[5, 0] == 0.0)
    opti.subject_to(_within(opti, Z[0, 0], problem.V0_bounds))
    opti.subject_to(Z[0, -1] == problem.Vf)
    opti.subject_to(_within(opti, Z[3, -1], problem.final_pitch_rad))
    opti.subject_to(Z[5, 1:] >= 0.0)  # the start is the lowest point
    opti.subject_to(cl.Zm[5, :] >= 0.0)
    u0 = full_controls(ca, problem, Z[:, :1], W[:, :1])
    xdot0, coeffs0 = rhs_c(Z[:9, 0], u0)
    opti.subject_to(Z[2, 0] == xdot0[1])  # α̇ = q − γ̇ = 0
    alpha0 = Z[3, 0] - Z[1, 0]
    for i, angle in enumerate((alpha0, alpha0 + u0[1], coeffs0[3])):
        opti.subject_to(Z[6 + i, 0] == stall.steady_mixing(angle, problem.stall_model, stall.CASADI))
    opti.minimize(Z[5, -1] + cl.penalty)
    opti.solver("ipopt", _opti_options(ipopt_options))
    cl.set_initial(opti, *(guess if guess is not None else _climb_guess(problem, cruise)))
    build = time.perf_counter() - start
    (r,) = _solve(opti, [cl], ["climb"], problem, [Z[5, -1]])
    states = r.states.copy()
    states[:, 4:6] -= states[-1, 4:6]
    return replace(r, states=states, wall_time_s=time.perf_counter() - start, extra={**r.extra, "build_time_s": build})


def dive(
    model: AircraftModel,
    problem: AircraftProblem,
    interpolants: Mapping[str, Any],
    cruise: CruiseState,
    climb_result: AircraftTrajectory,
    *,
    n_intervals: int = 30,
    control_smoothing: float = 1e-3,
    mixing_tolerance: float = 1e-3,
    soft_weight: float = 100.0,
    dive_grading: float = 0.5,
    exact: bool = True,
    ipopt_options: Mapping[str, Any] | None = None,
    mixing_transcription: str = "exponential",
    dive_start: str = "trim",
    dive_max_time: float = 4.0,
) -> AircraftTrajectory:
    """Dive phase (spec §3.4): from ``cruise`` to exactly the climb's initial state (V, γ = 0,
    q, θ, configuration, throttle), minimising the altitude change |h_f|.

    The mesh is graded toward the pull-up at the end (``dive_grading``): the pull-up's pitch
    dynamics need the short steps. The start is ``dive_start`` (:func:`_constrain_dive_start`)
    at (x, h) = (0, 0). The mixing states are matched to within
    ``mixing_tolerance``: the climb starts settled,
    p_i = p0(α_i), and with i_w = 0 the centre body and the wings sit at the same angle but
    relax with different time constants (chords), so they reach p0(α) together only
    asymptotically; the exact equality is infeasible. The result's states end at the climb's
    start, whose (x, h) are those of ``climb_result``. With ``exact=False`` only the soft
    stage is solved (a guess for :func:`perch_joint`; it misses the junction by
    ``extra["junction_miss"]`` and is never a success)."""
    import casadi as ca

    from perchpipe.flight.perching import casadi_rhs

    start = time.perf_counter()
    rhs = casadi_rhs(model, problem.stall_model, interpolants)
    target = climb_result.states[0]
    keep = [i for i in range(len(target)) if i not in (4, 5, 6, 7, 8)]  # x and h are free at the junction

    def solve(soft: bool, guess):
        opti = ca.Opti()
        dv = _Segment(
            opti,
            ca,
            rhs,
            problem,
            graded_mesh(n_intervals, dive_grading),
            0.2,
            control_smoothing,
            _tau1_hat(model, problem, mixing_transcription),
            dive_max_time,
            cruise.thrust_to_weight,
            mixing_midpoint=True,
        )
        _constrain_dive_start(opti, dv, cruise, problem, dive_start)
        opti.subject_to(dv.Z[4:6, 0] == 0.0)
        drop = opti.variable()
        opti.subject_to(drop >= dv.Z[5, -1])
        opti.subject_to(drop >= -dv.Z[5, -1])
        if soft:  # the junction as a penalty: always feasible, a guess of the right shape
            miss = ca.sumsqr(dv.Z[keep, -1] - target[keep]) + ca.sumsqr(dv.Z[6:9, -1] - target[6:9])
            opti.minimize(drop + dv.penalty + soft_weight * miss)
        else:
            opti.subject_to(dv.Z[keep, -1] == target[keep])
            opti.subject_to(opti.bounded(-mixing_tolerance, dv.Z[6:9, -1] - target[6:9], mixing_tolerance))
            opti.subject_to(dv.W[0, -1] == climb_result.controls[0, 0])  # throttle continuous
            opti.minimize(drop + dv.penalty)
        opti.solver("ipopt", _opti_options(ipopt_options))
        dv.set_initial(opti, *guess)
        return _solve(opti, [dv], ["dive"], problem, [drop])[0]

    # Two stages: from a straight-line guess IPOPT often declares the exact junction
    # infeasible; the soft-junction optimum is a guess from which it converges.
    first = solve(True, _dive_guess(problem, cruise, target))
    if not exact:
        states = first.states.copy()
        states[:, 4:6] += target[4:6] - states[-1, 4:6]
        return replace(
            first,
            states=states,
            success=False,
            wall_time_s=time.perf_counter() - start,
            extra={**first.extra, "stage": "soft", "junction_miss": (first.states[-1] - target).tolist()},
        )
    r = solve(False, (first.t / first.t_final, first.states, first.controls, first.t_final))
    states = r.states.copy()
    states[:, 4:6] += target[4:6] - states[-1, 4:6]
    return replace(
        r,
        states=states,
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


def perch(
    model: AircraftModel,
    problem: AircraftProblem,
    interpolants: Mapping[str, Any],
    cruise: CruiseState,
    *,
    n_dive: int = 30,
    n_climb: int = 40,
    dive_max_iter: int = 300,
    method: str = "joint",
    dive_weight: float = 1e-2,
    joint_ipopt_options: Mapping[str, Any] | None = None,
    dive_start: str = "trim",
    dive_max_time: float = 4.0,
    dive_grading: float = 0.5,
    **kwargs: Any,
) -> PerchResult:
    """One perching manoeuvre from cruise to the perch (spec §3.4).

    ``method="sequential"`` is the dissertation's order: the climb for minimum undershoot, then
    the dive from cruise onto its start. The climb's optimal start is often not a state any
    dive from cruise reaches (the exact dive NLP is then infeasible or stalls).
    ``method="joint"`` (default) continues from there: the soft stage of :func:`dive` and the
    climb are the guess for :func:`perch_joint`, which solves both phases as one NLP; if that
    fails, the sequential exact dive is tried and returned instead. Either way the climb-only
    optimum (a lower bound on the undershoot whose start may be unreachable) is kept in
    ``PerchResult.climb_only``. A failed climb skips the dive (status ``"not_attempted"``).
    """
    if method not in ("joint", "sequential"):
        raise ValueError(f"method must be 'joint' or 'sequential', got {method!r}")
    c = climb(model, problem, interpolants, cruise, n_intervals=n_climb, **kwargs)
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
    dive_kw = {
        "n_intervals": n_dive,
        "control_smoothing": kwargs.get("control_smoothing", 1e-3),
        "mixing_transcription": kwargs.get("mixing_transcription", "exponential"),
        "dive_start": dive_start,
        "dive_max_time": dive_max_time,
        "dive_grading": dive_grading,
        "ipopt_options": {"ipopt.max_iter": dive_max_iter, **(kwargs.get("ipopt_options") or {})},
    }
    joint_status = "not_attempted"
    if method == "joint":
        soft = dive(model, problem, interpolants, cruise, c, exact=False, **dive_kw)
        _log.info(
            "%s soft dive: %s, %d iterations, %.1f s",
            problem.configuration,
            soft.status,
            soft.iterations,
            soft.wall_time_s,
        )
        j = perch_joint(
            model,
            problem,
            interpolants,
            cruise,
            PerchResult(soft, c, cruise),
            n_dive=n_dive,
            n_climb=n_climb,
            dive_weight=dive_weight,
            control_smoothing=kwargs.get("control_smoothing", 1e-3),
            mixing_transcription=kwargs.get("mixing_transcription", "exponential"),
            dive_start=dive_start,
            dive_max_time=dive_max_time,
            dive_grading=dive_grading,
            ipopt_options={**(kwargs.get("ipopt_options") or {}), **(joint_ipopt_options or {})},
        )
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
    d = dive(model, problem, interpolants, cruise, c, **dive_kw)
    _log.info("%s exact dive: %s, %d iterations, %.1f s", problem.configuration, d.status, d.iterations, d.wall_time_s)
    return PerchResult(d, c, cruise, method="sequential", climb_only=c, joint_status=joint_status)


def perch_joint(
    model: AircraftModel,
    problem: AircraftProblem,
    interpolants: Mapping[str, Any],
    cruise: CruiseState,
    guess: PerchResult,
    *,
    n_dive: int = 40,
    n_climb: int = 40,
    dive_weight: float = 1e-2,
    control_smoothing: float = 1e-3,
    mesh_grading: float = 0.5,
    dive_grading: float = 0.5,
    ipopt_options: Mapping[str, Any] | None = None,
    mixing_transcription: str = "exponential",
    dive_start: str = "trim",
    dive_max_time: float = 4.0,
    dive_mesh: FloatArray | None = None,
    climb_mesh: FloatArray | None = None,
    undershoot_cap: float | None = None,
) -> PerchResult:
    """Dive and climb as one NLP (spec §3.4: "solve both phases jointly"), from the dive's start
    to the perch, the phases joined at the lowest point (γ = 0, every state continuous).
    With ``undershoot_cap`` the cost is the dive altitude alone, subject to undershoot ≤ cap
    (the second stage of :func:`lexicographic_dive`).

    Cost: undershoot + ``dive_weight`` · dive altitude, i.e. the dissertation's priority of the
    undershoot over the distance to start, as a weighted sum instead of a sequence. Unlike
    :func:`climb`, the start of the climb needs no settled-pull-up condition and no V0 guess:
    it is whatever state the dive delivers, so the junction is feasible by construction and the
    flat valley in V0 (spec §3.4) is closed by the dive's cost. The altitude stays above the
    junction in both phases (the junction is the lowest point). ``guess`` is the sequential
    solution (:func:`climb`, then the soft stage of :func:`dive`); this NLP is not solved
    cold. Both returned phases put the perch at (0, 0); ``climb.cost`` is the undershoot,
    ``dive.cost`` the altitude the dive takes. The dive starts as ``dive_start`` says (see
    :func:`_constrain_dive_start`) and lasts at most ``dive_max_time``. ``dive_mesh`` and
    ``climb_mesh`` (normalised, from 0 to 1) replace the graded meshes, e.g. after
    :func:`refine_mesh`.
    """
    import casadi as ca

    from perchpipe.flight.perching import casadi_rhs

    start = time.perf_counter()
    rhs = casadi_rhs(model, problem.stall_model, interpolants)
    opti = ca.Opti()
    tau1_hat = _tau1_hat(model, problem, mixing_transcription)
    dive_mesh = graded_mesh(n_dive, dive_grading) if dive_mesh is None else dive_mesh
    climb_mesh = graded_mesh(n_climb, mesh_grading) if climb_mesh is None else climb_mesh
    dv = _Segment(
        opti,
        ca,
        rhs,
        problem,
        dive_mesh,
        0.2,
        control_smoothing,
        tau1_hat,
        dive_max_time,
        cruise.thrust_to_weight,
        mixing_midpoint=True,
    )
    cl = _Segment(opti, ca, rhs, problem, climb_mesh, 0.5 * min(problem.Vf, 0.1), control_smoothing, tau1_hat)
    _constrain_dive_start(opti, dv, cruise, problem, dive_start)
    opti.subject_to(dv.Z[:, -1] == cl.Z[:, 0])
    opti.subject_to(cl.Z[1, 0] == 0.0)
    opti.subject_to(cl.Z[4, 0] == 0.0)
    opti.subject_to(cl.Z[5, 0] == 0.0)
    opti.subject_to(_within(opti, cl.Z[0, 0], problem.V0_bounds))
    opti.subject_to(cl.Z[0, -1] == problem.Vf)
    opti.subject_to(_within(opti, cl.Z[3, -1], problem.final_pitch_rad))
    for h in (cl.Z[5, 1:], cl.Zm[5, :], dv.Z[5, :-1], dv.Zm[5, :]):
        opti.subject_to(h >= 0.0)
    undershoot, drop = cl.Z[5, -1], dv.Z[5, 0]
    if undershoot_cap is None:
        opti.minimize(undershoot + dive_weight * drop + cl.penalty + dv.penalty)
    else:
        opti.subject_to(undershoot <= undershoot_cap)
        opti.minimize(drop + cl.penalty + dv.penalty)
    opti.solver("ipopt", _opti_options(ipopt_options))
    origin = guess.climb.states[0, 4:6]  # the guess in the frame of its lowest point
    for seg, r in ((dv, guess.dive), (cl, guess.climb)):
        states = r.states.copy()
        states[:, 4:6] -= origin
        seg.set_initial(opti, r.t / r.t_final, states, r.controls, r.t_final)
    build = time.perf_counter() - start
    d, c = _solve(opti, [dv, cl], ["dive", "climb"], problem, [drop, undershoot])
    perch_xy = c.states[-1, 4:6].copy()
    wall = time.perf_counter() - start
    out = []
    for r in (d, c):
        states = r.states.copy()
        states[:, 4:6] -= perch_xy
        out.append(
            replace(
                r,
                states=states,
                wall_time_s=wall,
                extra={
                    **r.extra,
                    "method": "joint",
                    "build_time_s": build,
                    "dive_weight": dive_weight,
                    "undershoot_cap": undershoot_cap,
                },
            )
        )
    return PerchResult(out[0], out[1], cruise, method="joint")


def lexicographic_dive(
    model: AircraftModel,
    problem: AircraftProblem,
    interpolants: Mapping[str, Any],
    cruise: CruiseState,
    result: PerchResult,
    *,
    tolerance: float = 1e-3,
    **joint_kwargs: Any,
) -> tuple[PerchResult, dict[str, Any]]:
    """The dissertation's priority exactly (spec §3.4: the undershoot first, then the distance
    from cruise): from the joint optimum ``result``, the least dive altitude with the undershoot
    held within ``tolerance`` (l) of its optimum, on ``result``'s meshes, started where it is
    (:data:`WARM_START_IPOPT_OPTIONS`). The weighted cost of :func:`perch_joint` trades 1 l of
    dive for ``dive_weight`` l of undershoot; this second stage is its limit dive_weight → 0.

    Returns the better of the two (the second stage only if it solved and lowered the dive)
    and a record: the cap, both dive altitudes and undershoots, IPOPT's status and iterations."""
    cap = result.undershoot + tolerance
    options = {**WARM_START_IPOPT_OPTIONS, **(joint_kwargs.pop("ipopt_options", None) or {})}
    meshes = {"dive_mesh": _node_mesh(result.dive), "climb_mesh": _node_mesh(result.climb)}
    second = perch_joint(
        model,
        problem,
        interpolants,
        cruise,
        result,
        **{**joint_kwargs, **meshes},
        undershoot_cap=cap,
        ipopt_options=options,
    )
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
        dd, dc = (local_defects(model, problem, r, interpolants) for r in (second.dive, second.climb))
        entry = {**_mesh_entry(refinement["meshes"][-1]["pass"], second, dd, dc), "stage": "lexicographic"}
        tolerance_pair = tuple(refinement["tolerance"])
        met = all(defect_ratio(d, tolerance_pair).max() <= 1.0 for d in (dd, dc))  # refine_mesh's test
        note = (
            refinement["note"]
            if met == refinement["met"]
            else (
                refinement["note"]
                + ("; " if refinement["note"] else "")
                + f"the lexicographic optimum {'meets' if met else 'does not meet'} the tolerance on the final mesh"
            )
        )
        keep["mesh_refinement"] = {**refinement, "met": met, "note": note, "meshes": [*refinement["meshes"], entry]}
    return replace(
        second,
        dive=replace(second.dive, extra={**second.dive.extra, **keep}),
        climb=replace(second.climb, extra={**second.climb.extra, **keep}),
        climb_only=result.climb_only,
        joint_status=result.joint_status,
    ), record


DIVE_STARTS = ("trim", "cruise")


def _constrain_dive_start(opti, dv: _Segment, cruise: CruiseState, problem: AircraftProblem, dive_start: str) -> None:
    """``"cruise"``: the dive starts in the cruise trim itself (spec §3.4, literally), at any
    (x, h). ``"trim"``: in level trim at any speed (:meth:`_Segment.start_in_level_trim`),
    i.e. after a quasi-steady acceleration along the trim curve from cruise, which costs no
    altitude, only time (spec §3.4: "an unmodelled acceleration to the maximum trim speed
    precedes the dive"). From cruise itself the optimum dive is that acceleration, 16-33
    √(l/g) long, which no mesh the NLP can afford resolves: the optimiser then exploits the
    transcription error (measured per-interval RK45 defects up to 7). Either start may hold
    the cruise's thrust where it exceeds T_max (``dv`` is built with ``start_thrust_max``):
    below the least thrust of level flight (T/W ≈ 0.057 for the ARES-C) no trim exists
    otherwise."""
    if dive_start == "trim":
        dv.start_in_level_trim(opti)
    elif dive_start == "cruise":
        x0 = np.concatenate([cruise.state, [getattr(cruise.controls, n) for n in problem.actuators]])
        not_position = [i for i in range(dv.nx) if i not in (4, 5)]
        opti.subject_to(dv.Z[not_position, 0] == x0[not_position])
    else:
        raise ValueError(f"dive_start must be one of {DIVE_STARTS}, got {dive_start!r}")


@dataclass(frozen=True)
class Resimulation:
    """Adaptive-RK re-integration of a collocated optimum's controls from its initial state."""

    final_state: FloatArray
    optimizer_final_state: FloatArray
    defect: FloatArray
    defect_max: float  # over V, γ, q, θ, x, h (the mixing states are reported in ``defect``)
    completed: bool


def _controlled_rhs(
    model: AircraftModel, problem: AircraftProblem, result: AircraftTrajectory, interpolants: Mapping[str, Any]
) -> Any:
    """d/dt of a phase's state (flight states and actuator angles) under its optimum's
    piecewise-linear controls, with the NLP's own tables evaluated numerically: the right-hand
    side that :func:`resimulate` and :func:`local_defects` integrate."""
    import casadi as ca

    from perchpipe.flight.perching import casadi_rhs

    f = casadi_rhs(model, problem.stall_model, interpolants)
    mesh, W = result.t[0::2], result.controls[0::2]

    def rhs(t, y):
        w = np.array([np.interp(t, mesh, W[:, i]) for i in range(W.shape[1])])
        u = full_controls(ca, problem, ca.DM(y).reshape((-1, 1)), ca.DM(w).reshape((-1, 1)))
        return np.concatenate([np.array(f(y[:9], u)).ravel(), w[1:]])

    return rhs


def resimulate(
    model: AircraftModel,
    problem: AircraftProblem,
    result: AircraftTrajectory,
    interpolants: Mapping[str, Any],
    *,
    rtol: float = 1e-9,
    method: str = "RK45",
) -> Resimulation:
    """Integrate the EOM (the NLP's own tables, evaluated numerically) under the optimum's
    controls with adaptive RK: the defect is the transcription error of the collocation.
    Actuator angles are integrated from their piecewise-linear rates, as in the NLP."""
    rhs = _controlled_rhs(model, problem, result, interpolants)
    stop = lambda t, y: y[0] - 1e-3  # noqa: E731
    stop.terminal = True
    sol = solve_ivp(
        rhs, (0.0, result.t_final), result.states[0], method=method, rtol=rtol, atol=rtol * 1e-2, events=stop
    )
    sim = sol.y[:, -1]
    ref = result.states[-1]
    defect = np.abs(sim - ref)
    return Resimulation(sim, ref.copy(), defect, float(defect[:6].max()), bool(sol.status == 0))


def local_defects(
    model: AircraftModel,
    problem: AircraftProblem,
    result: AircraftTrajectory,
    interpolants: Mapping[str, Any],
    *,
    rtol: float = 1e-9,
    method: str = "RK45",
) -> FloatArray:
    """Per-interval transcription error: RK from each mesh node under the optimum's controls to
    the next node, minus the collocated state there; shape (intervals, states).

    Unlike :func:`resimulate` (open loop over the whole phase), an unstable open-loop mode
    (a statically neutral aircraft, a long dive) cannot amplify it: it is the accuracy of the
    transcription itself, the quantity a finer mesh reduces."""
    rhs = _controlled_rhs(model, problem, result, interpolants)
    mesh, nodes = result.t[0::2], result.states[0::2]

    out = np.empty((mesh.size - 1, nodes.shape[1]))
    for k in range(mesh.size - 1):
        sol = solve_ivp(rhs, (mesh[k], mesh[k + 1]), nodes[k], method=method, rtol=rtol, atol=rtol * 1e-2)
        out[k] = np.abs(sol.y[:, -1] - nodes[k + 1])
    return out


def defect_ratio(defects: FloatArray, tolerance: tuple[float, float]) -> FloatArray:
    """Per interval, the largest per-interval defect (:func:`local_defects`) over its tolerance:
    ``tolerance`` is (flight states V, γ, q, θ, x, h; mixing states), absolute."""
    return np.maximum(defects[:, :6].max(axis=1) / tolerance[0], defects[:, 6:9].max(axis=1) / tolerance[1])


def refine_mesh(
    tau: FloatArray, defects: FloatArray, tolerance: tuple[float, float], target: float = 0.5
) -> FloatArray | None:
    """The mesh with every interval above ``target`` × tolerance (:func:`defect_ratio`) split at
    its midpoint; None if every interval is within the tolerance itself.

    Halving a Hermite–Simpson step divides a smooth interval's local error by about 32 (fifth
    order). The target below 1 leaves a margin: on the finer mesh the optimum moves a little,
    and a sharp event (a surface separating) would otherwise land just above the tolerance in a
    neighbouring interval, pass after pass."""
    ratio = defect_ratio(defects, tolerance)
    if ratio.max() <= 1.0:
        return None
    return np.sort(np.concatenate([tau, 0.5 * (tau[:-1] + tau[1:])[ratio > target]]))


def _phase_defect(defects: FloatArray) -> dict[str, float]:
    return {"flight": float(defects[:, :6].max()), "mixing": float(defects[:, 6:9].max())}


def _node_mesh(r: AircraftTrajectory) -> FloatArray:
    """A phase's mesh nodes normalised to [0, 1] (its samples alternate node, midpoint)."""
    return r.t[0::2] / r.t_final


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
        "dive_defect": _phase_defect(dive_defects),
        "climb_defect": _phase_defect(climb_defects),
    }


def refine_perch(
    model: AircraftModel,
    problem: AircraftProblem,
    interpolants: Mapping[str, Any],
    cruise: CruiseState,
    result: PerchResult,
    *,
    tolerance: tuple[float, float] = (1e-2, 5e-2),
    max_passes: int = 2,
    max_intervals: int = 160,
    basin_tolerance: float = 5e-3,
    **joint_kwargs: Any,
) -> PerchResult:
    """Mesh refinement of a joint optimum on its per-interval defects (Betts' scheme, simplified).

    Each pass measures :func:`local_defects` of both phases, splits the intervals above
    ``tolerance`` (:func:`refine_mesh`) and solves :func:`perch_joint` again on the finer meshes
    from the previous optimum (:data:`WARM_START_IPOPT_OPTIONS`), up to ``max_passes`` times and ``max_intervals`` per phase. The
    result carries ``extra["mesh_refinement"]`` in both phases: one entry per mesh (intervals,
    defects, undershoot, IPOPT status) and whether the tolerance was met. A re-solve that fails,
    or lands in another local optimum (its cost undershoot + dive_weight · dive altitude above
    the previous one's by more than ``basin_tolerance``), ends the refinement; the last
    successful optimum is returned, its record saying so."""
    history: list[dict[str, Any]] = []
    best, met, note = result, False, ""
    weight = float(joint_kwargs.get("dive_weight", 1e-2))

    def cost(r: PerchResult) -> float:
        return r.undershoot + weight * r.dive_altitude

    for n_pass in range(max_passes + 1):
        dd = local_defects(model, problem, best.dive, interpolants)
        dc = local_defects(model, problem, best.climb, interpolants)
        history.append(_mesh_entry(n_pass, best, dd, dc))
        meshes = [refine_mesh(_node_mesh(r), d, tolerance) for r, d in ((best.dive, dd), (best.climb, dc))]
        if meshes[0] is None and meshes[1] is None:
            met = True
            break
        if n_pass == max_passes:
            note = f"tolerance not met after {max_passes} passes"
            break
        meshes = [m if m is not None else _node_mesh(r) for m, r in zip(meshes, (best.dive, best.climb))]
        if max(m.size - 1 for m in meshes) > max_intervals:
            note = f"tolerance not met: the next mesh would exceed {max_intervals} intervals"
            break
        options = {**WARM_START_IPOPT_OPTIONS, **(joint_kwargs.get("ipopt_options") or {})}
        trial = perch_joint(
            model,
            problem,
            interpolants,
            cruise,
            best,
            dive_mesh=meshes[0],
            climb_mesh=meshes[1],
            **{**joint_kwargs, "ipopt_options": options},
        )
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
        if cost(trial) > cost(best) + basin_tolerance:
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
