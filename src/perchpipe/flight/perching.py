"""Chapter 3 equations of motion: nondimensional longitudinal dynamics with dynamic stall.

Spec §3.1 (eqs. 1–7) with the scalings l = 2m/(ρS), V in √(gl), t in √(l/g), T in mg, x and
h in l, and spec §3.2: one Goman–Khrabrov mixing state per surface (centre body at α, wings
at α + i_w, tail at α_t), blended loads from :func:`perchpipe.flight.dynamics.loads`.

State (:data:`STATE`): V, γ, q, θ, x, h, p_body, p_wing, p_tail (nondimensional; angles rad).
Controls (:class:`PerchControls`): thrust T/W, wing incidence, boom, tail incidence, elevator,
and the rates of the three morphing angles (they enter the surfaces' α̇ and the inertia term).

    V̇ = T cos α − C_D V² − sin γ
    γ̇ = T sin α / V + C_L V − cos γ / V
    q̇ = κ C_M V² − (İ_y/I_y) q,        κ = m l c̄ / I_y(θ_b)
    θ̇ = q,  ẋ = V cos γ,  ḣ = V sin γ,  α = θ − γ
    ṗ_i = (p0(α_i − τ2 α̇_i) − p_i)/τ1,  τ_k = τ̂_k c_i/V   (eq. 13)

The −(İ_y/I_y) q term is the morphing inertia term of Chapter 2 (spec §2.3 eq. 9), kept so the
two chapters' models agree; spec §3.1 omits it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from perchpipe.aero import stall
from perchpipe.aero.aerotable import BODY_OUTPUTS
from perchpipe.flight.dynamics import AircraftModel, Controls, Loads, Separation, loads

FloatArray = NDArray[np.float64]

STATE = ("V", "gamma", "q", "theta", "x", "h", "p_body", "p_wing", "p_tail")


@dataclass(frozen=True)
class PerchControls:
    """Controls in radians and T/W; rates in rad per nondimensional time unit √(l/g)."""

    thrust_to_weight: float = 0.0
    incidence_rad: float = 0.0
    boom_rad: float = np.radians(-15.0)
    tail_incidence_rad: float = 0.0
    elevator_rad: float = 0.0
    incidence_rate: float = 0.0
    boom_rate: float = 0.0
    tail_incidence_rate: float = 0.0


@dataclass(frozen=True)
class Scales:
    """Reference quantities of the nondimensional system (spec §3.1)."""

    length_m: float  # l = 2m/(ρS)
    speed_mps: float  # √(g l)
    time_s: float  # √(l/g)

    @classmethod
    def of(cls, model: AircraftModel) -> Scales:
        l = 2.0 * model.aircraft.mass_kg / (model.rho_kgpm3 * model.S)
        g = model.aircraft.gravity_mps2
        return cls(l, float(np.sqrt(g * l)), float(np.sqrt(l / g)))


def _controls(c: PerchControls, weight_N: float) -> Controls:
    return Controls(
        elevator_rad=c.elevator_rad,
        incidence_rad=c.incidence_rad,
        boom_rad=c.boom_rad,
        tail_incidence_rad=c.tail_incidence_rad,
        thrust_N=c.thrust_to_weight * weight_N,
    )


def surface_chords(model: AircraftModel) -> tuple[float, float, float]:
    """Chords that set the mixing time constants: centre body, mean outboard wing, tail."""
    w = model.aircraft.wing
    return w.center_body_chord_m, 0.5 * (w.root_chord_m + w.tip_chord_m), model.tail_mac


def perching_rhs(model: AircraftModel, stall_model: stall.StallModel, state: ArrayLike, c: PerchControls) -> FloatArray:
    """d/dt of :data:`STATE` in nondimensional time (see the module docstring)."""
    V, gamma, q, theta, _, _, pb, pw, pt = np.asarray(state, dtype=float)
    sc = Scales.of(model)
    alpha = theta - gamma
    V_d, q_d = V * sc.speed_mps, q / sc.time_s
    ctrl = _controls(c, model.aircraft.weight_N)
    sep = Separation(pb, pw, pt, stall_model)

    def gamma_dot(alpha_dot_d: FloatArray) -> tuple[FloatArray, Loads]:
        ld = loads(model, V_d, alpha, q_d, alpha_dot_d, ctrl, sep)
        return c.thrust_to_weight * np.sin(alpha) / V + ld.CL * V - np.cos(gamma) / V, ld

    # α̇ = q − γ̇ and γ̇ depends on α̇ through the tail's downwash lag: affine to first order,
    # solved from two probes in one vectorised call (as in dynamics.body_rhs).
    probe = 0.1  # rad/s
    gd, _ = gamma_dot(np.array([0.0, probe]))
    slope = (gd[1] - gd[0]) / probe / sc.time_s  # d γ̇*/d α̇*, since α̇* = α̇ √(l/g)
    alpha_dot = (q - gd[0]) / (1.0 + slope)  # nondimensional α̇ = q − γ̇(α̇)
    gdot, ld = gamma_dot(np.float64(alpha_dot / sc.time_s))
    CL, CD, CM = float(ld.CL), float(ld.CD), float(ld.CM)
    T = c.thrust_to_weight
    mp = model.mass(c.boom_rad)
    Iy = float(mp.Iy_kgm2)
    kappa = model.aircraft.mass_kg * sc.length_m * model.mac / Iy
    Iy_dot_over_Iy = float(mp.dIy_dboom_kgm2) * c.boom_rate / Iy
    # Goman–Khrabrov states, eq. 13, τ = τ̂ c/V in nondimensional time: τ̂ (c/l)/V.
    chords = surface_chords(model)
    angles = (alpha, alpha + c.incidence_rad, float(ld.alpha_tail_rad))
    rates = (alpha_dot, alpha_dot + c.incidence_rate, alpha_dot + c.tail_incidence_rate)
    p_dot = [
        float(stall.mixing_rate(p, a, ad, V, chord / sc.length_m, stall_model))
        for p, a, ad, chord in zip((pb, pw, pt), angles, rates, chords)
    ]
    return np.array(
        [
            T * np.cos(alpha) - CD * V**2 - np.sin(gamma),
            float(gdot),
            kappa * CM * V**2 - Iy_dot_over_Iy * q,
            q,
            V * np.cos(gamma),
            V * np.sin(gamma),
            *p_dot,
        ]
    )


def steady_mixing_states(
    model: AircraftModel, stall_model: stall.StallModel, alpha_rad: float, c: PerchControls, V: float = 1.0
) -> tuple[float, float, float]:
    """p0 of each surface at α with no rates: the mixing states of a steady flight condition."""
    ld = loads(model, V * Scales.of(model).speed_mps, alpha_rad, 0.0, 0.0, _controls(c, model.aircraft.weight_N))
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


def symbolic_rhs(
    model: AircraftModel,
    stall_model: stall.StallModel,
    interpolants: dict,
    flaperon_rad: float = 0.0,
    with_coefficients: bool = False,
):
    """CasADi twin of :func:`perching_rhs`: a Function ``f(x[9], u[8]) -> ẋ[9]`` for collocation.

    ``with_coefficients`` adds a second output ``[C_L, C_D, C_M, α_tail]`` (the blended loads at
    the state, e.g. for the elevator authority of Fig. 3.23).

    ``interpolants`` from :func:`perchpipe.aero.aerotable.casadi_interpolants`. The expressions mirror
    :func:`perchpipe.flight.dynamics.loads` (with separation) and :func:`perching_rhs` term by term;
    ``tests/test_perching.py`` checks the two agree at random states.
    """
    import casadi as ca

    from perchpipe.aircraft.airframe import mass_properties

    xp = stall.CASADI
    ac = model.aircraft
    sc = Scales.of(model)
    x = ca.MX.sym("x", 9)
    u = ca.MX.sym("u", 8)
    V, gamma, q, theta = x[0], x[1], x[2], x[3]
    pb, pw, pt = x[6], x[7], x[8]
    T, inc, boom, tinc, elev, inc_rate, _boom_rate, tinc_rate = (u[i] for i in range(8))
    alpha = theta - gamma
    V_d, q_d = V * sc.speed_mps, q / sc.time_s
    deg = 180.0 / np.pi
    a_deg = alpha * deg
    flap_deg = np.degrees(flaperon_rad)

    def alpha_slope(name, column, point):
        """∂(output ``column``)/∂α per degree of lookup ``name`` at ``point`` (α first): the
        spline's exact derivative where the interpolants carry it (the B-splines), else the
        central difference over ±0.5° of :func:`perchpipe.flight.dynamics.loads` (the linear tables)."""
        if f"{name}_slope" in interpolants:
            return interpolants[f"{name}_slope"](point)
        shift = ca.DM([0.5] + [0.0] * (point.shape[0] - 1))
        return interpolants[name](point + shift)[column] - interpolants[name](point - shift)[column]

    wb_at = ca.vertcat(a_deg, inc * deg, flap_deg, boom * deg)
    wb = interpolants["wb"](wb_at)
    CL_att, CD_att, CM_att = wb[0], wb[1], wb[2]
    body_att = tuple(wb[k] for k in BODY_OUTPUTS)  # the centre body's share; the wings' is the rest
    eps = wb[3] / deg
    deps = alpha_slope("wb", 3, wb_at)
    mp = mass_properties(ac, boom, model.body_cg_x_m, xp)
    x_t = ac.tail.hinge_x_m + ac.tail.boom_length_m * ca.cos(boom)
    z_t = ac.tail.hinge_z_m - ac.tail.boom_length_m * ca.sin(boom)
    arm = x_t - mp.x_cg_m
    S, mac = model.S, model.mac
    k_t = ac.tail.efficiency * ac.tail.area_m2 / S
    fb, fw = model.body_area_fraction, 1.0 - model.body_area_fraction
    wing = ac.wing
    c_body, c_wing, x_c4 = (
        wing.center_body_chord_m,
        0.5 * (wing.root_chord_m + wing.tip_chord_m),
        wing.quarter_chord_x_m,
    )
    ca_, sa_ = ca.cos(alpha), ca.sin(alpha)

    def plate(a, chord, fraction):
        cl, cd, cm = stall.separated_coefficients(a, stall_model, xp)
        return fraction * cl, fraction * cd, fraction * (cm * chord - x_c4 * (cl * ca_ + cd * sa_)) / mac

    body, wings = plate(alpha, c_body, fb), plate(alpha + inc, c_wing, fw)
    CL_wb, CD_wb, CM_nose = (
        pb * att_body + (1 - pb) * b + pw * (att - att_body) + (1 - pw) * w
        for att, att_body, b, w in zip((CL_att, CD_att, CM_att), body_att, body, wings)
    )

    def coefficients(alpha_dot_d):
        a_t = alpha + tinc - (eps - deps * alpha_dot_d * arm / V_d) + q_d * arm / V_d
        tail_at = ca.vertcat(a_t * deg, elev * deg)
        tl = interpolants["tail"](tail_at)
        tail_slope = alpha_slope("tail", 0, tail_at) * deg  # per radian
        cl_p, cd_p, cm_p = stall.separated_coefficients(a_t, stall_model, xp)
        k = ac.tail.pitch_factor
        CL_t = stall.blend(tl[0], k * cl_p, pt)
        CD_t = stall.blend(tl[1], cd_p, pt)
        CM_t = stall.blend(tl[2], k * cm_p, pt)
        q_hat = q_d * mac / (2.0 * V_d)
        x_w = wing.quarter_chord_x_m - mp.x_cg_m
        dCL_q = (0.5 + 2.0 * x_w / mac) * model.wing_lift_slope * q_hat
        dCM_q = 0.1 * (-2.0 * k_t * (arm / mac) ** 2 * tail_slope) * q_hat
        cl_wb, cd_wb = CL_wb + dCL_q, CD_wb
        flow = alpha - eps
        fx_wb, fz_wb = -cd_wb * ca_ + cl_wb * sa_, -cd_wb * sa_ - cl_wb * ca_
        fx_t = k_t * (-CD_t * ca.cos(flow) + CL_t * ca.sin(flow))
        fz_t = k_t * (-CD_t * ca.sin(flow) - CL_t * ca.cos(flow))
        rx_t, rz_t = -(x_t - mp.x_cg_m), -(z_t - mp.z_cg_m)
        cm = (
            CM_nose
            + dCM_q
            + (mp.z_cg_m * fx_wb - mp.x_cg_m * fz_wb) / mac
            + k_t * model.tail_mac / mac * CM_t
            + (rz_t * fx_t - rx_t * fz_t) / mac
        )
        fx, fz = fx_wb + fx_t, fz_wb + fz_t
        return fx * sa_ - fz * ca_, -fx * ca_ - fz * sa_, cm, a_t

    def gamma_dot(alpha_dot_d):
        cl, _, _, _ = coefficients(alpha_dot_d)
        return T * ca.sin(alpha) / V + cl * V - ca.cos(gamma) / V

    probe = 0.1
    g0, g1 = gamma_dot(0.0), gamma_dot(probe)
    slope = (g1 - g0) / probe / sc.time_s
    alpha_dot = (q - g0) / (1.0 + slope)
    CL, CD, CM, a_t = coefficients(alpha_dot / sc.time_s)
    kappa = ac.mass_kg * sc.length_m * mac / mp.Iy_kgm2
    chords = surface_chords(model)
    angles = (alpha, alpha + inc, a_t)
    rates = (alpha_dot, alpha_dot + inc_rate, alpha_dot + tinc_rate)
    p_dot = [
        stall.mixing_rate(p, a, ad, V, chord / sc.length_m, stall_model, xp)
        for p, a, ad, chord in zip((pb, pw, pt), angles, rates, chords)
    ]
    xdot = ca.vertcat(
        T * ca.cos(alpha) - CD * V**2 - ca.sin(gamma),
        T * ca.sin(alpha) / V + CL * V - ca.cos(gamma) / V,
        kappa * CM * V**2 - mp.dIy_dboom_kgm2 * _boom_rate / mp.Iy_kgm2 * q,
        q,
        V * ca.cos(gamma),
        V * ca.sin(gamma),
        *p_dot,
    )
    if with_coefficients:
        return ca.Function(
            "perching_rhs", [x, u], [xdot, ca.vertcat(CL, CD, CM, a_t)], ["x", "u"], ["xdot", "coefficients"]
        )
    return ca.Function("perching_rhs", [x, u], [xdot], ["x", "u"], ["xdot"])
