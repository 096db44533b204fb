"""Chapter 3 equations of motion: nondimensional longitudinal dynamics with dynamic stall.

Equations (3.1)–(3.7) with the scalings l = 2m/(ρS), V in √(gl), t in √(l/g), T in mg, x and
h in l, and one Goman–Khrabrov mixing state per surface, (3.13) (centre body at α, wings at
α + i_w, tail at α_t), blended loads from :func:`perchpipe.aircraft.loads.aero_state`. Written
once (:func:`perching_terms`) over the backend: :func:`perching_rhs` on NumPy arrays,
:func:`casadi_rhs` the CasADi Function for collocation.

State (:data:`STATE`): V, γ, q, θ, x, h, p_body, p_wing, p_tail (nondimensional; angles rad).
Controls (:class:`PerchControls`): thrust T/W, wing incidence, boom, tail incidence, elevator,
and the rates of the three morphing angles (they enter the surfaces' α̇ and the inertia term).

    V̇ = T cos α − C_D V² − sin γ
    γ̇ = T sin α / V + C_L V − cos γ / V
    q̇ = κ C_M V² − (İ_y/I_y) q,        κ = m l c̄ / I_y(θ_b)
    θ̇ = q,  ẋ = V cos γ,  ḣ = V sin γ,  α = θ − γ
    ṗ_i = (p0(α_i − τ2 α̇_i) − p_i)/τ1,  τ_k = τ̂_k c_i/V   (3.13)

The −(İ_y/I_y) q term is the morphing inertia term of Chapter 2 ((2.9)), kept so the two
chapters' models agree; (3.3) omits it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from perchpipe.aero import stall
from perchpipe.aero.database import CasadiLookup
from perchpipe.aircraft.loads import AircraftModel, Controls, Separation, aero_state, loads
from perchpipe.backend import CASADI, NUMPY
from perchpipe.flight.dynamics import ALPHA_DOT_PROBE, two_probes

FloatArray = NDArray[np.float64]

STATE = ("V", "gamma", "q", "theta", "x", "h", "p_body", "p_wing", "p_tail")


@dataclass(frozen=True)
class PerchControls:
    """Controls in radians and T/W; rates in rad per nondimensional time unit √(l/g)."""

    thrust_to_weight: float = 0.0
    incidence_rad: float = 0.0
    boom_rad: float = np.radians(-15.0)
    tail_incidence_rad: float = np.radians(-15.0)  # from the boom: level tail at θ_b = θ_t
    elevator_rad: float = 0.0
    incidence_rate: float = 0.0
    boom_rate: float = 0.0
    tail_incidence_rate: float = 0.0


@dataclass(frozen=True)
class Scales:
    """Reference quantities of the nondimensional system (the scalings of (3.1)–(3.7))."""

    length_m: float  # l = 2m/(ρS)
    speed_mps: float  # √(g l)
    time_s: float  # √(l/g)

    @classmethod
    def of(cls, model: AircraftModel) -> Scales:
        l = 2.0 * model.aircraft.mass_kg / (model.rho_kgpm3 * model.S)
        g = model.aircraft.gravity_mps2
        return cls(l, float(np.sqrt(g * l)), float(np.sqrt(l / g)))


def _controls(c: PerchControls, weight_N: float, time_s: float, flaperon_rad: float = 0.0) -> Controls:
    """The loads' :class:`Controls` of the perching controls (the boom rate made dimensional, ``time_s`` = √(l/g))."""
    return Controls(
        elevator_rad=c.elevator_rad,
        flaperon_rad=flaperon_rad,
        incidence_rad=c.incidence_rad,
        boom_rad=c.boom_rad,
        tail_incidence_rad=c.tail_incidence_rad,
        thrust_N=c.thrust_to_weight * weight_N,
        boom_rate_radps=c.boom_rate / time_s,
    )


def surface_chords(model: AircraftModel) -> tuple[float, float, float]:
    """Chords that set the mixing time constants: centre body, mean outboard wing, tail."""
    w = model.aircraft.wing
    return w.center_body_chord_m, 0.5 * (w.root_chord_m + w.tip_chord_m), model.tail_mac


def perching_terms(
    model: AircraftModel,
    stall_model: stall.StallModel,
    state: Any,
    c: PerchControls,
    xp: Any = NUMPY,
    lookup: Any = None,
    flaperon_rad: float = 0.0,
) -> tuple[Any, tuple[Any, Any, Any, Any]]:
    """d/dt :data:`STATE` (nondimensional time, the module docstring) and the blended
    (C_L, C_D, C_M, α_tail) at the state, on the backend ``xp`` (``lookup`` as in
    :func:`perchpipe.aircraft.loads.aero_state`).

    α̇ = q − γ̇ and γ̇ depends on α̇ through the tail's downwash lag: affine to first order,
    solved from two probes (as in :func:`perchpipe.flight.dynamics.body_rhs`).
    """
    x = np.asarray(state, dtype=float) if xp is NUMPY else state
    V, gamma, q, theta, pb, pw, pt = (x[STATE.index(n)] for n in ("V", "gamma", "q", "theta", *STATE[6:]))
    ac = model.aircraft
    sc = Scales.of(model)
    alpha = theta - gamma
    V_d, q_d = V * sc.speed_mps, q / sc.time_s
    ctrl = _controls(c, ac.weight_N, sc.time_s, flaperon_rad)
    aero = aero_state(model, V_d, alpha, q_d, ctrl, Separation(pb, pw, pt, stall_model), xp, lookup)
    T = c.thrust_to_weight

    def gamma_dot(alpha_dot_d: Any) -> Any:
        return T * xp.sin(alpha) / V + aero.at(alpha_dot_d).CL * V - xp.cos(gamma) / V

    probe = ALPHA_DOT_PROBE  # rad/s
    g0, g1 = two_probes(gamma_dot, probe, xp)
    slope = (g1 - g0) / probe / sc.time_s  # d γ̇*/d α̇*, since α̇* = α̇ √(l/g)
    alpha_dot = (q - g0) / (1.0 + slope)  # nondimensional α̇ = q − γ̇(α̇)
    ld = aero.at(alpha_dot / sc.time_s)
    CL, CD, CM, a_t = ld.CL, ld.CD, ld.CM, ld.alpha_tail_rad
    mp = aero.mass
    kappa = ac.mass_kg * sc.length_m * model.mac / mp.Iy_kgm2
    # Goman–Khrabrov states, (3.13), τ = τ̂ c/V in nondimensional time: τ̂ (c/l)/V.
    chords = surface_chords(model)
    angles = (alpha, alpha + c.incidence_rad, a_t)
    rates = (
        alpha_dot,
        alpha_dot + c.incidence_rate,
        alpha_dot + c.boom_rate - c.tail_incidence_rate,
    )  # α_t: α + θ_b − θ_t
    p_dot = [
        stall.mixing_rate(p, a, ad, V, chord / sc.length_m, stall_model, xp)
        for p, a, ad, chord in zip((pb, pw, pt), angles, rates, chords)
    ]
    xdot = xp.stack(
        [
            T * xp.cos(alpha) - CD * V**2 - xp.sin(gamma),
            T * xp.sin(alpha) / V + CL * V - xp.cos(gamma) / V,
            kappa * CM * V**2 - mp.dIy_dboom_kgm2 * c.boom_rate / mp.Iy_kgm2 * q,
            q,
            V * xp.cos(gamma),
            V * xp.sin(gamma),
            *p_dot,
        ]
    )
    return xdot, (CL, CD, CM, a_t)


def perching_rhs(model: AircraftModel, stall_model: stall.StallModel, state: ArrayLike, c: PerchControls) -> FloatArray:
    """d/dt of :data:`STATE` in nondimensional time on NumPy arrays (see the module docstring)."""
    return perching_terms(model, stall_model, state, c)[0]


def steady_mixing_states(
    model: AircraftModel, stall_model: stall.StallModel, alpha_rad: float, c: PerchControls, V: float = 1.0
) -> tuple[float, float, float]:
    """p0 of each surface at α with no rates: the mixing states of a steady flight condition."""
    ld = loads(
        model,
        V * Scales.of(model).speed_mps,
        alpha_rad,
        0.0,
        0.0,
        _controls(c, model.aircraft.weight_N, Scales.of(model).time_s),
    )
    angles = (alpha_rad, alpha_rad + c.incidence_rad, float(ld.alpha_tail_rad))
    return tuple(float(stall.steady_mixing(a, stall_model)) for a in angles)  # type: ignore[return-value]


#: Order of the symbolic controls: T/W, i_w, θ_b, θ_t, δe (rad), then the three morphing rates.
CONTROLS = (
    "thrust_to_weight",
    "incidence_rad",
    "boom_rad",
    "tail_incidence_rad",
    "elevator_rad",
    "incidence_rate",
    "boom_rate",
    "tail_incidence_rate",
)


def casadi_rhs(
    model: AircraftModel,
    stall_model: stall.StallModel,
    interpolants: Mapping[str, Any],
    flaperon_rad: float = 0.0,
    with_coefficients: bool = False,
):
    """:func:`perching_terms` on CasADi symbols: a Function ``f(x[9], u[8]) -> ẋ[9]`` for collocation.

    ``u`` is ordered as :data:`CONTROLS`; ``interpolants`` from
    :func:`perchpipe.aero.database.casadi_interpolants`. ``with_coefficients`` adds a second
    output ``[C_L, C_D, C_M, α_tail]`` (the blended loads at the state, e.g. for the elevator
    authority of Fig. 3.23).
    """
    import casadi as ca

    x = ca.MX.sym("x", len(STATE))
    u = ca.MX.sym("u", len(CONTROLS))
    c = PerchControls(*(u[i] for i in range(len(CONTROLS))))
    xdot, coefficients = perching_terms(
        model, stall_model, x, c, CASADI, CasadiLookup(interpolants), flaperon_rad=flaperon_rad
    )
    if with_coefficients:
        return ca.Function(
            "perching_rhs", [x, u], [xdot, ca.vertcat(*coefficients)], ["x", "u"], ["xdot", "coefficients"]
        )
    return ca.Function("perching_rhs", [x, u], [xdot], ["x", "u"], ["xdot"])
