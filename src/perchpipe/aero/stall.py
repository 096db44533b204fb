"""Post-stall and dynamic-stall aerodynamics (eqs. (3.10)–(3.15)).

* Fully separated flat-plate coefficients, behind one switch (``StallModel.flat_plate``):
  ``"dissertation"`` C_L = 1.1 sin 2α, C_D = 0.9 (1 − cos 2α) ((3.10)–(3.11)), or ``"classic"``
  C_L = 2 sin α cos α, C_D = 2 sin²α. Centre of pressure (x_cp/c)_sep = 0.04095|α| + 0.0857 aft
  of the quarter chord ((3.12)), so C_m,c/4 = −(x_cp/c) C_N.
* Goman–Khrabrov mixing state p (1 attached, 0 separated), (3.13):
  τ1 ṗ + p = p0(α − τ2 α̇), with τ_i = τ̂_i c/V; steady function p0 of (3.14).
* Blending, (3.15): C = C_att p + C_sep (1 − p).

Every function takes a backend ``xp`` (:data:`perchpipe.backend.NUMPY` or ``CASADI``) so the
same expressions serve simulation (arrays) and direct collocation (CasADi symbols).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from perchpipe.backend import NUMPY


@dataclass(frozen=True)
class StallModel:
    """Parameters of the separated-flow and mixing model (defaults: Chapter 3 and docs/methods/ch3-perching.md)."""

    flat_plate: str = "dissertation"  # or "classic"
    p0_form: str = "atan"  # (3.14) as read ("atan"), "continuous" (renormalised), "smooth" (logistic)
    k_p_per_deg: float = 0.7071  # slope inside the atan (unreadable in the OCR of (3.14))
    alpha_attached_deg: float = 4.0
    alpha_center_deg: float = 16.0
    alpha_separated_deg: float = 37.0
    p0_amplitude: float = 0.3326
    tau1_chords: float = 4.0  # τ1 = τ̂1 c/V
    tau2_chords: float = 1.5  # τ2 = τ̂2 c/V
    cp_slope_per_rad: float = 0.04095
    cp_offset: float = 0.0857

    def __post_init__(self) -> None:
        if self.flat_plate not in ("dissertation", "classic"):
            raise ValueError(f"flat_plate must be 'dissertation' or 'classic', got {self.flat_plate!r}")
        if self.p0_form not in ("atan", "continuous", "smooth"):
            raise ValueError(f"p0_form must be 'atan', 'continuous' or 'smooth', got {self.p0_form!r}")
        if not 0 <= self.alpha_attached_deg < self.alpha_center_deg < self.alpha_separated_deg:
            raise ValueError("need 0 <= alpha_attached_deg < alpha_center_deg < alpha_separated_deg")
        if self.tau1_chords <= 0 or self.tau2_chords < 0:
            raise ValueError("tau1_chords must be positive and tau2_chords non-negative")


def separated_coefficients(alpha: Any, model: StallModel, xp: Any = NUMPY) -> tuple[Any, Any, Any]:
    """Flat-plate C_L, C_D and C_m about the quarter chord at angle α (rad), eqs. 10–12."""
    if model.flat_plate == "dissertation":
        cl = 1.1 * xp.sin(2.0 * alpha)
        cd = 0.9 * (1.0 - xp.cos(2.0 * alpha))
    else:
        cl = 2.0 * xp.sin(alpha) * xp.cos(alpha)
        cd = 2.0 * xp.sin(alpha) ** 2
    cn = cl * xp.cos(alpha) + cd * xp.sin(alpha)
    x_cp = model.cp_slope_per_rad * xp.abs(alpha) + model.cp_offset
    return cl, cd, -x_cp * cn


def steady_mixing(alpha: Any, model: StallModel, xp: Any = NUMPY) -> Any:
    """p0(α), (3.14): 1 below α_attached, 0 beyond α_separated, an arctangent between."""
    a_deg = xp.abs(alpha) * (180.0 / np.pi)
    k = model.k_p_per_deg
    if model.p0_form == "smooth":
        # Logistic surrogate for gradient-based optimisers: same centre and the same slope there
        # as (3.14) (k_s/4 = 0.3326 k_p), infinitely differentiable ((3.14) has kinks at 4°, 37°).
        k_s = 4.0 * model.p0_amplitude * k
        a_smooth = ((alpha * (180.0 / np.pi)) ** 2 + 1e-6) ** 0.5  # |α| in deg, smooth at 0
        return 1.0 / (1.0 + xp.exp(k_s * (a_smooth - model.alpha_center_deg)))
    if model.p0_form == "atan":
        middle = 0.5 - model.p0_amplitude * xp.atan(k * (a_deg - model.alpha_center_deg))
    else:  # renormalised so that it is exactly 1 and 0 at the ends ([A], docs/methods/ch3-perching.md)
        lo = np.arctan(k * (model.alpha_center_deg - model.alpha_separated_deg))
        hi = np.arctan(k * (model.alpha_center_deg - model.alpha_attached_deg))
        middle = (xp.atan(k * (model.alpha_center_deg - a_deg)) - lo) / (hi - lo)
    middle = xp.fmin(xp.fmax(middle, 0.0), 1.0)
    return xp.where(a_deg < model.alpha_attached_deg, 1.0, xp.where(a_deg > model.alpha_separated_deg, 0.0, middle))


def mixing_rate(
    p: Any, alpha: Any, alpha_dot: Any, speed: Any, chord: float, model: StallModel, xp: Any = NUMPY
) -> Any:
    """ṗ from (3.13): (p0(α − τ2 α̇) − p)/τ1, with τ_i = τ̂_i c/V (any consistent time unit)."""
    tau1 = model.tau1_chords * chord / speed
    tau2 = model.tau2_chords * chord / speed
    return (steady_mixing(alpha - tau2 * alpha_dot, model, xp) - p) / tau1


def blend(attached: Any, separated: Any, p: Any) -> Any:
    """(3.15): C = C_att p + C_sep (1 − p)."""
    return attached * p + separated * (1.0 - p)
