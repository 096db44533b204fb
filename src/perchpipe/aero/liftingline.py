"""Extended (modified Weissinger) lifting-line method, Ch. 1 (1.1)–(1.39): the solver.

The wing's bound vortex lies on an arbitrary planar quarter-chord curve and
sheds a flat semi-infinite wake; the Pistolesi–Weissinger condition is applied
at the 3/4-chord points. The circulation is a Multhopp sine series of ``m``
terms and the regular integrals use a trapezoid rule of ``M`` interior points;
the kernels and the influence matrix are in :mod:`perchpipe.aero.vortex`.

Usage::

    from perchpipe.aero import geometry

    from perchpipe.aero import liftingline
    wing = geometry.elliptic(span=2.0, aspect_ratio=10.0)
    res = liftingline.solve(wing, np.radians([0.0, 3.0, 6.0]))
    res.CL, res.CDi, res.e

The influence matrix depends only on the planform, so :func:`build` assembles
and LU-factors it once; :meth:`LiftingLineSystem.solve` then handles any batch
of angles of attack and extra twist (incidence, flap-induced zero-lift shift)
as right-hand-side columns of one triangular solve.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import lu_factor, lu_solve

from perchpipe.aero.geometry import Planform
from perchpipe.aero.sections import SectionTables
from perchpipe.aero.vortex import weissinger_matrix

FloatArray = NDArray[np.float64]

__all__ = [
    "LiftingLineSystem",
    "SectionTables",
    "LiftingLineResult",
    "ResolutionWarning",
    "build",
    "solve",
]

#: Above this spanwise resolution (see :attr:`LiftingLineSystem.resolution`) the
#: trapezoid rule no longer resolves the bound-vortex kernel and C_L falls short
#: (the threshold is measured on elliptic wings: docs/decisions.md).
MAX_RESOLUTION = 0.35


class ResolutionWarning(RuntimeWarning):
    """The Multhopp spacing is too coarse for the local chord (increase m and M)."""


@dataclass(frozen=True)
class LiftingLineResult:
    """Loads of one planform at a batch of ``n`` angles of attack.

    Spanwise arrays are ``(n, m)`` (or ``(m,)`` for a scalar ``alpha_rad``),
    at the Multhopp control points ``y`` ordered from the right tip to the
    left tip. Section coefficients ``cl``/``cd`` are in the freestream (xz)
    frame after the (1.30) rotation, referred to the local chord; ``cm`` is the section
    moment about the quarter chord (zero for the linear sections of :meth:`solve`).
    Moments are about the planform origin (x = 0), nose-up positive. ``converged``,
    ``iterations``, ``residual_rad`` (last change of α_eff) and ``in_polar_range`` report the
    nonlinear section iteration of
    :meth:`LiftingLineSystem.solve_sections` (always true / 0 / true for linear sections).
    """

    alpha_rad: FloatArray
    CL: FloatArray
    CDi: FloatArray
    CD: FloatArray
    e: FloatArray
    CM: FloatArray
    x_cp: FloatArray
    lift_N: FloatArray
    drag_N: FloatArray
    y: FloatArray
    chord_m: FloatArray
    x_qc_m: FloatArray
    gamma: FloatArray
    downwash_rad: FloatArray
    alpha_eff_rad: FloatArray
    cl: FloatArray
    cd: FloatArray
    cm: FloatArray
    lift_per_span_Npm: FloatArray
    drag_per_span_Npm: FloatArray
    converged: NDArray[np.bool_]
    iterations: NDArray[np.int_]
    residual_rad: FloatArray
    in_polar_range: NDArray[np.bool_]
    x_cg: float
    S: float
    mac: float
    span: float
    aspect_ratio: float
    rho_kgpm3: float
    speed_mps: float


@dataclass(frozen=True, eq=False)
class _SectionState:
    """Per-case section results a solve hands to :meth:`LiftingLineSystem._loads` ((n,) or (n, m) arrays).

    ``gamma`` is the nondimensional circulation G; ``cl_wind`` the Kutta–Joukowski section lift
    before the (1.30) rotation; ``cd_wind``, ``cm`` the polar's profile drag and moment (None for
    linear sections); ``residual_rad`` the last change of α_eff (None: not iterated).
    """

    alpha_rad: FloatArray
    gamma: FloatArray
    downwash_rad: FloatArray
    alpha_eff_rad: FloatArray
    cl_wind: FloatArray
    cd_wind: FloatArray | None
    cm: FloatArray | None
    converged: NDArray[np.bool_]
    iterations: NDArray[np.int_]
    in_range: NDArray[np.bool_]
    residual_rad: FloatArray | None


@dataclass(frozen=True, eq=False)
class LiftingLineSystem:
    """The factored modified-Weissinger system of one planform, (1.25)."""

    planform: Planform
    m: int
    M: int
    phi: FloatArray
    y: FloatArray
    chord_m: FloatArray
    x_qc_m: FloatArray
    twist_rad: FloatArray
    lift_slope: FloatArray
    alpha_zero_lift_rad: FloatArray
    matrix: FloatArray
    lu: tuple[FloatArray, NDArray[np.int32]]
    induced: FloatArray
    span_weights_m: FloatArray
    S: float
    mac: float
    x_cg: float
    resolution: float

    def rhs(self, alpha_rad: ArrayLike, extra_twist_rad: ArrayLike | None = None) -> FloatArray:
        """Right-hand sides (m, n): (1.26), with the real-airfoil correction (1.27).

        α_ν → (C_lα,ν/2π)(α + θ_ν + Δθ_ν − α_0L,ν); for ideal sections this is α + θ_ν.
        ``extra_twist_rad`` (n, m) or (m,) adds incidence changes per case.
        """
        alpha = np.atleast_1d(np.asarray(alpha_rad, dtype=float))
        local = alpha[None, :] + self.twist_rad[:, None] - self.alpha_zero_lift_rad[:, None]
        if extra_twist_rad is not None:
            extra = np.asarray(extra_twist_rad, dtype=float)
            local = local + (extra[:, None] if extra.ndim == 1 else extra.T)
        return (self.lift_slope / (2.0 * np.pi))[:, None] * local

    def circulation(self, rhs: FloatArray) -> FloatArray:
        """Nondimensional circulation G = Γ/(y0 U∞) at the control points, (m, n)."""
        return lu_solve(self.lu, rhs, check_finite=False)

    def geometric_incidence(self, alpha_rad: FloatArray, extra_twist_rad: ArrayLike | None) -> FloatArray:
        """α + θ_ν (+ Δθ_ν) per case and station, (n, m)."""
        local = alpha_rad[:, None] + self.twist_rad[None, :]
        if extra_twist_rad is not None:
            extra = np.asarray(extra_twist_rad, dtype=float)
            local = local + (extra[None, :] if extra.ndim == 1 else extra)
        return local

    def solve(
        self,
        alpha_rad: ArrayLike,
        *,
        extra_twist_rad: ArrayLike | None = None,
        rho_kgpm3: float = 1.225,
        speed_mps: float = 1.0,
    ) -> LiftingLineResult:
        """Loads at every angle of attack in ``alpha_rad`` (one triangular solve for all).

        Sections are the planform's linear ones (ideal, or slope and zero-lift angle through
        (1.27)); section lift is Kutta–Joukowski, c_l = 2Γ/(U c), without profile drag.
        """
        scalar = np.ndim(alpha_rad) == 0
        alpha = np.atleast_1d(np.asarray(alpha_rad, dtype=float))
        G = np.ascontiguousarray(self.circulation(self.rhs(alpha, extra_twist_rad)).T)  # (n, m)
        eps = G @ self.induced.T  # Munk downwash, (1.29)
        alpha_eff = self.geometric_incidence(alpha, extra_twist_rad) - eps
        cl_wind = G * (2.0 * self.planform.semispan / self.chord_m)[None, :]
        ones = np.ones(alpha.shape, dtype=bool)
        zeros = np.zeros(alpha.shape, dtype=int)
        state = _SectionState(alpha, G, eps, alpha_eff, cl_wind, None, None, ones, zeros, ones, None)
        return self._loads(state, rho_kgpm3, speed_mps, scalar)

    def solve_sections(
        self,
        alpha_rad: ArrayLike,
        tables: SectionTables,
        variant: ArrayLike | None = None,
        *,
        extra_twist_rad: ArrayLike | None = None,
        tol_rad: float = 1e-7,
        max_iter: int = 100,
        relax: float = 1.0,
        min_slope_per_rad: float = 0.5,
        rho_kgpm3: float = 1.225,
        speed_mps: float = 1.0,
    ) -> LiftingLineResult:
        """Loads with tabulated (nonlinear) section polars: (1.27) iterated at every station.

        Each iteration linearises every station's polar at its current effective angle,
        c_l ≈ a (α − α_0L) with a the local slope (at least ``min_slope_per_rad``, so stalled
        stations keep a well-posed right-hand side) and α_0L = α_eff − c_l/a, solves the
        factored system for all cases at once, and updates α_eff = α + θ − ε. A case has
        converged when no station's α_eff moves by more than ``tol_rad``; cases that do not
        within ``max_iter`` are returned with ``converged = False``, never silently.
        Section lift is Kutta–Joukowski from the converged Γ; profile drag and the quarter-chord
        moment are the polar's c_d, c_m at the converged α_eff; all rotated by (1.30).

        ``variant`` (n,) selects, per case, the table variant (e.g. a flap deflection).
        """
        scalar = np.ndim(alpha_rad) == 0
        alpha = np.atleast_1d(np.asarray(alpha_rad, dtype=float))
        n = alpha.size
        variant = np.zeros(n, dtype=int) if variant is None else np.broadcast_to(np.asarray(variant, dtype=int), (n,))
        if tables.cl.shape[1] != self.m:
            raise ValueError(f"section tables have {tables.cl.shape[1]} stations, the system has m = {self.m}")
        geo = self.geometric_incidence(alpha, extra_twist_rad)
        alpha_eff = geo.copy()
        converged = np.zeros(n, dtype=bool)
        iterations = np.zeros(n, dtype=int)
        active = np.arange(n)
        G = np.zeros((n, self.m))
        # Per-case under-relaxation, halved whenever a case's update grows: noisy polar slopes
        # near stall otherwise make the fixed-point iteration cycle.
        damping = np.full(n, float(relax))
        residual = np.zeros(n)
        last_step = np.full(n, np.inf)
        # Row by row (each case's numbers independent of the batch it is solved in: a table's
        # cases come in shard- and convergence-dependent batches), see _rows_times.
        inverse = lu_solve(self.lu, np.eye(self.m), check_finite=False)
        for it in range(1, max_iter + 1):
            a_eff = alpha_eff[active]
            cl_p, slope = tables.lift_and_slope(a_eff, variant[active])
            slope = np.maximum(slope, min_slope_per_rad)
            rhs = (slope * (geo[active] - a_eff) + cl_p) / (2.0 * np.pi)  # (1.27) with a, α_0L local
            G_act = _rows_times(rhs, inverse)
            new = geo[active] - _rows_times(G_act, self.induced)
            step = np.max(np.abs(new - a_eff), axis=1)
            grew = step > last_step[active]
            damping[active[grew]] = np.maximum(0.5 * damping[active[grew]], 0.02)
            last_step[active] = step
            alpha_eff[active] = a_eff + damping[active, None] * (new - a_eff)
            G[active] = G_act
            iterations[active] = it
            residual[active] = step
            done = step < tol_rad
            converged[active[done]] = True
            active = active[~done]
            if active.size == 0:
                break
        eps = geo - alpha_eff
        _, cd_w, cm_w = tables.evaluate(alpha_eff, variant)
        # Section lift from the circulation (Kutta–Joukowski), not c_l(α_eff) from the polar:
        # with Munk's ε the polar value is inconsistent with the Weissinger circulation (measured:
        # docs/decisions.md), whereas Γ is what the vortex-lattice check validates. Profile drag
        # and the section moment come from the polar at α_eff.
        cl_w = G * (2.0 * self.planform.semispan / self.chord_m)[None, :]
        in_range = np.all((alpha_eff >= tables.alpha_rad[0]) & (alpha_eff <= tables.alpha_rad[-1]), axis=1)
        state = _SectionState(alpha, G, eps, alpha_eff, cl_w, cd_w, cm_w, converged, iterations, in_range, residual)
        return self._loads(state, rho_kgpm3, speed_mps, scalar)

    def integrate(
        self, cl: FloatArray, cd: FloatArray, cm: FloatArray | None = None, stations: NDArray[np.bool_] | None = None
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """C_L, C_D and C_M (about x = 0, on S and c̄) of the section coefficients ``cl``, ``cd``
        (freestream frame) and ``cm`` (quarter chord), (n, m): (1.31)–(1.38), integrated in φ
        (dy = y0 sin φ dφ, exact for the sine series). ``stations`` (m,) keeps only
        those stations: the share of the loads one part of the span carries (the shares of
        complementary masks add up to the whole)."""
        w = self.span_weights_m * self.chord_m
        if stations is not None:
            w = np.where(stations, w, 0.0)
        S, mac = self.S, self.mac
        CL = _rows_dot(cl, w) / S
        CD = _rows_dot(cd, w) / S
        CM = -_rows_dot(cl, w * self.x_qc_m) / (S * mac)
        if cm is not None:  # section moments about the quarter chord, (1.37) plus c_m c² terms
            CM = CM + _rows_dot(cm, w * self.chord_m) / (S * mac)
        return CL, CD, CM

    def _loads(self, state: _SectionState, rho_kgpm3: float, speed_mps: float, scalar: bool) -> LiftingLineResult:
        """Rotate section forces into the freestream frame (1.30) and integrate ((1.31)–(1.38))."""
        alpha, G, eps, alpha_eff, cl_wind, cd_wind, cm = (
            state.alpha_rad,
            state.gamma,
            state.downwash_rad,
            state.alpha_eff_rad,
            state.cl_wind,
            state.cd_wind,
            state.cm,
        )
        converged, iterations, in_range, residual = (
            state.converged,
            state.iterations,
            state.in_range,
            state.residual_rad,
        )
        cos_e, sin_e = np.cos(eps), np.sin(eps)
        cl = cl_wind * cos_e
        cdi = cl_wind * sin_e
        cd = cdi
        if cd_wind is not None:
            cl = cl - cd_wind * sin_e
            cd = cdi + cd_wind * cos_e
        S, mac = self.S, self.mac
        CL, CD, CM = self.integrate(cl, cd, cm)
        CDi = _rows_dot(cdi, self.span_weights_m * self.chord_m) / S
        with np.errstate(divide="ignore", invalid="ignore"):
            x_cp = np.where(np.abs(CL) > 1e-9, -CM * mac / CL, np.nan)
            e = np.where(CDi > 0.0, CL**2 / (np.pi * self.planform.aspect_ratio * CDi), np.nan)
        q = 0.5 * rho_kgpm3 * speed_mps**2
        arrays = dict(
            alpha_rad=alpha,
            CL=CL,
            CDi=CDi,
            CD=CD,
            e=e,
            CM=CM,
            x_cp=x_cp,
            lift_N=q * S * CL,
            drag_N=q * S * CD,
            gamma=G * self.planform.semispan,
            downwash_rad=eps,
            alpha_eff_rad=alpha_eff,
            cl=cl,
            cd=cd,
            cm=np.zeros_like(cl) if cm is None else cm,
            lift_per_span_Npm=q * cl * self.chord_m,
            drag_per_span_Npm=q * cd * self.chord_m,
            converged=converged,
            iterations=iterations,
            in_polar_range=in_range,
            residual_rad=np.zeros(alpha.shape) if residual is None else residual,
        )
        if scalar:
            arrays = {k: v[0] for k, v in arrays.items()}
        return LiftingLineResult(
            **arrays,
            y=self.y,
            chord_m=self.chord_m,
            x_qc_m=self.x_qc_m,
            x_cg=self.x_cg,
            S=S,
            mac=mac,
            span=self.planform.span,
            aspect_ratio=self.planform.aspect_ratio,
            rho_kgpm3=rho_kgpm3,
            speed_mps=speed_mps,
        )


def _rows_times(a: FloatArray, b: FloatArray) -> FloatArray:
    """``a @ b.T`` for a batch of cases ``a`` (n, k), each row's numbers independent of n and of
    the other rows. BLAS (matmul, lu_solve) is not: its kernels differ with the batch's size
    (a single row goes through gemv) and with a row's place in the batch, by 1e-16, so a table
    computed in shards would depend on the shard count. numpy's einsum reduces every row the
    same way."""
    return np.einsum("nk,jk->nj", a, b)


def _rows_dot(a: FloatArray, w: FloatArray) -> FloatArray:
    """``a @ w`` (n, k) x (k,), row by row like :func:`_rows_times`."""
    return np.einsum("nk,k->n", a, w)


def build(planform: Planform, *, m: int = 101, M: int = 101) -> LiftingLineSystem:
    """Assemble (:func:`perchpipe.aero.vortex.weissinger_matrix`, (1.23)–(1.25)) and LU-factor ``planform``'s system.

    Warns (:class:`ResolutionWarning`) when the Multhopp spacing is too coarse for the local chord.
    """
    if m < 3 or M < 3:
        raise ValueError(f"need m >= 3 and M >= 3 (got m={m}, M={M})")
    y0 = planform.semispan
    discrete = weissinger_matrix(planform, m, M)
    phi, y, matrix = discrete.phi, discrete.y_m, discrete.matrix
    if not np.all(np.isfinite(matrix)):
        raise FloatingPointError(f"{planform.name}: influence matrix has non-finite entries")
    # Local node spacing in η measured in semichords: the kernel R peaks over
    # ~c/y0 in η, so spacing coarser than that under-integrates it.
    resolution = float(np.max(discrete.b * np.sin(phi) * np.pi / (min(m, M) + 1)))
    if resolution > MAX_RESOLUTION:
        warnings.warn(
            f"{planform.name}: spanwise resolution {resolution:.2f} > {MAX_RESOLUTION} "
            f"(m={m}, M={M}, aspect ratio {planform.aspect_ratio:.3g}); C_L will be low — "
            f"increase m and M to about {int(np.ceil((m + 1) * resolution / 0.25))}",
            ResolutionWarning,
            stacklevel=2,
        )

    return LiftingLineSystem(
        planform=planform,
        m=m,
        M=M,
        phi=phi,
        y=y,
        chord_m=discrete.chord_m,
        x_qc_m=discrete.x_qc_m,
        twist_rad=planform.theta(y),
        lift_slope=planform.section_lift_slope(y),
        alpha_zero_lift_rad=planform.section_alpha_zero_lift(y),
        matrix=matrix,
        lu=lu_factor(matrix, check_finite=False),
        induced=0.5 * discrete.t1,
        span_weights_m=(np.pi / (m + 1)) * y0 * np.sin(phi),
        S=planform.area,
        mac=planform.mean_aerodynamic_chord,
        x_cg=planform.x_cg,
        resolution=resolution,
    )


def solve(
    planform: Planform,
    alpha_rad: ArrayLike,
    *,
    m: int = 101,
    M: int = 101,
    extra_twist_rad: ArrayLike | None = None,
    rho_kgpm3: float = 1.225,
    speed_mps: float = 1.0,
) -> LiftingLineResult:
    """Build the system for ``planform`` and solve at ``alpha_rad`` (scalar or array).

    Equivalent to ``build(planform, m=m, M=M).solve(alpha_rad, ...)``; keep the
    system from :func:`build` to reuse its factorisation across calls.
    """
    return build(planform, m=m, M=M).solve(
        alpha_rad, extra_twist_rad=extra_twist_rad, rho_kgpm3=rho_kgpm3, speed_mps=speed_mps
    )
