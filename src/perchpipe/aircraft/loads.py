"""Aerodynamic loads of the ARES-C at one flight state, written once over an array backend.

The wing-body comes from the database at (α, i_w, δa, θ_b) with the downwash ε it sheds at the
tail, and the tail at its own angle of attack

    α_t = α + θ_b − θ_t − p_wb ε(t − l_t/V) + [(q l_t + ẇ_b) cos α − (q z_t + u̇_b) sin α]/V,
    ε(t − l_t/V) ≈ ε(α) − (dε/dα) α̇ l_t/V,

with θ_t measured from the boom (positive leading edge down), so that the tail's incidence to the
fuselage axis is θ_b − θ_t and Table 3.1's nominal θ_b = θ_t = −15° is a level tail. The bracket is
the normal velocity at the tail from the body's pitch rate (arm l_t aft, z_t below the c.g.) and
from the boom's own rotation, the plunge (u̇_b, ẇ_b) = θ̇_b (L_b sin θ_b + ∂x_cg/∂θ_b, L_b cos θ_b +
∂z_cg/∂θ_b) forward and down: the tail's velocity relative to the c.g., which moves with the boom.
The tail supplies the pitch-rate and downwash-lag (α̇) damping of the Datcom tail-volume relations
physically. The wing-body adds the Datcom wing rotary terms ΔC_Lq = (½ + 2 x_w/c̄) C_Lα,w q̂ and a
10 % increment of the tail's C_mq, the constant parasite drag C_D0 of the fuselage, boom and struts,
and a lift-dependent drag ΔK C_L² beyond the lifting line's (interference, trim drag). In separated
flow (Chapter 3) each surface blends its attached and flat-plate loads with its own mixing state,
(3.15): the centre body at α, the outboard wings at α + i_w, the tail at α_t; the downwash and the
Datcom wing-body increments, attached-flow quantities, are scaled by the wing- body's attached share
p_wb (the area-weighted mixing state of centre body and wings). Forces are moved to the boom-
dependent c.g. with M_y = r_z f_x − r_x f_z in body axes (x forward, z down). Equations:
docs/methods/ch2-aircraft.md.

:func:`aero_state` holds the physics, on NumPy arrays (``xp = NUMPY``, the :class:`NumpyLookup`
of the model's GridFunctions) or on CasADi symbols (``xp = CASADI`` with a :class:`CasadiLookup`);
:func:`loads` is its NumPy front for simulation, trim and stability.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from perchpipe.aero import stall
from perchpipe.aero.database import BODY_OUTPUTS, AeroDatabase, GridFunction, NumpyLookup
from perchpipe.aircraft import airframe as ac_mod
from perchpipe.backend import NUMPY

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Controls:
    """Control and morphing inputs (radians, newtons); rates feed the inertia term."""

    elevator_rad: float = 0.0
    flaperon_rad: float = 0.0
    incidence_rad: float = 0.0
    boom_rad: float = np.radians(-15.0)
    tail_incidence_rad: float = np.radians(-15.0)  # from the boom, leading edge down: level tail at θ_b = θ_t
    thrust_N: float = 0.0
    boom_rate_radps: float = 0.0

    def with_(self, **changes: float) -> Controls:
        return replace(self, **changes)


@dataclass(frozen=True)
class Separation:
    """Goman–Khrabrov mixing states of the three surfaces (1 attached, 0 separated, (3.13)).

    Blended per surface with (3.15): the centre body at α, the outboard wings at α + i_w, the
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


class LoadValues(NamedTuple):
    """Lift, drag (wind axes) and pitching moment about the c.g., dimensional and as coefficients."""

    lift_N: Any
    drag_N: Any
    moment_cg_Nm: Any
    CL: Any
    CD: Any
    CM: Any
    alpha_tail_rad: Any


@dataclass(frozen=True, eq=False)
class AeroState:
    """The loads at one state before α̇ is known (α̇ enters only through the tail's downwash lag).

    ``at(alpha_dot)`` gives the :class:`LoadValues`; everything independent of α̇ (the wing-body
    lookup and blend, the mass properties) is computed once, so that the EOM's α̇ probes share it.
    """

    mass: ac_mod.MassProperties
    downwash_rad: Any
    alpha_wing_rad: Any
    at: Callable[[Any], LoadValues]


def aero_state(
    model: AircraftModel,
    V: Any,
    alpha: Any,
    q: Any,
    c: Controls,
    separation: Separation | None = None,
    xp: Any = NUMPY,
    lookup: Any = None,
) -> AeroState:
    """The loads at (V m/s, α rad, q rad/s) and the controls ``c`` on the backend ``xp``.

    Without ``separation`` the flow is attached (the database, Chapter 2); with it, each surface
    blends attached and flat-plate loads with its mixing state ((3.15)). ``lookup`` reads the
    tables (default: the model's GridFunctions, :class:`perchpipe.aero.database.NumpyLookup`).
    """
    ac = model.aircraft
    if xp is NUMPY:  # arrays throughout (a 0-d array's V**2 is V*V; an np.float64's is pow(V, 2))
        V, alpha, q = (np.asarray(x, dtype=float) for x in (V, alpha, q))
    lookup = NumpyLookup(model.f) if lookup is None else lookup
    am = np if xp is NUMPY else xp  # the airframe's mass properties take numpy itself
    deg = xp.degrees
    wb, deps = lookup.wingbody(deg(alpha), deg(c.incidence_rad), deg(c.flaperon_rad), deg(c.boom_rad))
    CL_wb, CD_wb, CM_nose = wb[0], wb[1], wb[2]
    eps = xp.radians(wb[3])
    mp = ac_mod.mass_properties(ac, c.boom_rad, model.body_cg_x_m, am)
    x_t, z_t = ac_mod.tail_position(ac.tail, c.boom_rad, am)
    arm = x_t - mp.x_cg_m  # tail aft of the c.g.
    below = mp.z_cg_m - z_t  # tail below the c.g.
    alpha_wing = alpha + c.incidence_rad
    ca, sa = xp.cos(alpha), xp.sin(alpha)
    attached_share = 1.0  # p_wb: the wing-body's attached share (downwash, Datcom increments)
    if separation is not None:
        sep = separation
        pb, pw, pt = (np.asarray(p, dtype=float) if xp is NUMPY else p for p in (sep.p_body, sep.p_wing, sep.p_tail))
        CL_wb, CD_wb, CM_nose = _blend_wingbody(model, alpha, alpha_wing, (pb, pw), sep.model, wb, ca, sa, xp)
        attached_share = model.body_area_fraction * pb + (1.0 - model.body_area_fraction) * pw
        eps, deps = attached_share * eps, attached_share * deps
    CD_wb = CD_wb + ac.parasite_drag_coefficient + attached_share * ac.lift_dependent_drag_factor * CL_wb**2
    # Normal velocity at the tail, over V, from the pitch rate and from the boom's rotation (the
    # plunge): the tail's velocity relative to the c.g., which itself moves as the boom swings.
    L_b, b, b_dot = ac.tail.boom_length_m, c.boom_rad, c.boom_rate_radps
    fwd = (L_b * xp.sin(b) + mp.dx_cg_dboom_m) * b_dot  # body x forward (the file's x is aft)
    down = (L_b * xp.cos(b) + mp.dz_cg_dboom_m) * b_dot  # body z down (the file's z is up)
    rate_normal = ((q * arm + down) * ca - (q * below + fwd) * sa) / V
    incidence_to_fuselage = c.boom_rad - c.tail_incidence_rad

    def at(alpha_dot: Any) -> LoadValues:
        alpha_dot = np.asarray(alpha_dot, dtype=float) if xp is NUMPY else alpha_dot
        a_t = alpha + incidence_to_fuselage - (eps - deps * alpha_dot * arm / V) + rate_normal
        tl, tail_slope = lookup.tail(deg(a_t), deg(c.elevator_rad))  # slope per radian
        CL_t, CD_t, CM_t = tl[0], tl[1], tl[2]
        if separation is not None:
            cl_p, cd_p, cm_p = stall.separated_coefficients(a_t, separation.model, xp)
            k = ac.tail.pitch_factor  # the V-tail's pitch-plane share, as for the attached table
            CL_t, CD_t, CM_t = (
                stall.blend(CL_t, k * cl_p, pt),
                stall.blend(CD_t, cd_p, pt),
                stall.blend(CM_t, k * cm_p, pt),
            )
        Q = 0.5 * model.rho_kgpm3 * V**2
        S, mac = model.S, model.mac
        k_t = ac.tail.efficiency * ac.tail.area_m2 / S
        # Datcom wing-body rotary increments; the tail's own follow from q l_t/V in α_t above.
        q_hat = q * mac / (2.0 * V)
        x_w = ac.wing.quarter_chord_x_m - mp.x_cg_m  # wing a.c. aft of the c.g.
        dCL_q = attached_share * (0.5 + 2.0 * x_w / mac) * model.wing_lift_slope * q_hat
        dCM_q = attached_share * 0.1 * (-2.0 * k_t * (arm / mac) ** 2 * tail_slope) * q_hat
        surfaces = ((CL_wb + dCL_q, CD_wb, CM_nose + dCM_q), (CL_t, CD_t, CM_t))
        return _resolve_forces(model, surfaces, (alpha, eps, ca, sa, a_t), (mp, x_t, z_t), Q, xp)

    return AeroState(mp, eps, alpha_wing, at)


def _resolve_forces(model, surfaces, angles, positions, Q, xp) -> LoadValues:
    """The surfaces' loads resolved in body axes and moved to the c.g., in newtons, on either backend.

    ``surfaces``: the wing-body's (C_L, C_D, C_M,nose) with its rotary increments and the tail's
    (C_L, C_D, C_M,c/4); ``angles``: (α, ε, cos α, sin α, α_t); ``positions``: (mass properties,
    tail x, tail z). Each surface's force in its own wind axes (the tail's turned by the downwash)
    goes to body axes (x forward, z down); the moment about the c.g. is M_y = r_z f_x − r_x f_z, the
    wing-body's loads being referred to the nose (x = 0, z = 0).
    """
    (cl_wb, cd_wb, cm_wb), (CL_t, CD_t, CM_t) = surfaces
    alpha, eps, ca, sa, a_t = angles
    mp, x_t, z_t = positions
    S, mac = model.S, model.mac
    k_t = model.aircraft.tail.efficiency * model.aircraft.tail.area_m2 / S
    L_wb, D_wb = Q * S * cl_wb, Q * S * cd_wb
    L_t, D_t = Q * S * k_t * CL_t, Q * S * k_t * CD_t
    flow = alpha - eps
    fx_wb, fz_wb = -D_wb * ca + L_wb * sa, -D_wb * sa - L_wb * ca
    fx_t, fz_t = -D_t * xp.cos(flow) + L_t * xp.sin(flow), -D_t * xp.sin(flow) - L_t * xp.cos(flow)
    r_nose = (mp.x_cg_m, mp.z_cg_m)  # (r_x forward, r_z down) of the nose from the c.g.
    r_tail = (-(x_t - mp.x_cg_m), -(z_t - mp.z_cg_m))
    M = (
        Q * S * mac * cm_wb
        + r_nose[1] * fx_wb
        - r_nose[0] * fz_wb
        + Q * S * k_t * model.tail_mac * CM_t
        + r_tail[1] * fx_t
        - r_tail[0] * fz_t
    )
    fx, fz = fx_wb + fx_t, fz_wb + fz_t
    lift, drag = fx * sa - fz * ca, -fx * ca - fz * sa
    return LoadValues(lift, drag, M, lift / (Q * S), drag / (Q * S), M / (Q * S * mac), a_t)


def _blend_wingbody(model, alpha, alpha_wing, p, stall_model, wb, ca_, sa_, xp):
    """(3.15) for the wing-body: the centre body at α, the outboard wings at α + i_w.

    ``wb`` holds the attached (C_L, C_D, C_M,nose) of the whole wing-body and of the centre
    body's stations (:data:`perchpipe.aero.database.BODY_OUTPUTS`); the wings' attached share is
    the difference. The flat plates carry each part's area fraction of S.
    """
    pb, pw = p
    wing = model.aircraft.wing
    fb, fw = model.body_area_fraction, 1.0 - model.body_area_fraction
    c_body, c_wing, x_c4 = (
        wing.center_body_chord_m,
        0.5 * (wing.root_chord_m + wing.tip_chord_m),
        wing.quarter_chord_x_m,
    )
    mac = model.mac

    def plate(a, chord, fraction):
        cl, cd, cm = stall.separated_coefficients(a, stall_model, xp)
        # moment about the nose on S c̄: section moment plus the quarter-chord force's arm
        return fraction * cl, fraction * cd, fraction * (cm * chord - x_c4 * (cl * ca_ + cd * sa_)) / mac

    body, wings = plate(alpha, c_body, fb), plate(alpha_wing, c_wing, fw)
    attached, attached_body = (wb[0], wb[1], wb[2]), tuple(wb[k] for k in BODY_OUTPUTS)
    return tuple(
        pb * att_body + (1 - pb) * b + pw * (att - att_body) + (1 - pw) * w
        for att, att_body, b, w in zip(attached, attached_body, body, wings)
    )


def loads(
    model: AircraftModel,
    V: ArrayLike,
    alpha: ArrayLike,
    q: ArrayLike,
    alpha_dot: ArrayLike,
    c: Controls,
    separation: Separation | None = None,
) -> Loads:
    """Lift, drag (wind axes) and pitching moment about the c.g. (nose-up) at (V, α, q, α̇), NumPy.

    Without ``separation`` the flow is attached (the database, Chapter 2); with it, each
    surface blends attached and flat-plate loads with its mixing state (Chapter 3, (3.15)).
    """
    state = aero_state(model, V, alpha, q, c, separation)
    v = state.at(alpha_dot)
    a_deg, at_deg = np.degrees(alpha), np.degrees(v.alpha_tail_rad)
    lo, hi = model.bounds["alpha"]
    tlo, thi = model.bounds["alpha_tail"]
    inside = (a_deg >= lo) & (a_deg <= hi) & (at_deg >= tlo) & (at_deg <= thi)
    return Loads(*v[:6], v.alpha_tail_rad, state.downwash_rad, inside, state.alpha_wing_rad)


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
