"""Nondimensional point-mass model of Chapter 3: aerodynamics with quasi-steady stall and the EOM.

Units: l = 2m/(ρS), V in √(gl), t in √(l/g), T in mg, x and h in l. Equations (3.1), (3.2),
(3.5), (3.6)::

    V̇ = T cos α − C_D V² − sin γ,   γ̇ = T sin α / V + C_L V − cos γ / V,
    ẋ = V cos γ,                      ḣ = V sin γ,

with α and T the controls and C = C_att p0(α) + C_sep (1 − p0(α)) (Section 3.2). The optimisers
need smooth aerodynamics, so the default is the logistic mixing function
``StallModel(p0_form="smooth")``. Written once over the array backend ``xp`` (NumPy or CasADi).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from perchpipe.aero import stall
from perchpipe.backend import NUMPY

#: the point-mass state and controls, in the order of :func:`point_mass_rhs`
STATE = ("V", "gamma", "x", "h")
CONTROLS = ("alpha", "thrust")


def _smooth_stall() -> stall.StallModel:
    return stall.StallModel(p0_form="smooth")


@dataclass(frozen=True)
class PointMassAero:
    """Attached polar C_L = C_Lα (α − α0), C_D = C_D0 + K C_L², blended with flat-plate flow."""

    lift_slope_per_rad: float = 4.3
    alpha_zero_lift_rad: float = float(np.radians(-2.9))
    cd0: float = 0.012
    induced_factor: float = 0.06
    stall_model: stall.StallModel = field(default_factory=_smooth_stall)

    def coefficients(self, alpha: Any, xp: Any = NUMPY) -> tuple[Any, Any]:
        cl_att = self.lift_slope_per_rad * (alpha - self.alpha_zero_lift_rad)
        cd_att = self.cd0 + self.induced_factor * cl_att**2
        cl_sep, cd_sep, _ = stall.separated_coefficients(alpha, self.stall_model, xp)
        p = stall.steady_mixing(alpha, self.stall_model, xp)
        return stall.blend(cl_att, cl_sep, p), stall.blend(cd_att, cd_sep, p)


def point_mass_aero(flat_plate: str = "dissertation", **kwargs: Any) -> PointMassAero:
    """Point-mass aero with the smooth mixing function and the chosen flat-plate model."""
    return PointMassAero(stall_model=stall.StallModel(p0_form="smooth", flat_plate=flat_plate), **kwargs)


def point_mass_rhs(state: Any, control: Any, aero: PointMassAero, xp: Any = NUMPY) -> list[Any]:
    """Nondimensional point-mass EOM (eqs. (3.1)–(3.6)): d/dt [V, γ, x, h] for controls [α, T]."""
    V, gamma = state[0], state[1]
    alpha, thrust = control[0], control[1]
    cl, cd = aero.coefficients(alpha, xp)
    return [
        thrust * xp.cos(alpha) - cd * V**2 - xp.sin(gamma),
        thrust * xp.sin(alpha) / V + cl * V - xp.cos(gamma) / V,
        V * xp.cos(gamma),
        V * xp.sin(gamma),
    ]


def steady_glide(alpha: float, aero: PointMassAero) -> tuple[float, float]:
    """Equilibrium glide (T = 0) at constant α: γ = −atan(C_D/C_L), V² = cos γ / C_L."""
    cl, cd = aero.coefficients(alpha)
    gamma = -float(np.arctan2(cd, cl))
    return float(np.sqrt(np.cos(gamma) / cl)), gamma


def point_mass_cruise(aero: PointMassAero, alpha_rad: float, thrust_max: float) -> tuple[float, float]:
    """Level flight at α: V and T from V̇ = γ̇ = 0 with γ = 0 (T may exceed ``thrust_max``: the
    cruise is trimmed by definition; a warning-free caller checks it)."""
    cl, cd = aero.coefficients(alpha_rad)
    # T cos α = C_D V²  and  T sin α + C_L V² = 1  ->  V² = 1 / (C_L + C_D tan α)
    V2 = 1.0 / (cl + cd * np.tan(alpha_rad))
    return float(np.sqrt(V2)), float(cd * V2 / np.cos(alpha_rad))


def fit_point_mass_aero(alpha_rad: Any, CL: Any, CD: Any, stall_model: stall.StallModel | None = None) -> PointMassAero:
    """The point-mass polar fitted to trimmed aircraft data (least squares):
    C_L = C_Lα (α − α0) and C_D = C_D0 + K C_L², so the point mass flies the aircraft's polar."""
    alpha, CL, CD = (np.asarray(v, dtype=float) for v in (alpha_rad, CL, CD))
    slope, intercept = np.polyfit(alpha, CL, 1)
    K, cd0 = np.polyfit(CL**2, CD, 1)
    return PointMassAero(
        lift_slope_per_rad=float(slope),
        alpha_zero_lift_rad=float(-intercept / slope),
        cd0=float(cd0),
        induced_factor=float(K),
        stall_model=stall_model or _smooth_stall(),
    )
