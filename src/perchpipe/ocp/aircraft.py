"""The full aircraft's perching problem (Sections 3.1–3.4): conventional and morphing, its trim and results.

The state is the nondimensional Chapter 3 state of :mod:`perchpipe.flight.perching` (V, γ, q, θ,
x, h, p_body, p_wing, p_tail) extended by the *actuator angles* that the configuration moves;
their rates are the controls, so the range and rate limits of Table 3.1 are simple bounds:

* ``conventional``: the elevator δe (±20°, ±40°/s); wing incidence, boom and tail incidence
  held at the cruise configuration;
* ``morphing``: wing incidence i_w, boom θ_b and tail incidence θ_t (±20°/s each); δe held at 0.

Thrust T/W ∈ [0, T_max/W] is a control without a rate limit. The phases are built in
:mod:`perchpipe.ocp.aircraft_phases` and :mod:`perchpipe.ocp.perch`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import root

from perchpipe.aero import stall
from perchpipe.aircraft.loads import AircraftModel
from perchpipe.flight.perching import CONTROLS, STATE, PerchControls, Scales, perching_rhs, steady_mixing_states
from perchpipe.ocp.transcription import Layout

FloatArray = NDArray[np.float64]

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
#: the flight states of a phase (the first rows of its state matrix) and the mixing states among them
FLIGHT = Layout(STATE)
MIXING_STATES = ("p_body", "p_wing", "p_tail")
MIXING_ROWS = tuple(FLIGHT.rows(*MIXING_STATES))
#: the flight states judged against the flight tolerance (all but the mixing states)
FLIGHT_ROWS = tuple(FLIGHT.without(*MIXING_STATES))
DIVE_STARTS = ("trim", "cruise")


def rate_name(actuator: str) -> str:
    """The control that moves ``actuator`` (its rate)."""
    return f"d_{actuator}"


@dataclass(frozen=True)
class AircraftProblem:
    """One perching problem of the full aircraft (nondimensional, angles in rad).

    ``ranges`` and ``rates`` hold the actuator range (rad) and rate limit (rad per √(l/g)) of
    every actuator the configuration moves; ``fixed`` the angles of those it does not. The dive
    starts as ``dive_start`` says (:func:`perchpipe.ocp.aircraft_phases.constrain_dive_start`)
    and lasts at most ``dive_max_time``; the joint cost is undershoot + ``dive_weight`` · dive
    altitude, or, with ``undershoot_cap``, the dive altitude with the undershoot capped. The
    sequential dive matches the climb's mixing states within ``mixing_tolerance`` (its soft
    stage penalises the miss with ``soft_weight``).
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
    dive_start: str = "trim"
    dive_max_time: float = 4.0
    dive_weight: float = 1e-2
    undershoot_cap: float | None = None
    mixing_tolerance: float = 1e-3
    soft_weight: float = 100.0

    def __post_init__(self) -> None:
        if self.configuration not in CONFIGURATIONS:
            raise ValueError(f"configuration must be one of {CONFIGURATIONS}, got {self.configuration!r}")
        if not 0.0 < self.V0_bounds[0] <= self.V0_bounds[1]:
            raise ValueError(f"V0_bounds must satisfy 0 < lower <= upper, got {self.V0_bounds}")
        if self.thrust_max < 0 or self.Vf < 0 or self.alpha_max_rad <= 0:
            raise ValueError("thrust_max and Vf must be >= 0 and alpha_max_rad > 0")
        if self.dive_start not in DIVE_STARTS:
            raise ValueError(f"dive_start must be one of {DIVE_STARTS}, got {self.dive_start!r}")
        for name in self.actuators:
            lo, hi = self.ranges[name]
            if not lo < hi or self.rates[name] <= 0:
                raise ValueError(f"actuator {name}: need lower < upper range and a positive rate limit")

    @property
    def actuators(self) -> tuple[str, ...]:
        return ACTUATORS[self.configuration]

    @property
    def states(self) -> Layout:
        """A phase's state rows: the flight states, then the actuator angles."""
        return Layout(STATE + self.actuators)

    @property
    def controls(self) -> Layout:
        """A phase's control rows: T/W, then the actuator rates."""
        return Layout(("thrust_to_weight", *(rate_name(a) for a in self.actuators)))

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
        holds the centre body's share and continues the wings' linearly, each blended with its
        own mixing state (docs/decisions.md)."""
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

    def phase_state(self, problem: AircraftProblem) -> FloatArray:
        """The cruise as a phase state: flight states, then the actuator angles."""
        return np.concatenate([self.state, [getattr(self.controls, n) for n in problem.actuators]])


def cruise_trim(model: AircraftModel, problem: AircraftProblem, alpha_rad: float) -> CruiseState:
    """Level trim at α with the full Chapter 3 model (mixing states at p0): solve V, T and the
    trimming actuator (δe for the conventional aircraft, θ_t for the morphing one, whose δe is
    0) from V̇ = γ̇ = q̇ = 0 at γ = 0, θ = α, q = 0 (the trim of Section 2.4 in Chapter 3's variables)."""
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
    def state_layout(self) -> Layout:
        return Layout(STATE + self.actuators)

    def state(self, name: str) -> FloatArray:
        return self.states[:, self.state_layout[name]]

    def control(self, name: str) -> FloatArray:
        return self.controls[:, Layout(("thrust_to_weight", *(rate_name(a) for a in self.actuators)))[name]]

    @property
    def alpha(self) -> FloatArray:
        return self.state("theta") - self.state("gamma")

    def perch_controls(self, k: int, fixed: PerchControls) -> PerchControls:
        """The :class:`PerchControls` at sample ``k`` (fixed angles from ``fixed``)."""
        values = {"thrust_to_weight": float(self.controls[k, 0])}
        for name in self.actuators:
            values[name] = float(self.state(name)[k])
            if name in _RATE_OF:
                values[_RATE_OF[name]] = float(self.control(rate_name(name))[k])
        return replace(fixed, **values)


@dataclass(frozen=True)
class PerchResult:
    """Both phases of one perching manoeuvre, the perch at (x, h) = (0, 0)."""

    dive: AircraftTrajectory
    climb: AircraftTrajectory
    cruise: CruiseState
    method: str = "joint"  # "joint" (one NLP, :func:`perchpipe.ocp.perch.perch_joint`) or "sequential"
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


def full_controls(ca: Any, problem: AircraftProblem, Z: Any, W: Any) -> Any:
    """The 8 rows of :data:`perchpipe.flight.perching.CONTROLS` from phase states Z and controls W (columns)."""
    n = Z.shape[1]
    states, controls = problem.states, problem.controls
    rows = []
    for name in CONTROLS:
        if name == "thrust_to_weight":
            rows.append(W[controls["thrust_to_weight"], :])
        elif name in problem.actuators:
            rows.append(Z[states[name], :])
        elif name.endswith("_rate"):
            angle = {v: k for k, v in _RATE_OF.items()}[name]
            rows.append(W[controls[rate_name(angle)], :] if angle in problem.actuators else ca.DM.zeros(1, n))
        else:
            rows.append(ca.DM.ones(1, n) * float(getattr(problem.fixed, name)))
    return ca.vertcat(*rows)


def mixing_tau1_hat(model: AircraftModel, problem: AircraftProblem) -> FloatArray:
    """τ̂1 c_i / l per surface (body, wing, tail): τ1_i = this / V in nondimensional time (eq. (3.13))."""
    from perchpipe.flight.perching import surface_chords

    length = Scales.of(model).length_m
    return np.array([problem.stall_model.tau1_chords * c / length for c in surface_chords(model)])
