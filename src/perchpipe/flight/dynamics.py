"""Chapter 2 equations of motion: the dimensional longitudinal 3-DOF body, (2.5)–(2.10).

State :data:`BODY_STATE` = [u, w, q, θ, x, h] (body velocities m/s, pitch rate rad/s, pitch rad,
north and altitude m); thrust along body x, no mass change, and the morphing inertia term
−İ_y q/I_y of (2.9). The loads are :func:`perchpipe.aircraft.loads.aero_state`; :func:`body_rhs`
runs on NumPy arrays or CasADi symbols (backend ``xp``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from perchpipe.aircraft.loads import AircraftModel, Controls, aero_state
from perchpipe.backend import NUMPY

FloatArray = NDArray[np.float64]

BODY_STATE = ("u", "w", "q", "theta", "x", "h")
#: α̇ probe of the two-probe solve (rad/s): small enough to keep the tail in its local linear range
ALPHA_DOT_PROBE = 0.1


def two_probes(f: Callable[[Any], Any], probe: float, xp: Any = NUMPY) -> tuple[Any, Any]:
    """(f(0), f(probe)): on NumPy in one vectorised call, on CasADi as two expressions."""
    if xp is NUMPY:
        both = f(np.array([0.0, probe]))
        return both[0], both[1]
    return f(0.0), f(probe)


def body_rhs(model: AircraftModel, state: Any, c: Controls, xp: Any = NUMPY, lookup: Any = None) -> Any:
    """d/dt :data:`BODY_STATE`, (2.5)–(2.10).

    α̇ appears on both sides through the downwash lag; the loads are affine in α̇ to first
    order, so α̇ = r(α̇) is solved from two probes (α̇ = 0 and :data:`ALPHA_DOT_PROBE`) and the
    loads are then evaluated at the solved α̇.
    """
    s = np.asarray(state, dtype=float) if xp is NUMPY else state
    u, w, q, theta = (s[BODY_STATE.index(name)] for name in ("u", "w", "q", "theta"))
    ac = model.aircraft
    m, g = ac.mass_kg, ac.gravity_mps2
    V = xp.hypot(u, w)
    alpha = xp.atan2(w, u)
    aero = aero_state(model, V, alpha, q, c, None, xp, lookup)
    mp = aero.mass

    def accel(alpha_dot: Any) -> tuple[Any, Any, Any]:
        ld = aero.at(alpha_dot)
        ca, sa = xp.cos(alpha), xp.sin(alpha)
        fx = c.thrust_N - ld.drag_N * ca + ld.lift_N * sa
        fz = -ld.drag_N * sa - ld.lift_N * ca
        u_dot = fx / m - w * q - g * xp.sin(theta)
        w_dot = fz / m + u * q + g * xp.cos(theta)
        q_dot = (ld.moment_cg_Nm - mp.dIy_dboom_kgm2 * c.boom_rate_radps * q) / mp.Iy_kgm2
        return u_dot, w_dot, q_dot

    def alpha_rate(alpha_dot: Any) -> Any:
        u_dot, w_dot, _ = accel(alpha_dot)
        return (u * w_dot - w * u_dot) / V**2

    probe = ALPHA_DOT_PROBE
    r0, r1 = two_probes(alpha_rate, probe, xp)
    alpha_dot = r0 / (1.0 - (r1 - r0) / probe)
    u_dot, w_dot, q_dot = accel(alpha_dot)
    x_dot = u * xp.cos(theta) + w * xp.sin(theta)
    h_dot = u * xp.sin(theta) - w * xp.cos(theta)
    return xp.stack([u_dot, w_dot, q_dot, q, x_dot, h_dot])


def stability_state(state: ArrayLike) -> FloatArray:
    """[u, w, q, θ, ...] -> [V, α, q, θ]."""
    u, w, q, theta = np.asarray(state, dtype=float)[:4]
    return np.array([np.hypot(u, w), np.arctan2(w, u), q, theta])


def body_state(V: float, alpha: float, q: float, theta: float, x: float = 0.0, h: float = 0.0) -> FloatArray:
    """:data:`BODY_STATE` of a flight condition (V m/s, α, q, θ)."""
    return np.array([V * np.cos(alpha), V * np.sin(alpha), q, theta, x, h])


ControlSchedule = Callable[[float], Controls]
