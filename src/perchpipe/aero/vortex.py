"""Vortex kernels of the modified Weissinger lifting line, (1.13)–(1.25): the influence matrix of one planform.

The bound vortex lies on the planform's quarter-chord curve and sheds a flat semi-infinite wake;
the downwash is matched at the 3/4-chord points (1.8). :func:`weissinger_matrix` discretises that
condition with a Multhopp sine series of ``m`` terms (control points (1.16)) and a trapezoid rule
of ``M`` interior points (1.22): the matrix of (1.23), from Multhopp's closed form
(:func:`multhopp_downwash_matrix`, (1.24)), the kernels P and R (:func:`weissinger_kernels`, (1.13))
and the interpolation functions f_n, h_n (:func:`sine_series_interpolation`, (1.17)–(1.19)).
The solver that factors and uses it is :mod:`perchpipe.aero.liftingline`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from perchpipe.aero.geometry import Planform

FloatArray = NDArray[np.float64]

__all__ = [
    "WeissingerMatrix",
    "multhopp_downwash_matrix",
    "sine_series_interpolation",
    "weissinger_kernels",
    "weissinger_matrix",
]


def multhopp_downwash_matrix(m: int) -> FloatArray:
    """Multhopp's closed form T⁽¹⁾ of (1.24) (m × m).

    T⁽¹⁾·G is the first (Glauert) term of (1.11) at the control points; half of it is the Munk
    downwash angle at the lifting line (1.29).
    """
    nu = np.arange(1, m + 1)
    phi = nu * np.pi / (m + 1)
    cos_phi, sin_phi = np.cos(phi), np.sin(phi)
    diff = nu[:, None] - nu[None, :]
    odd = (diff % 2) != 0
    with np.errstate(divide="ignore", invalid="ignore"):
        off = -(1.0 / (m + 1)) * sin_phi[None, :] / (cos_phi[None, :] - cos_phi[:, None]) ** 2
    t1 = np.where(odd, off, 0.0)
    t1[np.diag_indices(m)] = (m + 1) / (4.0 * sin_phi)
    return t1


def sine_series_interpolation(m: int, phi: FloatArray, phi_mu: FloatArray) -> tuple[FloatArray, FloatArray]:
    """f_n and h_n of (1.17)–(1.19) at the nodes ``phi_mu``: ``(F, H)``, each (nodes, m).

    G(φ_μ) = Σ_n F[μ, n] G_n and G′(φ_μ) = Σ_n H[μ, n] G_n for the circulation G_n at the m
    control points ``phi``.
    """
    k = np.arange(1, m + 1)
    sin_k_phin = np.sin(np.outer(k, phi))  # [k, n]
    scale = 2.0 / (m + 1)
    F = scale * np.sin(np.outer(phi_mu, k)) @ sin_k_phin
    H = scale * np.cos(np.outer(phi_mu, k)) @ (k[:, None] * sin_k_phin)
    return F, H


def weissinger_kernels(
    eta: FloatArray,
    eta_mu: FloatArray,
    x_ctrl_m: FloatArray,
    x_mu_m: FloatArray,
    chord_m: FloatArray,
    slope_mu: FloatArray,
    semispan_m: float,
) -> tuple[FloatArray, FloatArray]:
    """The kernels P and R of (1.13) at every (control point η, node η̄): ``(P, R)``, each (m, nodes).

    With A = ξ(η) − ξ(η̄) + ½, B = y0/c(η), ξ = x̄/c(η)::

        P = [A/√(A² + B²(η−η̄)²) − 1]/(η − η̄),   R = (A + ξ′(η̄)(η̄ − η))/(A² + B²(η−η̄)²)^{3/2}

    with the coincident-point limits P = 0, R = 4 (needed when nodes coincide, e.g. m = M).
    """
    B = semispan_m / chord_m  # (m,)
    d_eta = eta[:, None] - eta_mu[None, :]  # (m, nodes)
    A_k = (x_ctrl_m[:, None] - x_mu_m[None, :]) / chord_m[:, None] + 0.5
    xi_prime = slope_mu[None, :] * B[:, None]  # ξ′(η̄) = (y0/c(η)) x̄′(ȳ)
    rho2 = A_k**2 + (B[:, None] * d_eta) ** 2
    coincident = np.abs(d_eta) < 1e-12
    with np.errstate(divide="ignore", invalid="ignore"):
        P = (A_k / np.sqrt(rho2) - 1.0) / d_eta
        R = (A_k - xi_prime * d_eta) / rho2**1.5
    P = np.where(coincident, 0.0, P)
    R = np.where(coincident, 4.0, R)
    return P, R


@dataclass(frozen=True, eq=False)
class WeissingerMatrix:
    """The discretised 3/4-chord condition of one planform: the matrix of (1.23) and its stations.

    ``phi`` (m,) are the control points (1.16), ``y_m``, ``chord_m``, ``x_qc_m`` their span
    position, chord and quarter-chord line; ``t1`` is T⁽¹⁾ of (1.24) and ``matrix`` the full
    (1.25); ``b`` is B = y0/c at the control points.
    """

    phi: FloatArray
    y_m: FloatArray
    chord_m: FloatArray
    x_qc_m: FloatArray
    b: FloatArray
    t1: FloatArray
    matrix: FloatArray


def weissinger_matrix(planform: Planform, m: int, M: int) -> WeissingerMatrix:
    """Assemble the modified-Weissinger matrix of ``planform`` (1.23)–(1.25): m control points, M trapezoid points.

    Trapezoid nodes include both tips for the P term (1.22).
    """
    y0 = planform.semispan
    k = np.arange(1, m + 1)
    phi = k * np.pi / (m + 1)  # control points = Multhopp points (1.16)
    eta = np.cos(phi)
    y = y0 * eta
    chord = planform.c(y)
    x_ctrl = planform.x_qc(y)

    phi_mu = np.arange(M + 2) * np.pi / (M + 1)  # trapezoid nodes incl. both tips (1.22)
    eta_mu = np.cos(phi_mu)
    eta_mu[0], eta_mu[-1] = 1.0, -1.0
    y_mu = y0 * eta_mu
    x_mu = planform.x_qc(y_mu)
    slope_mu = planform.slope(y_mu)

    F, H = sine_series_interpolation(m, phi, phi_mu)  # (M+2, m)
    B = y0 / chord  # (m,)
    P, R = weissinger_kernels(eta, eta_mu, x_ctrl, x_mu, chord, slope_mu, y0)

    trap = np.ones(M + 2)
    trap[[0, -1]] = 0.5
    t1 = multhopp_downwash_matrix(m)
    inv = 1.0 / (4.0 * (M + 1))
    matrix = t1 - inv * (P * trap) @ H + inv * (B**2)[:, None] * ((R * np.sin(phi_mu)) @ F)
    return WeissingerMatrix(phi=phi, y_m=y, chord_m=chord, x_qc_m=x_ctrl, b=B, t1=t1, matrix=matrix)
