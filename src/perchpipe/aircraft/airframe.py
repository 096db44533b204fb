"""The ARES-C morphing aircraft: geometry, morphing kinematics and mass properties (Ch. 2 §2, Table 2.1).

Every number lives in ``config/aircraft/ares_c.yaml``, checked against the schema
``perchpipe/schemas/aircraft.schema.yaml`` (:mod:`perchpipe.aircraft.schema`); this module
turns it into lifting-line planforms (:func:`wing_planform`, :func:`tail_planform`), the tail
position for a boom angle (:func:`tail_position`) and the boom-dependent mass
properties (:func:`mass_properties`). Axes: x aft from the nose, z up, metres.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from perchpipe.aero.geometry import Planform
from perchpipe.aircraft.schema import AircraftError, read_aircraft_file, read_yaml_strictly, validate  # noqa: F401

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class WingSpec:
    span_m: float
    center_body_semispan_m: float
    center_body_chord_m: float
    root_chord_m: float
    tip_chord_m: float
    quarter_chord_x_m: float
    transition_m: float
    flaperon_inner_y_m: float
    flaperon_outer_y_m: float
    airfoil_stations: tuple[tuple[float, str], ...]


@dataclass(frozen=True)
class TailSpec:
    area_m2: float
    panel_span_m: float
    taper: float
    dihedral_deg: float
    airfoil: str
    hinge_x_m: float
    hinge_z_m: float
    boom_length_m: float
    efficiency: float

    @property
    def pitch_factor(self) -> float:
        """cos²Γ: pitch-plane force of the V-tail relative to the flat tail of the same panels."""
        return float(np.cos(np.radians(self.dihedral_deg)) ** 2)


@dataclass(frozen=True)
class MassSpec:
    tail_mass_kg: float
    boom_mass_kg: float
    body_iy_kgm2: float
    body_cg_z_m: float
    static_margin: float


@dataclass(frozen=True)
class Aircraft:
    name: str
    mass_kg: float
    gravity_mps2: float
    parasite_drag_coefficient: float  # C_D0 on S of fuselage, boom and struts (not in the lifting line)
    lift_dependent_drag_factor: float  # ΔK: drag ΔK C_L² beyond the lifting line's (interference, trim)
    wing: WingSpec
    tail: TailSpec
    mass: MassSpec
    nominal: Mapping[str, float]
    limits: Mapping[str, Any]

    @property
    def weight_N(self) -> float:
        return self.mass_kg * self.gravity_mps2


def wing_from_mapping(w: Mapping[str, Any], where: str = "aircraft") -> WingSpec:
    """Validate the ``wing`` section of an aircraft definition (messages: ``<where>: wing.<key>: ...``)."""
    validate(w, where, section="wing")
    return _wing(w)


def tail_from_mapping(t: Mapping[str, Any], where: str = "aircraft") -> TailSpec:
    """Validate the ``tail`` section of an aircraft definition (messages: ``<where>: tail.<key>: ...``)."""
    validate(t, where, section="tail")
    return _tail(t)


def _spec(cls: Any, section: Mapping[str, Any], **given: Any) -> Any:
    """``cls`` (a spec dataclass) from a schema-valid section: every field not ``given`` is the
    section's key of that name, as a float."""
    return cls(**{f.name: float(section[f.name]) for f in fields(cls) if f.name not in given}, **given)


def _wing(w: Mapping[str, Any]) -> WingSpec:
    return _spec(
        WingSpec,
        w,
        flaperon_inner_y_m=float(w["flaperon"]["inner_y_m"]),
        flaperon_outer_y_m=float(w["flaperon"]["outer_y_m"]),
        airfoil_stations=tuple(sorted((float(v), str(k)) for k, v in w["airfoils"].items())),
    )


def _tail(t: Mapping[str, Any]) -> TailSpec:
    return _spec(TailSpec, t, airfoil=str(t["airfoil"]))


def aircraft_from_mapping(d: Mapping[str, Any], where: str = "aircraft") -> Aircraft:
    """Validate an aircraft definition (the YAML's content) and build an :class:`Aircraft`.

    ``where`` names the file in error messages. Every problem -- schema
    (``perchpipe/schemas/aircraft.schema.yaml``) and cross-field -- is reported at once in one
    :class:`AircraftError`, a line ``<where>: <dotted key>: <reason>`` each
    (:func:`perchpipe.aircraft.schema.validate`).
    """
    validate(d, where)
    return Aircraft(
        name=str(d["name"]),
        mass_kg=float(d["mass_kg"]),
        gravity_mps2=float(d["gravity_mps2"]),
        wing=_wing(d["wing"]),
        tail=_tail(d["tail"]),
        mass=_spec(MassSpec, d["mass"]),
        nominal={k: float(v) for k, v in d["nominal"].items()},
        limits=dict(d["limits"]),
        parasite_drag_coefficient=float(d["parasite_drag_coefficient"]),
        lift_dependent_drag_factor=float(d["lift_dependent_drag_factor"]),
    )


def load_aircraft(path: str | Path, *, name: str | None = None) -> Aircraft:
    """Read an aircraft YAML file (e.g. ``config/aircraft/ares_c.yaml``) as
    :func:`read_aircraft_file` does and build its :class:`Aircraft`."""
    shown = str(path) if name is None else name
    return aircraft_from_mapping(read_yaml_strictly(path, shown), where=shown)


# --- geometry -----------------------------------------------------------------


def wing_chord(wing: WingSpec, y: ArrayLike) -> FloatArray:
    """Chord of the blended wing-body: body chord, a linear blend, then the tapered panel."""
    eta = np.abs(np.asarray(y, dtype=float))
    y_body, y_blend = wing.center_body_semispan_m - wing.transition_m, wing.center_body_semispan_m
    semispan = 0.5 * wing.span_m
    panel = wing.root_chord_m + (wing.tip_chord_m - wing.root_chord_m) * (eta - y_blend) / (semispan - y_blend)
    blend = (
        wing.center_body_chord_m + (wing.root_chord_m - wing.center_body_chord_m) * (eta - y_body) / wing.transition_m
    )
    return np.where(eta <= y_body, wing.center_body_chord_m, np.where(eta <= y_blend, blend, panel))


def wing_planform(wing: WingSpec, name: str = "wing-body") -> Planform:
    """Lifting-line planform of the wing-body (straight quarter-chord line, lofted airfoils)."""
    x_qc = wing.quarter_chord_x_m
    return Planform(
        semispan=0.5 * wing.span_m,
        quarter_chord_x=lambda y: np.full(np.shape(y), x_qc),
        quarter_chord_slope=lambda y: np.zeros(np.shape(y)),
        chord=lambda y: wing_chord(wing, y),
        airfoil_stations=wing.airfoil_stations,
        name=name,
    )


def incidence_stations(wing: WingSpec, y: ArrayLike) -> NDArray[np.bool_]:
    """Stations on the outboard panels, which rotate with the wing incidence i_w."""
    return np.abs(np.asarray(y, dtype=float)) >= wing.center_body_semispan_m


def flaperon_stations(wing: WingSpec, y: ArrayLike) -> NDArray[np.bool_]:
    """Stations carrying the symmetric flaperons."""
    eta = np.abs(np.asarray(y, dtype=float))
    return (eta >= wing.flaperon_inner_y_m) & (eta <= wing.flaperon_outer_y_m)


def tail_planform(tail: TailSpec, name: str = "tail") -> Planform:
    """The V-tail's two panels unfolded into a flat tail (its pitch forces scale by cos²Γ).

    Origin at the tail's root leading edge; the quarter-chord line is straight.
    """
    semispan = 0.5 * tail.panel_span_m
    root = 2.0 * tail.area_m2 / (tail.panel_span_m * (1.0 + tail.taper))
    return Planform(
        semispan=semispan,
        quarter_chord_x=lambda y: np.full(np.shape(y), 0.25 * root),
        quarter_chord_slope=lambda y: np.zeros(np.shape(y)),
        chord=lambda y: root * (1.0 - (1.0 - tail.taper) * np.abs(np.asarray(y)) / semispan),
        airfoil_stations=((0.0, tail.airfoil),),
        name=name,
    )


def tail_position(tail: TailSpec, boom_rad: ArrayLike, xp: Any = np) -> tuple[FloatArray, FloatArray]:
    """(x, z) of the tail quarter chord for boom angle θ_b (down positive), metres (``xp``: as
    :func:`mass_properties`)."""
    b = np.asarray(boom_rad, dtype=float) if xp is np else boom_rad
    return tail.hinge_x_m + tail.boom_length_m * xp.cos(b), tail.hinge_z_m - tail.boom_length_m * xp.sin(b)


# --- mass properties -----------------------------------------------------------


@dataclass(frozen=True)
class MassProperties:
    """c.g. (x aft, z up) and pitch inertia about the c.g., with their boom-angle derivatives."""

    x_cg_m: FloatArray
    z_cg_m: FloatArray
    Iy_kgm2: FloatArray
    dIy_dboom_kgm2: FloatArray
    dx_cg_dboom_m: FloatArray
    dz_cg_dboom_m: FloatArray


def mass_properties(aircraft: Aircraft, boom_rad: ArrayLike, body_cg_x_m: float, xp: Any = np) -> MassProperties:
    """Mass properties for boom angle θ_b; the body (everything but boom and tail) is fixed.

    Tail: point mass at the tail quarter chord; boom: uniform rod from the hinge. I_y about the
    moving c.g. by the parallel-axis theorem; derivatives are analytic (for İ_y = dI/dθ_b θ̇_b).
    ``xp`` is numpy (arrays) or a backend with ``sin``/``cos`` such as ``perchpipe.backend.CASADI``.
    """
    b = np.asarray(boom_rad, dtype=float) if xp is np else boom_rad
    t, ms = aircraft.tail, aircraft.mass
    m_body = aircraft.mass_kg - ms.tail_mass_kg - ms.boom_mass_kg
    L = t.boom_length_m
    ux, uz = xp.cos(b), -xp.sin(b)  # boom direction; d/db = (-sin b, -cos b)
    dux, duz = -xp.sin(b), -xp.cos(b)
    # Boom rod about its own centre: m L²/12 (constant).
    pts = [
        (m_body, body_cg_x_m + 0 * b, ms.body_cg_z_m + 0 * b, 0 * b, 0 * b),
        (ms.boom_mass_kg, t.hinge_x_m + 0.5 * L * ux, t.hinge_z_m + 0.5 * L * uz, 0.5 * L * dux, 0.5 * L * duz),
        (ms.tail_mass_kg, t.hinge_x_m + L * ux, t.hinge_z_m + L * uz, L * dux, L * duz),
    ]
    M = aircraft.mass_kg
    x_cg = sum(m * x for m, x, _, _, _ in pts) / M
    z_cg = sum(m * z for m, _, z, _, _ in pts) / M
    dx_cg = sum(m * dx for m, _, _, dx, _ in pts) / M
    dz_cg = sum(m * dz for m, _, _, _, dz in pts) / M
    Iy = (
        ms.body_iy_kgm2
        + ms.boom_mass_kg * L**2 / 12.0
        + sum(m * ((x - x_cg) ** 2 + (z - z_cg) ** 2) for m, x, z, _, _ in pts)
    )
    dIy = sum(m * 2.0 * ((x - x_cg) * (dx - dx_cg) + (z - z_cg) * (dz - dz_cg)) for m, x, z, dx, dz in pts)
    return MassProperties(x_cg, z_cg, Iy, dIy, dx_cg, dz_cg)
