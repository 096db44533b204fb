"""Longitudinal flight mechanics of the ARES-C (spec §2.3): aerodynamic loads and the 3-DOF EOM.

Loads come from the aero database (:class:`perchpipe.aero.aerotable.AeroDatabase`): the wing-body at
(α, i_w, δa) with the downwash it sheds at the tail's position (θ_b), and the tail at its own
angle of attack

    α_t = α + θ_t − ε(t − l_t/V) + q l_t/V,    ε(t − l_t/V) ≈ ε(α) − (dε/dα) α̇ l_t/V,

so the tail supplies the pitch-rate and downwash-lag (α̇) damping of the Datcom tail-volume
relations physically. The wing-body adds the Datcom wing terms (spec §2.5): ΔC_Lq = (½ + 2 x_w/c̄)
C_Lα,w and a 10 % increment of the tail's C_mq. Forces are moved to the boom-dependent c.g. with
M_y = r_z f_x − r_x f_z in body axes (x forward, z down).

States of :func:`body_rhs`: [u, w, q, θ, x, h] (body velocities m/s, pitch rate rad/s, pitch rad,
north and altitude m). The EOM (spec eqs. 5–10) include the morphing inertia term −İ_y q/I_y.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from perchpipe.aero import stall
from perchpipe.aero.aerotable import BODY_OUTPUTS, AeroDatabase, GridFunction
from perchpipe.aircraft import airframe as ac_mod

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Controls:
    """Control and morphing inputs (radians, newtons); rates feed the inertia term."""

    elevator_rad: float = 0.0
    flaperon_rad: float = 0.0
    incidence_rad: float = 0.0
    boom_rad: float = np.radians(-15.0)
    tail_incidence_rad: float = 0.0
    thrust_N: float = 0.0
    boom_rate_radps: float = 0.0

    def with_(self, **changes: float) -> Controls:
        return replace(self, **changes)


@dataclass(frozen=True)
class Separation:
    """Goman–Khrabrov mixing states of the three surfaces (1 attached, 0 separated, spec §3.2).

    Blended per surface with eq. 15: the centre body at α, the outboard wings at α + i_w, the
    tail at its own α_t. The attached wing-body load is shared between centre body and wings
    by planform area (the database holds them together); separated loads are flat plates.
    """

    p_body: ArrayLike = 1.0
    p_wing: ArrayLike = 1.0
    p_tail: ArrayLike = 1.0
    model: stall.StallModel = stall.StallModel()


@dataclass(frozen=True)
class Loads:
    """Aerodynamic loads at one state (arrays broadcast over the inputs)."""

    lift_N: FloatArray
    drag_N: FloatArray
    moment_cg_Nm: FloatArray
    CL: FloatArray
    CD: FloatArray
    CM: FloatArray
    alpha_tail_rad: FloatArray
    downwash_rad: FloatArray
    in_database: NDArray[np.bool_]
    alpha_wing_rad: FloatArray | None = None


@dataclass(frozen=True, eq=False)
class AircraftModel:
    """Everything the EOM need: aircraft, database interpolants, flow and c.g. placement."""

    aircraft: ac_mod.Aircraft
    f: Mapping[str, GridFunction]
    bounds: Mapping[str, tuple[float, float]]
    S: float
    mac: float
    tail_mac: float
    wing_lift_slope: float
    body_cg_x_m: float
    rho_kgpm3: float
    body_area_fraction: float = 0.0

    @classmethod
    def build(
        cls,
        aircraft: ac_mod.Aircraft,
        database: AeroDatabase,
        *,
        body_cg_x_m: float | None = None,
        rho_kgpm3: float = 1.225,
        method: str = "linear",
    ) -> AircraftModel:
        """Model with the body c.g. at ``body_cg_x_m``; ``None`` places it for the static margin."""
        wing = ac_mod.wing_planform(aircraft.wing)
        f = database.interpolants(method)
        wb = database.wingbody
        bounds = {
            "alpha": (float(wb.alpha_deg.min()), float(wb.alpha_deg.max())),
            "alpha_tail": (float(database.tail.alpha_tail_deg.min()), float(database.tail.alpha_tail_deg.max())),
            "incidence": (float(wb.incidence_deg.min()), float(wb.incidence_deg.max())),
            "boom": (float(wb.boom_deg.min()), float(wb.boom_deg.max())),
        }
        a = np.array([0.0, 4.0])
        nominal = aircraft.nominal
        cla = float(
            np.diff(f["wb_CL"](a, nominal["incidence_deg"], nominal["flaperon_deg"], nominal["boom_deg"]))[0]
            / np.radians(4.0)
        )
        model = cls(
            aircraft,
            f,
            bounds,
            wing.area,
            wing.mean_aerodynamic_chord,
            ac_mod.tail_planform(aircraft.tail).mean_aerodynamic_chord,
            cla,
            0.0,
            rho_kgpm3,
        )
        y = np.linspace(0.0, aircraft.wing.center_body_semispan_m, 2001)
        body = 2.0 * np.trapezoid(ac_mod.wing_chord(aircraft.wing, y), y)
        model = replace(model, body_area_fraction=float(body / wing.area))
        if body_cg_x_m is None:
            body_cg_x_m = place_body_cg(model)
        return replace(model, body_cg_x_m=float(body_cg_x_m))

    def mass(self, boom_rad: ArrayLike) -> ac_mod.MassProperties:
        return ac_mod.mass_properties(self.aircraft, boom_rad, self.body_cg_x_m)


def loads(
    model: AircraftModel,
    V: ArrayLike,
    alpha: ArrayLike,
    q: ArrayLike,
    alpha_dot: ArrayLike,
    c: Controls,
    separation: Separation | None = None,
) -> Loads:
    """Lift, drag (wind axes) and pitching moment about the c.g. (nose-up) at (V, α, q, α̇).

    Without ``separation`` the flow is attached (the database, Chapter 2); with it, each
    surface blends attached and flat-plate loads with its mixing state (Chapter 3, eq. 15).
    """
    ac, f = model.aircraft, model.f
    V, alpha, q, alpha_dot = (np.asarray(x, dtype=float) for x in (V, alpha, q, alpha_dot))
    a_deg = np.degrees(alpha)
    inc, flap, boom = np.degrees(c.incidence_rad), np.degrees(c.flaperon_rad), np.degrees(c.boom_rad)
    # One table query for the point and its ±0.5° neighbours (for dε/dα).
    wb = f["wb_all"](np.stack([a_deg, a_deg + 0.5, a_deg - 0.5]), inc, flap, boom)
    CL_wb, CD_wb, CM_nose = wb[0, ..., 0], wb[0, ..., 1], wb[0, ..., 2]
    body_share = tuple(wb[0, ..., k] for k in BODY_OUTPUTS)
    eps = np.radians(wb[0, ..., 3])
    deps = wb[1, ..., 3] - wb[2, ..., 3]  # per degree = per radian for an angle ratio

    mp = model.mass(c.boom_rad)
    x_t, z_t = ac_mod.tail_position(ac.tail, c.boom_rad)
    arm = x_t - mp.x_cg_m  # tail aft of the c.g.
    a_t = alpha + c.tail_incidence_rad - (eps - deps * alpha_dot * arm / V) + q * arm / V
    at_deg = np.degrees(a_t)
    de = np.degrees(c.elevator_rad)
    tl = f["tail_all"](np.stack([at_deg, at_deg + 0.5, at_deg - 0.5]), de)
    CL_t, CD_t, CM_t = tl[0, ..., 0], tl[0, ..., 1], tl[0, ..., 2]
    tail_slope = (tl[1, ..., 0] - tl[2, ..., 0]) / np.radians(1.0)
    alpha_wing = alpha + c.incidence_rad
    if separation is not None:
        CL_wb, CD_wb, CM_nose, CL_t, CD_t, CM_t = _blend_separated(
            model, alpha, alpha_wing, a_t, separation, (CL_wb, CD_wb, CM_nose), body_share, (CL_t, CD_t, CM_t)
        )

    Q = 0.5 * model.rho_kgpm3 * V**2
    S, mac = model.S, model.mac
    k_t = ac.tail.efficiency * ac.tail.area_m2 / S
    # Datcom wing-body rotary increments (spec §2.5): the tail's own follow from q l_t/V above.
    q_hat = q * mac / (2.0 * V)
    x_w = ac.wing.quarter_chord_x_m - mp.x_cg_m  # wing a.c. aft of the c.g.
    dCL_q = (0.5 + 2.0 * x_w / mac) * model.wing_lift_slope * q_hat
    dCM_q = 0.1 * (-2.0 * k_t * (arm / mac) ** 2 * tail_slope) * q_hat
    L_wb = Q * S * (CL_wb + dCL_q)
    D_wb = Q * S * CD_wb
    L_t, D_t = Q * S * k_t * CL_t, Q * S * k_t * CD_t
    # Body-axis components (x forward, z down) of each surface's force in its own wind axes.
    ca, sa = np.cos(alpha), np.sin(alpha)
    at_flow = alpha - eps  # the tail's local flow direction
    fx_wb, fz_wb = -D_wb * ca + L_wb * sa, -D_wb * sa - L_wb * ca
    fx_t, fz_t = -D_t * np.cos(at_flow) + L_t * np.sin(at_flow), -D_t * np.sin(at_flow) - L_t * np.cos(at_flow)
    # Moments about the c.g.: wing-body loads are referred to the nose (x = 0, z = 0).
    r_nose = (mp.x_cg_m, mp.z_cg_m)  # (r_x forward, r_z down) of the nose from the c.g.
    r_tail = (-(x_t - mp.x_cg_m), -(z_t - mp.z_cg_m))
    M = (
        Q * S * mac * (CM_nose + dCM_q)
        + r_nose[1] * fx_wb
        - r_nose[0] * fz_wb
        + Q * S * k_t * model.tail_mac * CM_t
        + r_tail[1] * fx_t
        - r_tail[0] * fz_t
    )
    fx, fz = fx_wb + fx_t, fz_wb + fz_t
    lift, drag = fx * sa - fz * ca, -fx * ca - fz * sa
    lo, hi = model.bounds["alpha"]
    tlo, thi = model.bounds["alpha_tail"]
    inside = (a_deg >= lo) & (a_deg <= hi) & (at_deg >= tlo) & (at_deg <= thi)
    return Loads(lift, drag, M, lift / (Q * S), drag / (Q * S), M / (Q * S * mac), a_t, eps, inside, alpha_wing)


def _blend_separated(model, alpha, alpha_wing, alpha_tail, sep, wingbody, body_share, tail):
    """Eq. 15 per surface; separated loads are flat plates at each surface's own angle.

    ``wingbody`` and ``body_share`` are the attached (C_L, C_D, C_M,nose) of the whole
    wing-body and of the centre body's stations; the wings' attached share is the difference.
    The plates carry each part's area fraction of S.
    """
    CL_t, CD_t, CM_t = tail
    ac = model.aircraft
    fb = model.body_area_fraction
    fw = 1.0 - fb
    wing = ac.wing
    c_body = wing.center_body_chord_m
    c_wing = 0.5 * (wing.root_chord_m + wing.tip_chord_m)
    x_c4 = wing.quarter_chord_x_m
    ca, sa = np.cos(alpha), np.sin(alpha)

    def plate(a, chord, fraction):
        cl, cd, cm = stall.separated_coefficients(a, sep.model)
        # moment about the nose on S c̄: section moment plus the quarter-chord force's arm
        cm_nose = fraction * (cm * chord - x_c4 * (cl * ca + cd * sa)) / model.mac
        return fraction * cl, fraction * cd, cm_nose

    body, wings = plate(alpha, c_body, fb), plate(alpha_wing, c_wing, fw)
    pb, pw, pt = (np.asarray(p, dtype=float) for p in (sep.p_body, sep.p_wing, sep.p_tail))
    blended_wb = [
        pb * att_body + (1.0 - pb) * b + pw * (att - att_body) + (1.0 - pw) * w
        for att, att_body, b, w in zip(wingbody, body_share, body, wings)
    ]
    cl_p, cd_p, cm_p = stall.separated_coefficients(alpha_tail, sep.model)
    k = ac.tail.pitch_factor  # the V-tail's pitch-plane share, as for the attached table
    return (*blended_wb, stall.blend(CL_t, k * cl_p, pt), stall.blend(CD_t, cd_p, pt), stall.blend(CM_t, k * cm_p, pt))


def place_body_cg(model: AircraftModel) -> float:
    """Body c.g. x such that the aircraft's c.g. is ``static_margin`` c̄ ahead of the neutral point.

    Neutral point in the nominal configuration at α = 2°: x_np = x_cg − (dC_M/dC_L) c̄, which
    is independent of where the c.g. is put, so one evaluation with a trial c.g. suffices.
    """
    ac = model.aircraft
    nom = ac.nominal
    c = Controls(
        flaperon_rad=np.radians(nom["flaperon_deg"]),
        incidence_rad=np.radians(nom["incidence_deg"]),
        boom_rad=np.radians(nom["boom_deg"]),
        tail_incidence_rad=np.radians(nom["tail_incidence_deg"]),
        elevator_rad=np.radians(nom["elevator_deg"]),
    )
    trial = replace(model, body_cg_x_m=ac.wing.quarter_chord_x_m)
    alpha = np.radians([1.5, 2.5])
    ld = loads(trial, 10.0, alpha, 0.0, 0.0, c)
    x_cg = float(trial.mass(c.boom_rad).x_cg_m)
    x_np = x_cg - float(np.diff(ld.CM)[0] / np.diff(ld.CL)[0]) * model.mac
    target = x_np - ac.mass.static_margin * model.mac
    # x_cg is affine in the body c.g.: solve m_body x_b + (rest) = M x_target.
    m_body = ac.mass_kg - ac.mass.tail_mass_kg - ac.mass.boom_mass_kg
    other = x_cg * ac.mass_kg - m_body * trial.body_cg_x_m
    return float((target * ac.mass_kg - other) / m_body)


def neutral_point(model: AircraftModel, c: Controls, alpha_rad: float = np.radians(2.0)) -> float:
    """Stick-fixed neutral point x_np (m aft of the nose) at α for the controls ``c``."""
    alpha = np.array([alpha_rad - 0.0087, alpha_rad + 0.0087])
    ld = loads(model, 10.0, alpha, 0.0, 0.0, c)
    return float(model.mass(c.boom_rad).x_cg_m) - float(np.diff(ld.CM)[0] / np.diff(ld.CL)[0]) * model.mac


def body_rhs(model: AircraftModel, state: ArrayLike, c: Controls) -> FloatArray:
    """d/dt [u, w, q, θ, x, h] (spec eqs. 5–10, thrust along body x, no mass change).

    α̇ appears on both sides through the downwash lag; the loads are affine in α̇ to first
    order, so α̇ is solved from two probes (α̇ = 0 and 0.1 rad/s) and the loads are then
    evaluated at the solved α̇.
    """
    u, w, q, theta, _, _ = np.asarray(state, dtype=float)
    ac = model.aircraft
    m, g = ac.mass_kg, ac.gravity_mps2
    V = np.hypot(u, w)
    alpha = np.arctan2(w, u)
    mp = model.mass(c.boom_rad)
    Iy, dIy = float(mp.Iy_kgm2), float(mp.dIy_dboom_kgm2)

    def accel(alpha_dot: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        ld = loads(model, V, alpha, q, alpha_dot, c)
        ca, sa = np.cos(alpha), np.sin(alpha)
        fx = c.thrust_N - ld.drag_N * ca + ld.lift_N * sa
        fz = -ld.drag_N * sa - ld.lift_N * ca
        u_dot = fx / m - w * q - g * np.sin(theta)
        w_dot = fz / m + u * q + g * np.cos(theta)
        q_dot = (ld.moment_cg_Nm - dIy * c.boom_rate_radps * q) / Iy
        return u_dot, w_dot, q_dot

    # α̇ = r(α̇) with r affine to first order: two probes (α̇ = 0 and 0.1 rad/s, small enough
    # to keep the tail in its local linear range) in one vectorised call.
    probe = 0.1
    ud, wd, _ = accel(np.array([0.0, probe]))
    r0, r1 = (u * wd - w * ud) / V**2
    alpha_dot = r0 / (1.0 - (r1 - r0) / probe)
    u_dot, w_dot, q_dot = (float(x) for x in accel(np.float64(alpha_dot)))
    x_dot = u * np.cos(theta) + w * np.sin(theta)
    h_dot = u * np.sin(theta) - w * np.cos(theta)
    return np.array([u_dot, w_dot, q_dot, q, x_dot, h_dot])


def stability_state(state: ArrayLike) -> FloatArray:
    """[u, w, q, θ, ...] -> [V, α, q, θ]."""
    u, w, q, theta = np.asarray(state, dtype=float)[:4]
    return np.array([np.hypot(u, w), np.arctan2(w, u), q, theta])


def body_state(V: float, alpha: float, q: float, theta: float, x: float = 0.0, h: float = 0.0) -> FloatArray:
    return np.array([V * np.cos(alpha), V * np.sin(alpha), q, theta, x, h])


ControlSchedule = Callable[[float], Controls]
