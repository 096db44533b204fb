"""Wing planforms for the lifting-line solver (Ch. 1 §2; the gull wing of (1.40)–(1.41)).

A :class:`Planform` is a planar wing described by vectorised callables of the
spanwise coordinate ``y`` (metres, ``-semispan <= y <= semispan``):

* ``quarter_chord_x(y)``: streamwise position of the quarter-chord curve, m
  (x downstream; every builder here puts the origin at the root leading edge);
* ``chord(y)``: streamwise chord, m;
* ``twist(y)``: geometric twist added to the wing angle of attack, rad;
* ``quarter_chord_slope(y)``: dx/dy of the quarter-chord curve (optional:
  a central difference of ``quarter_chord_x`` is used when omitted).

Section properties for the real-airfoil correction (1.27) are the
optional callables ``lift_slope(y)`` (per rad, default 2π) and
``alpha_zero_lift(y)`` (rad, default 0). ``airfoil_stations`` assigns named
airfoils to spanwise stations; sections between stations are lofted linearly.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import quad
from scipy.optimize import brentq

SpanFunction = Callable[[NDArray[np.float64]], ArrayLike]

#: k = sqrt(3/7) keeps the gull wing's c.g. fixed for every curvature (Ch. 1, (1.40)).
GULL_K = float(np.sqrt(3.0 / 7.0))

_GAUSS_NODES = 256


class PlanformError(ValueError):
    """A planform whose geometry is not physically meaningful."""


def _half_span_nodes(semispan: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Gauss–Legendre nodes in φ on each half wing (y = y0 cos φ).

    Splitting at the root keeps |y| kinks (swept and gull wings) at a panel
    edge, so the rule stays spectrally accurate; working in φ resolves the
    square-root behaviour of elliptic chords at the tips.
    """
    phi, weights = _gauss_phi()
    return semispan * np.cos(phi), weights * semispan * np.sin(phi)


@lru_cache(maxsize=1)
def _gauss_phi() -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    t, w = np.polynomial.legendre.leggauss(_GAUSS_NODES)
    phi_right = 0.25 * np.pi * (t + 1.0)  # [0, π/2]
    phi = np.concatenate([phi_right, phi_right + 0.5 * np.pi])
    return phi, np.concatenate([w, w]) * 0.25 * np.pi


def _constant(value: float) -> SpanFunction:
    return lambda y: np.full(np.shape(y), value, dtype=float)


@dataclass(frozen=True)
class Planform:
    """A planar wing: semispan and spanwise callables (see module docstring).

    Raises :class:`PlanformError` if the semispan is not positive, the chord
    is not positive inside the span, or any callable returns non-finite values.
    """

    semispan: float
    quarter_chord_x: SpanFunction
    chord: SpanFunction
    twist: SpanFunction | None = None
    quarter_chord_slope: SpanFunction | None = None
    lift_slope: SpanFunction | None = None
    alpha_zero_lift: SpanFunction | None = None
    airfoil_stations: tuple[tuple[float, str], ...] = ()
    name: str = "wing"

    def __post_init__(self) -> None:
        if not np.isfinite(self.semispan) or self.semispan <= 0.0:
            raise PlanformError(f"{self.name}: semispan must be a positive finite number, got {self.semispan!r}")
        y_tip_to_tip = self.semispan * np.cos(np.linspace(0.0, np.pi, 201))
        y_inner = y_tip_to_tip[1:-1]
        for label, func in (
            ("quarter_chord_x", self.quarter_chord_x),
            ("chord", self.chord),
            ("twist", self.twist),
            ("quarter_chord_slope", self.quarter_chord_slope),
            ("lift_slope", self.lift_slope),
            ("alpha_zero_lift", self.alpha_zero_lift),
        ):
            if func is None:
                continue
            values = np.asarray(func(y_tip_to_tip), dtype=float)
            if values.shape != y_tip_to_tip.shape:
                raise PlanformError(
                    f"{self.name}: {label}(y) must be vectorised: returned shape {values.shape} "
                    f"for input shape {y_tip_to_tip.shape}"
                )
            if not np.all(np.isfinite(values)):
                bad = y_tip_to_tip[~np.isfinite(values)][0]
                raise PlanformError(f"{self.name}: {label}(y) is not finite at y = {bad:.6g} m")
        chord_inner = np.asarray(self.chord(y_inner), dtype=float)
        if np.any(chord_inner <= 0.0):
            bad = y_inner[chord_inner <= 0.0][0]
            raise PlanformError(
                f"{self.name}: chord must be positive inside the span, got {chord_inner[chord_inner <= 0.0][0]:.6g} m "
                f"at y = {bad:.6g} m"
            )
        if self.lift_slope is not None and np.any(np.asarray(self.lift_slope(y_inner)) <= 0.0):
            raise PlanformError(f"{self.name}: section lift slope must be positive")
        stations = [s for s, _ in self.airfoil_stations]
        if any(b <= a for a, b in zip(stations, stations[1:])):
            raise PlanformError(f"{self.name}: airfoil stations must be strictly increasing in |y|")

    # --- evaluation helpers -------------------------------------------------
    def x_qc(self, y: ArrayLike) -> NDArray[np.float64]:
        """Quarter-chord x(y), m."""
        return np.asarray(self.quarter_chord_x(np.asarray(y, dtype=float)), dtype=float)

    def slope(self, y: ArrayLike) -> NDArray[np.float64]:
        """dx/dy of the quarter-chord curve; central difference if no callable was given."""
        y = np.asarray(y, dtype=float)
        if self.quarter_chord_slope is not None:
            return np.asarray(self.quarter_chord_slope(y), dtype=float)
        h = 1e-6 * self.semispan
        return (self.x_qc(y + h) - self.x_qc(y - h)) / (2.0 * h)

    def c(self, y: ArrayLike) -> NDArray[np.float64]:
        """Chord c(y), m."""
        return np.asarray(self.chord(np.asarray(y, dtype=float)), dtype=float)

    def theta(self, y: ArrayLike) -> NDArray[np.float64]:
        """Twist θ(y), rad (zero when not given)."""
        y = np.asarray(y, dtype=float)
        return np.zeros_like(y) if self.twist is None else np.asarray(self.twist(y), dtype=float)

    def section_lift_slope(self, y: ArrayLike) -> NDArray[np.float64]:
        """Section lift-curve slope, per rad (2π for ideal sections)."""
        y = np.asarray(y, dtype=float)
        if self.lift_slope is None:
            return np.full_like(y, 2.0 * np.pi)
        return np.asarray(self.lift_slope(y), dtype=float)

    def section_alpha_zero_lift(self, y: ArrayLike) -> NDArray[np.float64]:
        """Section zero-lift angle, rad (0 for ideal sections)."""
        y = np.asarray(y, dtype=float)
        if self.alpha_zero_lift is None:
            return np.zeros_like(y)
        return np.asarray(self.alpha_zero_lift(y), dtype=float)

    @property
    def ideal_sections(self) -> bool:
        return self.lift_slope is None and self.alpha_zero_lift is None

    # --- integrated geometry ------------------------------------------------
    @property
    def span(self) -> float:
        """Projected span b = 2 y0, m."""
        return 2.0 * self.semispan

    @property
    def area(self) -> float:
        """Planform area S = ∫ c dy, m² (spectrally accurate quadrature)."""
        y, dy = _half_span_nodes(self.semispan)
        return float(np.sum(self.c(y) * dy))

    @property
    def mean_aerodynamic_chord(self) -> float:
        """c̄ = (1/S) ∫ c² dy, m (Ch. 1, with (1.31)–(1.38))."""
        y, dy = _half_span_nodes(self.semispan)
        return float(np.sum(self.c(y) ** 2 * dy) / self.area)

    @property
    def aspect_ratio(self) -> float:
        return self.span**2 / self.area

    @property
    def x_cg(self) -> float:
        """Centre of gravity of a constant-density wing, m (1.39).

        Mass per span ∝ c², section centroid at mid-chord x_c/4 + c/4 (the
        OCR loses the centroid; mid-chord is the uniform plate's).
        """
        y, dy = _half_span_nodes(self.semispan)
        c = self.c(y)
        x_mid = self.x_qc(y) + 0.25 * c
        return float(np.sum(c**2 * x_mid * dy) / np.sum(c**2 * dy))

    def airfoil_weights(self, y: ArrayLike) -> tuple[tuple[str, ...], NDArray[np.float64]]:
        """Linear lofting weights of each named airfoil at stations ``y``.

        Returns the airfoil names and a ``(len(names), len(y))`` weight array
        whose columns sum to one; beyond the outermost stations the nearest
        airfoil is used.
        """
        if not self.airfoil_stations:
            raise PlanformError(f"{self.name}: no airfoil stations assigned")
        eta = np.abs(np.asarray(y, dtype=float))
        stations = np.array([s for s, _ in self.airfoil_stations])
        names = tuple(n for _, n in self.airfoil_stations)
        weights = np.empty((len(stations), eta.size))
        for i in range(len(stations)):
            basis = np.zeros(len(stations))
            basis[i] = 1.0
            weights[i] = np.interp(eta.ravel(), stations, basis)
        return names, weights


# --- builders ---------------------------------------------------------------


def elliptic(span: float, aspect_ratio: float, *, name: str = "elliptic") -> Planform:
    """Unswept elliptic wing: c = c0 √(1 − (2y/b)²), c0 = 4b/(π AR); straight quarter-chord line."""
    semispan = 0.5 * span
    c0 = 8.0 * semispan / (np.pi * aspect_ratio)
    return Planform(
        semispan=semispan,
        quarter_chord_x=_constant(0.25 * c0),
        quarter_chord_slope=_constant(0.0),
        chord=lambda y: c0 * np.sqrt(np.clip(1.0 - (y / semispan) ** 2, 0.0, None)),
        name=name,
    )


def rectangular(span: float, aspect_ratio: float, sweep_deg: float = 0.0, *, name: str = "rectangular") -> Planform:
    """Constant-chord wing c = b/AR, quarter-chord line swept by ``sweep_deg`` (aft positive)."""
    chord = span / aspect_ratio
    return trapezoidal(span, chord, 1.0, sweep_deg, name=name)


def trapezoidal(
    span: float, root_chord: float, taper: float, sweep_qc_deg: float, *, name: str = "trapezoidal"
) -> Planform:
    """Straight-tapered wing with quarter-chord sweep ``sweep_qc_deg`` (aft positive), taper = c_tip/c_root."""
    if taper <= 0.0:
        raise PlanformError(f"{name}: taper ratio must be positive, got {taper!r}")
    semispan = 0.5 * span
    tan_sweep = float(np.tan(np.radians(sweep_qc_deg)))
    return Planform(
        semispan=semispan,
        quarter_chord_x=lambda y: 0.25 * root_chord + np.abs(y) * tan_sweep,
        quarter_chord_slope=lambda y: np.sign(y) * tan_sweep,
        chord=lambda y: root_chord * (1.0 - (1.0 - taper) * np.abs(y) / semispan),
        name=name,
    )


def _gull_curve(a: float, semispan: float) -> tuple[SpanFunction, SpanFunction]:
    """(1.40): x − x_root = a·y0[(η/k)⁴ − (η/k)²], η = y/y0, and its slope."""
    k2 = GULL_K**2

    def offset(y: NDArray[np.float64]) -> NDArray[np.float64]:
        eta2 = (np.asarray(y) / semispan) ** 2
        return a * semispan * (eta2**2 / k2**2 - eta2 / k2)

    def slope(y: NDArray[np.float64]) -> NDArray[np.float64]:
        eta = np.asarray(y) / semispan
        return a * (4.0 * eta**3 / k2**2 - 2.0 * eta / k2)

    return offset, slope


def gull_arc_semispan(a: float, semispan: float) -> float:
    """Semispan y0′ whose gull curve (scaled by y0′) has arc length ``semispan`` (Ch. 1, (1.41))."""
    if a == 0.0:
        return semispan

    def arc_minus_target(y0p: float) -> float:
        _, slope = _gull_curve(a, y0p)
        length, _ = quad(
            lambda y: np.sqrt(1.0 + slope(np.array(y)) ** 2), 0.0, y0p, epsabs=1e-13, epsrel=1e-13, limit=200
        )
        return length - semispan

    return float(brentq(arc_minus_target, 1e-3 * semispan, semispan, xtol=1e-14, rtol=1e-14))


def gull(
    a: float,
    family: str = "constant_span",
    *,
    span: float = 2.0,
    aspect_ratio: float = 10.0,
    twist_max_deg: float = 0.0,
) -> Planform:
    """Gull wing of the Chapter 1 study, (1.40)–(1.41).

    ``a`` is the curvature parameter (a = 0: straight elliptic wing). The chord
    is elliptic with the root chord c0 = 8 y0/(π AR) of the straight wing.
    ``family="constant_span"`` keeps y0 = b/2 (and so S and AR);
    ``"constant_arc_length"`` shrinks the semispan to y0′ so that the curve's
    arc length stays y0 (curve and ellipse scaled by y0′). The twist is
    θ_max sin(π|y|/(k y0)), positive (nose-up) inboard of |η| = k.
    """
    if family not in ("constant_span", "constant_arc_length"):
        raise PlanformError(f"gull: family must be 'constant_span' or 'constant_arc_length', got {family!r}")
    base_semispan = 0.5 * span
    c0 = 8.0 * base_semispan / (np.pi * aspect_ratio)
    semispan = base_semispan if family == "constant_span" else gull_arc_semispan(a, base_semispan)
    offset, slope = _gull_curve(a, semispan)
    twist_max = np.radians(twist_max_deg)
    return Planform(
        semispan=semispan,
        quarter_chord_x=lambda y: 0.25 * c0 + offset(y),
        quarter_chord_slope=slope,
        chord=lambda y: c0 * np.sqrt(np.clip(1.0 - (np.asarray(y) / semispan) ** 2, 0.0, None)),
        twist=(lambda y: twist_max * np.sin(np.pi * np.abs(y) / (GULL_K * semispan))) if twist_max_deg else None,
        name=f"gull_{family}_a{a:g}",
    )
