"""The curves of Figs 3.5–3.7, computed with the model the Chapter 3 study flies.

* :func:`mixing_curves` (Fig. 3.5): the steady mixing function p0(α) of (3.14) in each form of
  :func:`perchpipe.aero.stall.steady_mixing`.
* :func:`static_curves` (Fig. 3.6): the aircraft's static C_L and C_M about the c.g. through stall,
  from :func:`perchpipe.aircraft.loads.loads` with every surface at its steady mixing state
  p = p0(its own angle) (:func:`steady_separation`), and the attached (p = 1) and fully separated
  (p = 0) loads for reference.
* :func:`hysteresis_loop` (Fig. 3.7): the Goman–Khrabrov states (3.13)
  (:func:`perchpipe.aero.stall.mixing_rate`) integrated with SciPy's ``solve_ivp`` through a
  sinusoidal pitch oscillation α = α_m + Δα sin ωt about the c.g. at constant speed (flight path
  fixed, so q = α̇), and the aircraft's blended C_L(α) over the last, periodic cycle.

No physics is written here: the loads, p0 and ṗ are the study's functions; this module only
chooses the states at which they are evaluated.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp

from perchpipe.aero import stall
from perchpipe.aircraft.loads import AircraftModel, Controls, Loads, Separation, loads
from perchpipe.flight.perching import surface_chords

FloatArray = NDArray[np.float64]

__all__ = [
    "P0_FORMS",
    "LoopResult",
    "hysteresis_loop",
    "loop_area",
    "mixing_curves",
    "nominal_controls",
    "static_curves",
    "steady_separation",
]

#: The forms of (3.14) that :func:`perchpipe.aero.stall.steady_mixing` implements.
P0_FORMS = ("smooth", "atan", "continuous")
#: Reference speed of the loads (m/s): the static coefficients do not depend on it, and the loop
#: depends on the reduced frequency alone (every time constant and rate term scales with c/V).
SPEED_MPS = 10.0


def nominal_controls(model: AircraftModel, elevator_deg: float | None = None) -> Controls:
    """The aircraft file's nominal (cruise) configuration as loads :class:`Controls`, optionally at
    another elevator deflection (deg); no thrust, no morphing rates."""
    nom = model.aircraft.nominal
    de = nom["elevator_deg"] if elevator_deg is None else elevator_deg
    return Controls(
        elevator_rad=float(np.radians(de)),
        flaperon_rad=float(np.radians(nom["flaperon_deg"])),
        incidence_rad=float(np.radians(nom["incidence_deg"])),
        boom_rad=float(np.radians(nom["boom_deg"])),
        tail_incidence_rad=float(np.radians(nom["tail_incidence_deg"])),
    )


def mixing_curves(alpha_deg: ArrayLike, stall_model: stall.StallModel) -> pd.DataFrame:
    """Fig. 3.5: p0(α) in every form of (3.14) (columns alpha_deg, p0_form, p0), the other
    parameters (k_p, the 4°/16°/37° marks) those of ``stall_model``."""
    a = np.asarray(alpha_deg, dtype=float)
    frames = [
        pd.DataFrame(
            {
                "alpha_deg": a,
                "p0_form": form,
                "p0": np.asarray(stall.steady_mixing(np.radians(a), replace(stall_model, p0_form=form)), dtype=float),
            }
        )
        for form in P0_FORMS
    ]
    return pd.concat(frames, ignore_index=True)


def steady_separation(
    model: AircraftModel,
    alpha_rad: ArrayLike,
    c: Controls,
    stall_model: stall.StallModel,
    *,
    tol_rad: float = 1e-12,
    max_iter: int = 20,
) -> tuple[Separation, Loads]:
    """Every surface at its steady mixing state, p = p0(its own angle), and the loads there (q = α̇ = 0).

    The centre body sees α and the wings α + i_w; the tail's angle α_t is whatever the loads return
    (it depends on the downwash, and through it possibly on the wing-body's separation), so p_tail is
    iterated to the fixed point p_tail = p0(α_t(p)): start attached, evaluate, set p_tail = p0(α_t),
    repeat until α_t moves by less than ``tol_rad``. Raises if it does not settle in ``max_iter``.
    """
    a = np.asarray(alpha_rad, dtype=float)
    p_body = np.asarray(stall.steady_mixing(a, stall_model), dtype=float)
    p_wing = np.asarray(stall.steady_mixing(a + c.incidence_rad, stall_model), dtype=float)
    p_tail = np.ones_like(a)
    alpha_tail = None
    for _ in range(max_iter):
        sep = Separation(p_body, p_wing, p_tail, stall_model)
        ld = loads(model, SPEED_MPS, a, 0.0, 0.0, c, sep)
        if alpha_tail is not None and np.max(np.abs(ld.alpha_tail_rad - alpha_tail), initial=0.0) < tol_rad:
            return sep, ld
        alpha_tail = np.asarray(ld.alpha_tail_rad, dtype=float)
        p_tail = np.asarray(stall.steady_mixing(alpha_tail, stall_model), dtype=float)
    raise RuntimeError(f"steady_separation: the tail's mixing state did not settle in {max_iter} passes")


def _curve_frame(alpha_deg: FloatArray, elevator_deg: float, state: str, sep: Separation, ld: Loads) -> pd.DataFrame:
    n = alpha_deg.size
    return pd.DataFrame(
        {
            "alpha_deg": alpha_deg,
            "elevator_deg": float(elevator_deg),
            "state": state,
            "CL": np.broadcast_to(ld.CL, n).astype(float),
            "CM": np.broadcast_to(ld.CM, n).astype(float),
            "CD": np.broadcast_to(ld.CD, n).astype(float),
            "alpha_tail_deg": np.degrees(np.broadcast_to(ld.alpha_tail_rad, n)).astype(float),
            "p_body": np.broadcast_to(sep.p_body, n).astype(float),
            "p_wing": np.broadcast_to(sep.p_wing, n).astype(float),
            "p_tail": np.broadcast_to(sep.p_tail, n).astype(float),
        }
    )


def static_curves(
    model: AircraftModel,
    stall_model: stall.StallModel,
    alpha_deg: ArrayLike,
    elevator_deg: Sequence[float],
    reference_elevator_deg: float | None = None,
) -> pd.DataFrame:
    """Fig. 3.6: static C_L, C_D and C_M (about the c.g.) against α in the nominal configuration.

    ``state`` "steady": each surface at p0 of its own angle (:func:`steady_separation`), one curve
    per elevator deflection of ``elevator_deg``; "attached" (p = 1, the database continued linearly
    beyond its α range) and "separated" (p = 0, flat plates) at ``reference_elevator_deg`` (default:
    the nominal elevator). Columns: alpha_deg, elevator_deg, state, CL, CM, CD, alpha_tail_deg, p_*.
    """
    a_deg = np.asarray(alpha_deg, dtype=float)
    a = np.radians(a_deg)
    frames = []
    for de in elevator_deg:
        c = nominal_controls(model, de)
        sep, ld = steady_separation(model, a, c, stall_model)
        frames.append(_curve_frame(a_deg, de, "steady", sep, ld))
    de_ref = model.aircraft.nominal["elevator_deg"] if reference_elevator_deg is None else reference_elevator_deg
    c = nominal_controls(model, de_ref)
    for state, p in (("attached", 1.0), ("separated", 0.0)):
        sep = Separation(p, p, p, stall_model)
        frames.append(_curve_frame(a_deg, de_ref, state, sep, loads(model, SPEED_MPS, a, 0.0, 0.0, c, sep)))
    return pd.concat(frames, ignore_index=True)


def loop_area(alpha_rad: ArrayLike, coefficient: ArrayLike) -> float:
    """∮ C dα over one closed cycle (α in rad), by the trapezoidal rule on the samples, the last
    sample joined to the first: positive when the loop runs clockwise in the (α, C) plane, i.e.
    when C on the upstroke (α rising) exceeds C on the downstroke."""
    a = np.append(np.asarray(alpha_rad, dtype=float), np.asarray(alpha_rad, dtype=float)[0])
    cl = np.append(np.asarray(coefficient, dtype=float), np.asarray(coefficient, dtype=float)[0])
    return float(np.sum(0.5 * (cl[1:] + cl[:-1]) * np.diff(a)))


@dataclass(frozen=True)
class LoopResult:
    """The last cycle of a pitch oscillation (``frame``), its ∮ C_L dα (rad) and how well it closed:
    the largest change of any mixing state over that cycle (``closure``)."""

    frame: pd.DataFrame
    area_rad: float
    closure: float


def hysteresis_loop(
    model: AircraftModel,
    stall_model: stall.StallModel,
    c: Controls,
    *,
    alpha_mean_deg: float,
    amplitude_deg: float,
    reduced_frequency: float,
    n_cycles: int = 6,
    points_per_cycle: int = 361,
    rtol: float = 1e-9,
    atol: float = 1e-11,
) -> LoopResult:
    """Fig. 3.7: the aircraft's C_L and C_M through a sinusoidal pitch oscillation, with dynamic stall.

    α(t) = α_m + Δα sin ωt, with ω = 2 k V/c̄ (k the reduced frequency on the mean aerodynamic chord),
    pitching about the c.g. on a fixed flight path (q = α̇) with the configuration ``c`` fixed. The
    three Goman–Khrabrov states obey (3.13) with each surface's own chord
    (:func:`perchpipe.flight.perching.surface_chords`) and angle: the centre body α, the wings α + i_w,
    the tail the α_t the loads return, each surface's angle rate being α̇ (no morphing). Integrated in
    the phase φ = ωt from the steady states at φ = 0 (``solve_ivp``, RK45) over ``n_cycles``; the last
    cycle, sampled at ``points_per_cycle`` phases (the last = the first plus 2π), is returned.
    """
    if reduced_frequency <= 0 or n_cycles < 2:
        raise ValueError("need reduced_frequency > 0 and n_cycles >= 2")
    V = SPEED_MPS
    omega = 2.0 * reduced_frequency * V / model.mac
    a_m, d_a = np.radians(alpha_mean_deg), np.radians(amplitude_deg)
    chords = surface_chords(model)

    def motion(phi: ArrayLike) -> tuple[FloatArray, FloatArray]:
        phi = np.asarray(phi, dtype=float)
        return a_m + d_a * np.sin(phi), d_a * omega * np.cos(phi)

    def evaluate(phi: ArrayLike, p: FloatArray) -> tuple[Loads, FloatArray, FloatArray]:
        alpha, alpha_dot = motion(phi)
        ld = loads(model, V, alpha, alpha_dot, alpha_dot, c, Separation(p[0], p[1], p[2], stall_model))
        return ld, alpha, alpha_dot

    def rhs(phi: float, p: FloatArray) -> FloatArray:
        ld, alpha, alpha_dot = evaluate(phi, p)
        angles = (alpha, alpha + c.incidence_rad, ld.alpha_tail_rad)
        return np.array(
            [stall.mixing_rate(p[i], angles[i], alpha_dot, V, chords[i], stall_model) / omega for i in range(3)],
            dtype=float,
        )

    sep0, _ = steady_separation(model, motion(0.0)[0], c, stall_model)
    p0 = np.array([float(sep0.p_body), float(sep0.p_wing), float(sep0.p_tail)])
    last = 2.0 * np.pi * (n_cycles - 1) + np.linspace(0.0, 2.0 * np.pi, points_per_cycle)
    sol = solve_ivp(rhs, (0.0, last[-1]), p0, t_eval=last, rtol=rtol, atol=atol, method="LSODA")
    if not sol.success:
        raise RuntimeError(f"hysteresis_loop: solve_ivp failed: {sol.message}")
    p = sol.y
    ld, alpha, alpha_dot = evaluate(last, p)
    frame = pd.DataFrame(
        {
            "reduced_frequency": float(reduced_frequency),
            "phase_rad": last - last[0],
            "alpha_deg": np.degrees(alpha),
            "alpha_dot_radps": alpha_dot,
            "stroke": np.where(alpha_dot >= 0.0, "up", "down"),
            "CL": np.asarray(ld.CL, dtype=float),
            "CM": np.asarray(ld.CM, dtype=float),
            "alpha_tail_deg": np.degrees(np.asarray(ld.alpha_tail_rad, dtype=float)),
            "p_body": p[0],
            "p_wing": p[1],
            "p_tail": p[2],
        }
    )
    closure = float(np.max(np.abs(p[:, -1] - p[:, 0])))
    return LoopResult(frame, loop_area(alpha[:-1], frame["CL"].to_numpy()[:-1]), closure)
