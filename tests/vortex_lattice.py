"""Independent reference for the lifting-line tests: a horseshoe vortex lattice.

One chordwise panel, bound vortex on the quarter-chord line, control points at
the 3/4 chord, ``n`` cosine-spaced spanwise panels, trailing legs to +∞ along x.
Written from Biot–Savart directly (Katz & Plotkin §10.4.5) and sharing no code
with ``perchpipe.aero.liftingline``; used only by tests and the benchmark baseline.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LatticeResult:
    CL: float
    CDi: float
    e: float


def _w_bound(px, py, ax, ay, bx, by):
    """Upwash (z) at in-plane points P from a unit segment A→B (all in z = 0)."""
    r1x, r1y = px - ax, py - ay
    r2x, r2y = px - bx, py - by
    cross = r1x * r2y - r1y * r2x
    n1 = np.hypot(r1x, r1y)
    n2 = np.hypot(r2x, r2y)
    r0x, r0y = bx - ax, by - ay
    dot = r0x * (r1x / n1 - r2x / n2) + r0y * (r1y / n1 - r2y / n2)
    return cross / cross**2 * dot / (4.0 * np.pi)


def _w_leg(px, py, sx, sy):
    """Upwash at P from a unit semi-infinite filament starting at S, running to +∞ along x."""
    rx, ry = px - sx, py - sy
    return (1.0 + rx / np.hypot(rx, ry)) / ry / (4.0 * np.pi)


def solve_lattice(semispan, x_qc, chord, alpha_rad, twist=None, n=800) -> LatticeResult:
    edges_y = -semispan * np.cos(np.pi * np.arange(n + 1) / n)
    edges_x = x_qc(edges_y)
    yc = 0.5 * (edges_y[:-1] + edges_y[1:])
    xc = x_qc(yc) + 0.5 * chord(yc)  # 3/4-chord control point
    px, py = xc[:, None], yc[:, None]
    ax, ay = edges_x[None, :-1], edges_y[None, :-1]
    bx, by = edges_x[None, 1:], edges_y[None, 1:]
    aic = _w_bound(px, py, ax, ay, bx, by) + _w_leg(px, py, bx, by) - _w_leg(px, py, ax, ay)
    incidence = alpha_rad + (twist(yc) if twist is not None else 0.0)
    gamma = np.linalg.solve(aic, -np.sin(incidence) * np.ones(n))  # Γ/U∞
    dy = np.diff(edges_y)
    area = np.sum(chord(yc) * dy)
    CL = 2.0 * np.sum(gamma * dy) / area
    # Trefftz plane: 2-D vortices at the panel edges.
    tp = (1.0 / (yc[:, None] - edges_y[None, 1:]) - 1.0 / (yc[:, None] - edges_y[None, :-1])) / (2.0 * np.pi)
    w_trefftz = tp @ gamma
    CDi = -np.sum(gamma * w_trefftz * dy) / area
    aspect_ratio = (2.0 * semispan) ** 2 / area
    return LatticeResult(CL=CL, CDi=CDi, e=CL**2 / (np.pi * aspect_ratio * CDi))
