"""The aerodynamic database as every later stage reads it: lookups of the gathered tables.

:class:`AeroDatabase` holds the wing-body table over (α, i_w, δa, θ_b) and the tail table over
(α_t, δe) (Table 2.1); :meth:`AeroDatabase.grid` continues the wing-body beyond its incidence
axis (:func:`continue_incidence`). Two kinds of lookup: :class:`GridFunction` on NumPy arrays
and :func:`casadi_interpolants` on CasADi symbols. The EOM read both through the small lookup
objects :class:`NumpyLookup` and :class:`CasadiLookup` (value and α-slope, per backend).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray
from scipy.interpolate import RegularGridInterpolator
from scipy.sparse.linalg import spsolve

from perchpipe.aero.splines import SPLINE_DEGREE, pad_linearly, spline_derivative_first_axis, tensor_spline_coefficients

FloatArray = NDArray[np.float64]

WINGBODY_AXES = ("alpha_deg", "incidence_deg", "flaperon_deg", "boom_deg")
TAIL_AXES = ("alpha_tail_deg", "elevator_deg")
#: Outputs of the wing-body lookups: the whole wing-body, then the centre body's share (the
#: wings' share is the difference); Chapter 3 blends each part with its own mixing state.
WINGBODY_COLUMNS = ("CL", "CD", "CM_nose", "downwash_tail_deg", "CL_body", "CD_body", "CM_nose_body")
#: the centre body's share of each whole-wing-body column (stations that do not rotate with i_w)
BODY_SHARE = {"CL": "CL_body", "CD": "CD_body", "CM_nose": "CM_nose_body", "downwash_tail_deg": "downwash_body_deg"}
#: where the body's (C_L, C_D, C_M,nose) are among the wing-body lookups' outputs
BODY_OUTPUTS = tuple(WINGBODY_COLUMNS.index(BODY_SHARE[c]) for c in ("CL", "CD", "CM_nose"))
TAIL_COLUMNS = ("CL", "CD", "CM_c4")
COMPONENTS = ("wingbody", "tail")


class GridFunction:
    """Coefficients on a regular grid: linear or smooth interpolation, linear beyond the grid.

    ``values`` has the grid's shape, optionally with a trailing axis of several coefficients
    evaluated together (then the result has that trailing axis too). ``method`` "linear" is a
    direct multilinear interpolation (fast for the few-point queries of an ODE right-hand side);
    any other :class:`scipy.interpolate.RegularGridInterpolator` method ("cubic", "pchip", ...)
    goes through scipy. Outside the grid the value is continued linearly from the nearest grid
    point with the interpolant's gradient there, so attached-flow coefficients extend linearly
    (Chapter 3, the blend (3.15)) instead of being clamped or blowing up.
    """

    def __init__(self, axes: Sequence[FloatArray], values: FloatArray, method: str = "linear"):
        self.axes = [np.asarray(a, dtype=float) for a in axes]
        self.method = method
        self.values = np.asarray(values, dtype=float)
        self._multi = self.values.ndim == len(self.axes) + 1
        self._lo = np.array([a[0] for a in self.axes])
        self._hi = np.array([a[-1] for a in self.axes])
        self._h = np.array([1e-4 * (a[-1] - a[0]) if a.size > 1 else 1.0 for a in self.axes])
        self._flat = np.array([a.size == 1 for a in self.axes])
        if method == "linear":
            self._f = None
            live = [d for d in range(len(self.axes)) if not self._flat[d]]
            grid = np.array(np.meshgrid(*[[0, 1]] * len(live), indexing="ij")).reshape(len(live), -1).T
            self._corners = np.zeros((grid.shape[0], len(self.axes)), dtype=int)
            self._corners[:, live] = grid
            return
        # Spline methods solve for coefficients; the default iterative solver stops at ~1e-6,
        # so grid values would not be reproduced exactly. A direct sparse solve does.
        extra = {"solver": spsolve} if method in ("cubic", "quintic") else {}
        too_short = [
            i for i, a in enumerate(self.axes) if 1 < a.size < {"cubic": 4, "quintic": 6, "pchip": 4}.get(method, 2)
        ]
        if too_short:
            raise ValueError(
                f"method {method!r} needs more grid points on axes {too_short} (sizes {[a.size for a in self.axes]})"
            )
        self._f = RegularGridInterpolator(
            self.axes, self.values, method=method, bounds_error=False, fill_value=None, **extra
        )

    def _multilinear(self, pts: FloatArray) -> FloatArray:
        """Multilinear interpolation, continued linearly beyond the grid."""
        n_pts, n_dim = pts.shape
        index = np.zeros((n_pts, n_dim), dtype=int)
        frac = np.zeros((n_pts, n_dim))
        for d, a in enumerate(self.axes):
            if a.size > 1:
                i = np.clip(np.searchsorted(a, pts[:, d], side="right") - 1, 0, a.size - 2)
                index[:, d] = i
                frac[:, d] = (pts[:, d] - a[i]) / (a[i + 1] - a[i])
        corners = self._corners  # (C, d) 0/1 offsets over the non-flat axes
        idx = index[None, :, :] + corners[:, None, :]
        v = self.values[tuple(idx[..., d] for d in range(n_dim))]  # (C, P[, k])
        # Inside the edge cell (fractions clipped to [0, 1]), then the tangent continuation
        # Σ_d ∂f/∂x_d Δx_d: linear in each direction and without the multilinear cross terms,
        # the same continuation as the spline methods and the CasADi lookups.
        clipped = np.clip(frac, 0.0, 1.0)
        factors = np.where(corners[:, None, :] == 1, clipped[None], 1.0 - clipped[None])  # (C, P, d)
        out = np.einsum("cp,cp...->p...", np.prod(factors, axis=2), v)
        beyond = frac - clipped
        for d in np.nonzero(np.any(beyond != 0.0, axis=0))[0]:
            others = np.prod(np.delete(factors, d, axis=2), axis=2)  # (C, P)
            dweight = np.where(corners[:, d] == 1, 1.0, -1.0)[:, None] * others
            deriv = np.einsum("cp,cp...->p...", dweight, v)
            out = out + deriv * (beyond[:, d][:, None] if self._multi else beyond[:, d])
        return out

    def __call__(self, *coords: FloatArray) -> FloatArray:
        pts = np.stack(np.broadcast_arrays(*[np.asarray(c, dtype=float) for c in coords]), axis=-1)
        shape = pts.shape[:-1]
        pts = pts.reshape(-1, len(self.axes))
        tail_shape = self.values.shape[-1:] if self._multi else ()
        if self._f is None:
            return self._multilinear(pts).reshape(shape + tail_shape)
        inside = np.clip(pts, self._lo, self._hi)
        value = self._f(inside)
        outside = (pts != inside) & ~self._flat
        if np.any(outside):
            for d in np.nonzero(outside.any(axis=0))[0]:
                rows = outside[:, d]
                step = np.where(inside[rows, d] >= self._hi[d], -self._h[d], self._h[d])
                probe = inside[rows].copy()
                probe[:, d] += step
                slope = (self._f(probe) - self._f(inside[rows])) / (step[:, None] if self._multi else step)
                delta = pts[rows, d] - inside[rows, d]
                value[rows] += slope * (delta[:, None] if self._multi else delta)
        return value.reshape(shape + tail_shape)


def _grid(table: pd.DataFrame, axes: Sequence[str], columns: Sequence[str]) -> tuple[list[FloatArray], FloatArray]:
    """The grid axes and the ``columns`` on them, (columns, n1, ..., nd), one sort of the table."""
    coords = [np.unique(table[a].to_numpy()) for a in axes]
    ordered = table.sort_values(list(axes))
    return coords, np.stack([ordered[c].to_numpy().reshape([x.size for x in coords]) for c in columns])


def _linear_along_first_axis(x: FloatArray, values: FloatArray, x_new: FloatArray) -> FloatArray:
    """``values`` (outputs first, then the axis ``x``, then any others) at ``x_new`` along
    ``x``: linear inside, continued with the end intervals' slopes beyond (as GridFunction)."""
    i = np.clip(np.searchsorted(x, x_new, side="right") - 1, 0, x.size - 2)
    t = ((x_new - x[i]) / (x[i + 1] - x[i])).reshape((1, -1) + (1,) * (values.ndim - 2))
    lo, hi = np.take(values, i, axis=1), np.take(values, i + 1, axis=1)
    return lo + (hi - lo) * t


def continue_incidence(
    alpha_deg: FloatArray,
    incidence_deg: FloatArray,
    totals: FloatArray,
    body: FloatArray,
    step_deg: float = 5.0,
    follows: Mapping[int, int] | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The wing-body table continued beyond its wing-incidence axis, so that Table 3.1's
    i_w = ±90° reads bounded, physical attached loads (Chapter 3: attached coefficients
    extend linearly in each surface's own angle; the blend weights them out in separated flow).

    ``totals`` and ``body`` (outputs, α, i_w, ...) hold the whole wing-body and the centre
    body's share (its stations' loads). Beyond an axis end i_e, at i_w = i_e + Δ:

    * the body's share is held at i_e (the body does not rotate with the wings);
    * the wings' share (totals − body) is theirs at (α + Δ, i_e): the outboard panels are at
      the local angle α + i_w, which the table's α axis covers (and continues linearly beyond,
      with its end slopes). The panels' drag and moment thus follow their own polar: a linear
      continuation along i_w instead (an end interval's slope, or the secant over the axis)
      carries the axis end's negative stall out to ±90°, or lets the convex drag fall below
      zero past i_w ≈ 3°, which the optimiser found.
    * What this leaves out: inside the axis the body's angle also sets the upwash it induces
      on the panels, and the table at (α + Δ, i_e) has the body at α + Δ, not α (on the
      synthetic thin-airfoil table, 0.007 of the wings' C_L per degree of Δ).
    * ``follows`` maps an output to the one it is proportional to, for the downwash at the
      tail: its α-dependence is also the wake's geometry (trailing legs along the freestream),
      which rotating the wings does not move. The wings' downwash changes with the wings' C_L
      at the same α, at the ratio Δε_w/ΔC_L,w of the two over the incidence axis.

    New nodes every ``step_deg`` out to (α range + one step) beyond each end: from there on
    every α node + Δ lies past the α axis, where the wings' share is linear in α + Δ, so a
    linear continuation of the returned grid in i_w (GridFunction, the padded B-splines) is
    the same rule out to any incidence. Continuous at i_e; within the axis, unchanged.
    Returns the incidence axis and both arrays on it.
    """
    if incidence_deg.size < 2 or alpha_deg.size < 2:
        return incidence_deg, totals, body
    count = int(np.ceil((alpha_deg[-1] - alpha_deg[0] + step_deg) / step_deg))
    offsets = step_deg * np.arange(1, count + 1)
    wings = totals - body
    # Δ(output)/Δ(lift) of the wings over the whole incidence axis, per α (and other axes)
    ratios = {}
    for output, lift in (follows or {}).items():
        span_lift = np.take(wings[lift], [-1], axis=1) - np.take(wings[lift], [0], axis=1)  # (α, 1, ...)
        span_out = np.take(wings[output], [-1], axis=1) - np.take(wings[output], [0], axis=1)
        usable = np.abs(span_lift) > 1e-9
        ratios[output] = np.where(usable, span_out / np.where(usable, span_lift, 1.0), 0.0)
    ends = []
    for edge, direction in ((0, -1.0), (-1, 1.0)):
        delta = direction * offsets
        edge_wings = np.take(wings, [edge], axis=2)[:, :, 0]  # (outputs, α, ...)
        # the wings' share at (α_j + Δ_k, i_e), shape (outputs, α·Δ, ...) -> (outputs, α, Δ, ...)
        shifted = _linear_along_first_axis(alpha_deg, edge_wings, (alpha_deg[:, None] + delta[None, :]).ravel())
        shifted = shifted.reshape(edge_wings.shape[:1] + (alpha_deg.size, delta.size) + edge_wings.shape[2:])
        for output, lift in (follows or {}).items():
            gained = shifted[lift] - np.take(wings[lift], [edge], axis=1)
            shifted[output] = np.take(wings[output], [edge], axis=1) + ratios[output] * gained
        held = np.repeat(np.take(body, [edge], axis=2), delta.size, axis=2)
        ends.append((incidence_deg[edge] + delta, shifted + held, held))
    (lo_axis, lo_total, lo_body), (hi_axis, hi_total, hi_body) = ends
    return (
        np.concatenate([lo_axis[::-1], incidence_deg, hi_axis]),
        np.concatenate([lo_total[:, :, ::-1], totals, hi_total], axis=2),
        np.concatenate([lo_body[:, :, ::-1], body, hi_body], axis=2),
    )


@dataclass(frozen=True)
class AeroDatabase:
    """Lookup of the gathered tables (angles in degrees as in the tables)."""

    wingbody: pd.DataFrame
    tail: pd.DataFrame
    meta: Mapping[str, Any]

    def grid(self, component: str) -> tuple[list[FloatArray], FloatArray]:
        """Axes and values (outputs first, in the order of :data:`WINGBODY_COLUMNS` /
        :data:`TAIL_COLUMNS`) of a component ("wb" or "tail") as every lookup reads it: the
        wing-body continued beyond its incidence axis by :func:`continue_incidence`."""
        if component == "tail":
            return _grid(self.tail, TAIL_AXES, TAIL_COLUMNS)
        if component != "wb":
            raise ValueError(f"unknown component {component!r}; expected 'wb' or 'tail'")
        missing = sorted(set(BODY_SHARE.values()) - set(self.wingbody.columns))
        if missing:
            raise ValueError(
                f"the wing-body table lacks the body-share columns {missing}: it was written by an "
                "older perchpipe; rerun the aero stage (snakemake -j2 results/aero/wingbody.parquet)"
            )
        wholes, shares = list(BODY_SHARE), list(BODY_SHARE.values())
        axes, values = _grid(self.wingbody, WINGBODY_AXES, wholes + shares)
        downwash, lift = wholes.index("downwash_tail_deg"), wholes.index("CL")
        axes[1], total_values, body_values = continue_incidence(
            axes[0], axes[1], values[: len(wholes)], values[len(wholes) :], follows={downwash: lift}
        )
        # in the order of WINGBODY_COLUMNS (the body's downwash only feeds the rule)
        continued = dict(zip(wholes + shares, [*total_values, *body_values]))
        return axes, np.stack([continued[c] for c in WINGBODY_COLUMNS])

    def interpolants(self, method: str = "linear") -> dict[str, GridFunction]:
        """GridFunctions of every coefficient: ``wb_CL(α, i_w, δa, θ_b)``, ``tail_CL(α_t, δe)``, ...

        ``wb_all`` and ``tail_all`` return all of a component's coefficients at once, in the
        order of :data:`WINGBODY_COLUMNS` / :data:`TAIL_COLUMNS` (grids of :meth:`grid`).
        """
        out = {}
        for prefix, columns in (("wb", WINGBODY_COLUMNS), ("tail", TAIL_COLUMNS)):
            axes, values = self.grid(prefix)
            for column, v in zip(columns, values):
                out[f"{prefix}_{column}"] = GridFunction(axes, v, method)
            # all coefficients of a component in one call (trailing axis in the order above)
            out[f"{prefix}_all"] = GridFunction(axes, np.moveaxis(values, 0, -1), method)
        return out


#: Extra nodes beyond each end of an axis, in steps of that end's spacing, for the B-spline
#: lookups: the table is continued linearly there, so the spline is (nearly) the linear
#: continuation of :class:`GridFunction` out to 113 steps without clamping. The offsets grow
#: by 1.5 per node: faster growth (2 or 4) leaves the spline fit (measured with CasADi's) so

#: the output of each table whose α-derivative the EOM need (downwash gradient, tail lift slope)
SLOPE_COLUMNS = {"wb": "downwash_tail_deg", "tail": "CL"}


def casadi_interpolants(
    database: AeroDatabase,
    method: str = "bspline",
    fixed: Mapping[str, float] | None = None,
    components: tuple[str, ...] = ("wb", "tail"),
) -> dict[str, Any]:
    """CasADi Functions of the tables for direct collocation (exact derivatives).

    ``wb(α, i_w, δa, θ_b) ->`` the outputs of :data:`WINGBODY_COLUMNS` (C_L, C_D, C_M_nose, ε_deg,
    then the centre body's C_L, C_D, C_M_nose) and ``tail(α_t, δe) -> [C_L, C_D, C_M_c4]``
    (degrees, as the tables; the grids of :meth:`AeroDatabase.grid`); ``components`` picks which
    of the two to build. ``method`` is CasADi's "bspline" (smooth, for IPOPT) or "linear".
    The "bspline" lookups come with ``wb_slope`` (dε/dα) and ``tail_slope`` (dC_L,t/dα_t), per
    degree, the exact α-derivatives of those splines (:func:`spline_derivative_first_axis`).
    Beyond the grid the value is continued linearly with the slope at the boundary, as
    :class:`GridFunction` does (Chapter 3: attached coefficients extend linearly; the blend
    weights them out in separated flow): exactly for "linear"; for "bspline" by fitting the
    spline to the table padded with linearly continued nodes (:func:`pad_linearly`, 113 steps
    beyond each end), so the spline needs no clamping or slope terms inside that reach; the
    spline interpolates the padded table (:func:`tensor_spline_coefficients`).

    ``fixed`` maps axis names (e.g. ``{"flaperon_deg": 0.0}``) to values that an optimisation
    holds constant; the table is sliced there first (the values must be grid nodes) and the
    Function ignores those inputs. A d-dimensional cubic B-spline costs 4^d basis products per
    evaluation, and its Hessian far more, so a conventional aircraft's 1-D wing-body slice is
    much cheaper to optimise over than the full 4-D table.
    """
    import casadi as ca

    fixed = dict(fixed or {})
    unknown = set(fixed) - set(WINGBODY_AXES) - set(TAIL_AXES)
    if unknown:
        raise ValueError(f"fixed: unknown table axes {sorted(unknown)}")
    out: dict[str, Any] = {}
    for name, axes_names, columns in (("wb", WINGBODY_AXES, WINGBODY_COLUMNS), ("tail", TAIL_AXES, TAIL_COLUMNS)):
        if name not in components:
            continue
        grid_axes, values = database.grid(name)  # (outputs, n1, ..., nd)
        axes = [np.asarray(a, dtype=float) for a in grid_axes]
        free = []
        index: list[Any] = [slice(None)]
        for k, axis_name in enumerate(axes_names):
            if axis_name in fixed:
                hits = np.flatnonzero(np.isclose(axes[k], fixed[axis_name], atol=1e-9))
                if hits.size != 1:
                    raise ValueError(
                        f"fixed {axis_name}={fixed[axis_name]} is not a node of the {name} grid {axes[k].tolist()}"
                    )
                index.append(int(hits[0]))
            else:
                index.append(slice(None))
                free.append(k)
        values = values[tuple(index)]
        sub_axes = [axes[k] for k in free]
        if method == "bspline":
            sub_axes, values = pad_linearly(sub_axes, values)
            knots, coefficients = tensor_spline_coefficients(sub_axes, values)
            x = ca.MX.sym("x", len(axes))
            # beyond the padding the lookup is held constant (a B-spline outside its knots is not defined)
            xs = ca.fmin(
                ca.fmax(ca.vertcat(*[x[k] for k in free]), ca.DM([a[0] for a in sub_axes])),
                ca.DM([a[-1] for a in sub_axes]),
            )
            z = ca.MX.sym("z", len(sub_axes))
            spline = ca.bspline(
                z, ca.DM(coefficients.ravel(order="F")), knots, [SPLINE_DEGREE] * len(sub_axes), values.shape[0], {}
            )
            # never_inline: an SX-expanded NLP calls the spline (and its derivative splines) as
            # one node, as it would CasADi's interpolant; a BSpline node has no SX form
            lookup = ca.Function(f"{name}_bspline", [z], [spline], {"never_inline": True})
            out[name] = ca.Function(name, [x], [lookup(xs)])
            if free and free[0] == 0:
                # the α-derivative of the one output the EOM differentiate (dε/dα, dC_L,t/dα_t),
                # exactly, instead of two more lookups of every output at α ± 0.5°
                column = columns.index(SLOPE_COLUMNS[name])
                knots_d, slope_coefficients = spline_derivative_first_axis(knots, coefficients[column : column + 1])
                slope = ca.Function(
                    f"{name}_slope_bspline",
                    [z],
                    [
                        ca.bspline(
                            z,
                            ca.DM(slope_coefficients.ravel(order="F")),
                            knots_d,
                            [SPLINE_DEGREE - 1] + [SPLINE_DEGREE] * (len(sub_axes) - 1),
                            1,
                            {},
                        )
                    ],
                    {"never_inline": True},
                )
                # zero beyond the padding, where the lookup is held constant
                inside = ca.logic_and(ca.ge(x[0], sub_axes[0][0]), ca.le(x[0], sub_axes[0][-1]))
                out[f"{name}_slope"] = ca.Function(f"{name}_slope", [x], [inside * slope(xs)])
            continue
        # CasADi wants the output index fastest, then the grid axes in Fortran order.
        raw = ca.interpolant(f"{name}_raw", method, [list(a) for a in sub_axes], values.ravel(order="F"))
        z = ca.MX.sym("z", len(sub_axes))
        slope = ca.Function(f"{name}_slope", [z], [ca.jacobian(raw(z), z)])
        x = ca.MX.sym("x", len(axes))
        xs = ca.vertcat(*[x[k] for k in free])
        lo = ca.DM([a[0] for a in sub_axes])
        hi = ca.DM([a[-1] for a in sub_axes])
        inside = ca.fmin(ca.fmax(xs, lo), hi)
        value = raw(inside) + ca.mtimes(slope(inside), xs - inside)
        out[name] = ca.Function(name, [x], [value])
    return out


class NumpyLookup:
    """Value and α-slope of the :class:`GridFunction` lookups (``AeroDatabase.interpolants``).

    One stacked query at α, α + 0.5° and α − 0.5°: the value, and the central difference over 1°
    of the output the EOM differentiate (per degree).
    """

    def __init__(self, f: Mapping[str, GridFunction]):
        self._wb, self._tail = f["wb_all"], f["tail_all"]

    @staticmethod
    def _query(f: GridFunction, alpha_deg: Any, rest: tuple[Any, ...], column: int) -> tuple[tuple[Any, ...], Any]:
        v = f(np.stack([alpha_deg, alpha_deg + 0.5, alpha_deg - 0.5]), *rest)
        return tuple(v[0, ..., k] for k in range(v.shape[-1])), v[1, ..., column] - v[2, ..., column]

    def wingbody(self, alpha_deg: Any, incidence_deg: Any, flaperon_deg: Any, boom_deg: Any):
        """The outputs of :data:`WINGBODY_COLUMNS` and dε/dα (per degree) at (α, i_w, δa, θ_b)."""
        return self._query(self._wb, alpha_deg, (incidence_deg, flaperon_deg, boom_deg), _DOWNWASH)

    def tail(self, alpha_tail_deg: Any, elevator_deg: Any):
        """The outputs of :data:`TAIL_COLUMNS` and dC_L,t/dα_t (per radian) at (α_t, δe)."""
        columns, slope = self._query(self._tail, alpha_tail_deg, (elevator_deg,), _TAIL_LIFT)
        return columns, slope / np.radians(1.0)


class CasadiLookup:
    """Value and α-slope of the :func:`casadi_interpolants` lookups.

    The slope is the spline's exact α-derivative where the interpolants carry it (``<name>_slope``,
    the B-splines), else the central difference over ±0.5° as :class:`NumpyLookup` takes it.
    """

    def __init__(self, interpolants: Mapping[str, Any]):
        self.f = interpolants

    def _query(self, name: str, point: Any, column: int) -> tuple[tuple[Any, ...], Any]:
        import casadi as ca

        value = self.f[name](point)
        if f"{name}_slope" in self.f:
            slope = self.f[f"{name}_slope"](point)
        else:
            shift = ca.DM([0.5] + [0.0] * (point.shape[0] - 1))
            slope = self.f[name](point + shift)[column] - self.f[name](point - shift)[column]
        return _Columns(value), slope

    def wingbody(self, alpha_deg: Any, incidence_deg: Any, flaperon_deg: Any, boom_deg: Any):
        """The wing-body's outputs and dε/dα (per degree) at (α, i_w, δa, θ_b)."""
        import casadi as ca

        return self._query("wb", ca.vertcat(alpha_deg, incidence_deg, flaperon_deg, boom_deg), _DOWNWASH)

    def tail(self, alpha_tail_deg: Any, elevator_deg: Any):
        """The tail's outputs and dC_L,t/dα_t (per radian) at (α_t, δe)."""
        import casadi as ca

        columns, slope = self._query("tail", ca.vertcat(alpha_tail_deg, elevator_deg), _TAIL_LIFT)
        return columns, slope * (180.0 / np.pi)


class _Columns:
    """The outputs of a CasADi lookup, each element taken when first read (and only then)."""

    def __init__(self, value: Any):
        self._value = value
        self._taken: dict[int, Any] = {}

    def __getitem__(self, k: int) -> Any:
        if k not in self._taken:
            self._taken[k] = self._value[k]
        return self._taken[k]


_DOWNWASH = WINGBODY_COLUMNS.index(SLOPE_COLUMNS["wb"])
_TAIL_LIFT = TAIL_COLUMNS.index(SLOPE_COLUMNS["tail"])
