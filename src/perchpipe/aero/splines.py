"""Tensor-product cubic B-splines of the database tables, for the smooth CasADi lookups.

The table is padded with linearly continued nodes (:func:`pad_linearly`), fitted one axis at a
time (:func:`tensor_spline_coefficients`), and differentiated along α exactly
(:func:`spline_derivative_first_axis`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


#: Extra nodes beyond each end of an axis, in steps of that end's spacing, for the B-spline
#: lookups: the table is continued linearly there, so the spline is (nearly) the linear
#: continuation of :class:`GridFunction` out to 113 steps without clamping. The offsets grow
#: by 1.5 per node: faster growth (2 or 4) leaves the spline fit (measured with CasADi's) so
#: ill-conditioned that in 3-D it no longer reproduces the table at its own nodes.
_PAD_STEPS = tuple(float(np.sum(1.5 ** np.arange(k + 1))) for k in range(10))


def pad_linearly(axes: Sequence[FloatArray], values: FloatArray) -> tuple[list[FloatArray], FloatArray]:
    """Continue ``values`` (outputs first, then one axis per entry of ``axes``) linearly beyond
    every axis with the slope of its end interval, at the offsets :data:`_PAD_STEPS`."""
    out_axes = []
    for k, a in enumerate(axes):
        ax = 1 + k
        if a.size < 2:
            out_axes.append(a)
            continue
        lo_step, hi_step = a[1] - a[0], a[-1] - a[-2]
        first, second = np.take(values, [0], axis=ax), np.take(values, [1], axis=ax)
        last, before = np.take(values, [-1], axis=ax), np.take(values, [-2], axis=ax)
        below = [first - (first * 0 + (second - first)) * n for n in _PAD_STEPS[::-1]]
        above = [last + (last - before) * n for n in _PAD_STEPS]
        values = np.concatenate([*below, values, *above], axis=ax)
        out_axes.append(
            np.concatenate([a[0] - lo_step * np.array(_PAD_STEPS[::-1]), a, a[-1] + hi_step * np.array(_PAD_STEPS)])
        )
    return out_axes, values


SPLINE_DEGREE = 3


def tensor_spline_coefficients(axes: Sequence[FloatArray], values: FloatArray) -> tuple[list[list[float]], FloatArray]:
    """Knots and coefficients of the tensor-product cubic spline that interpolates ``values``
    (outputs first, then one axis per entry of ``axes``) at every grid node, not-a-knot ends.

    The interpolation conditions are separable, (B_1 ⊗ … ⊗ B_d) c = v, so the coefficients are
    the 1-D fits applied along one axis after another (SciPy's ``make_interp_spline``): a few
    milliseconds for the padded 3-D wing-body table, where CasADi's ``interpolant("bspline")``
    solves the whole Kronecker system at once (about 25 s; the two agree to 1e-10, tested).
    """
    from scipy.interpolate import make_interp_spline

    coefficients = np.asarray(values, dtype=float)
    knots = []
    for k, axis in enumerate(axes):
        spline = make_interp_spline(np.asarray(axis, dtype=float), coefficients, k=SPLINE_DEGREE, axis=1 + k)
        coefficients = np.moveaxis(spline.c, 0, 1 + k)  # make_interp_spline puts the axis first
        knots.append([float(t) for t in spline.t])
    return knots, coefficients


def spline_derivative_first_axis(
    knots: Sequence[Sequence[float]],
    coefficients: FloatArray,
) -> tuple[list[list[float]], FloatArray]:
    """Knots and coefficients of ∂S/∂x_1 of the tensor spline S (``coefficients``: outputs
    first, then one axis per knot vector): degree one lower along the first axis, with
    d_i = k (c_{i+1} − c_i) / (t_{i+k+1} − t_{i+1}) (de Boor, *A Practical Guide to Splines*, X (15))."""
    t = np.asarray(knots[0], dtype=float)
    c = np.asarray(coefficients, dtype=float)
    n, k = c.shape[1], SPLINE_DEGREE
    span = (t[k + 1 : n + k] - t[1:n]).reshape((1, n - 1) + (1,) * (c.ndim - 2))
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.where(span > 0.0, k * np.diff(c, axis=1) / np.where(span > 0.0, span, 1.0), 0.0)
    return [list(t[1:-1]), *[list(kn) for kn in knots[1:]]], d
