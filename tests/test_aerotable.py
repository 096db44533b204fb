"""Aero database: sharding, gathering, lookup, flaperon effect and neutral point (spec §2.2)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from perchpipe.aero import database, splines
from perchpipe.aero import tables as aero_tables
from perchpipe.aero.polars import PolarTable
from perchpipe.aircraft import airframe as aircraft
from perchpipe.stages import aero as stage
from perchpipe.tools.io import read_parquet, write_parquet

ARES = yaml.safe_load((Path(__file__).resolve().parents[1] / "config" / "aircraft" / "ares_c.yaml").read_text())
A0 = 0.9 * 2 * np.pi
TAU = 1 - (np.arccos(1 - 2 * 0.75) - np.sin(np.arccos(1 - 2 * 0.75))) / np.pi  # Glauert, hinge at 75 %

CFG = {
    "m": 41,
    "rho_kgpm3": 1.225,
    "reference_speed_mps": 10.0,
    "viscosity_pas": 1.81e-5,
    "section_alpha_deg": {"start": -25.0, "stop": 30.0, "step": 0.25},
    "tolerance_rad": 1e-8,
    "max_iterations": 100,
    "wingbody": {
        "alpha_deg": {"start": -5.0, "stop": 15.0, "step": 5.0},
        "incidence_deg": {"start": -15.0, "stop": 0.0, "step": 5.0},
        "flaperon_deg": {"start": -10.0, "stop": 10.0, "step": 5.0},
        "boom_deg": {"start": -15.0, "stop": 45.0, "step": 20.0},
    },
    "tail": {
        "alpha_deg": {"start": -20.0, "stop": 20.0, "step": 5.0},
        "elevator_deg": {"start": -20.0, "stop": 20.0, "step": 10.0},
    },
}


def thin_airfoil_polar(name: str, alpha0l_deg: float, tau: float = TAU) -> PolarTable:
    """Linear thin-airfoil section with a flap of effectiveness τ, saturating at |c_l| = 1.4."""
    a, f, r = np.meshgrid(np.arange(-25.0, 30.01, 0.5), np.arange(-20.0, 20.01, 5.0), [1.0e5, 4.0e5], indexing="ij")
    cl_lin = A0 * np.radians(a - alpha0l_deg + tau * f)
    cl = 1.4 * np.tanh(cl_lin / 1.4)
    frame = pd.DataFrame(
        {
            "alpha_deg": a.ravel(),
            "flap_deg": f.ravel(),
            "Re": r.ravel(),
            "cl": cl.ravel(),
            "cd": (0.01 + 0.01 * cl**2).ravel(),
            "cm": (-0.02 - 0.004 * f).ravel(),
        }
    )
    return PolarTable.from_frame(frame, name)


@pytest.fixture(scope="module")
def polar_files(tmp_path_factory):
    root = tmp_path_factory.mktemp("polars")
    paths = {}
    for name, a0l in (("center_body", -1.0), ("wing_root", -3.0), ("wing_tip", -2.5), ("tail", 0.0)):
        paths[name] = str(root / f"{name}.parquet")
        write_parquet(thin_airfoil_polar(name, a0l).to_frame(), paths[name], artifact="polars", config_slice={})
    return paths


def geometry_slice(component):
    return {"wing": ARES["wing"], "tail": ARES["tail"]} if component == "wingbody" else {"tail": ARES["tail"]}


def polars_for(component, paths):
    keys = ("center_body", "wing_root", "wing_tip") if component == "wingbody" else ("tail",)
    return {k: paths[k] for k in keys}


def build_table(component, shards, paths, out_dir):
    files = []
    for k in range(1, shards + 1):
        out = out_dir / f"{component}_{k}-of-{shards}.parquet"
        stage.run_shard(
            component=component,
            scatteritem=f"{k}-of-{shards}",
            cfg=CFG,
            geometry=geometry_slice(component),
            polars=polars_for(component, paths),
            output=str(out),
        )
        files.append(str(out))
    final = out_dir / f"{component}.parquet"
    return stage.gather(
        component=component, inputs=files, cfg=CFG, geometry=geometry_slice(component), output=str(final)
    )


@pytest.fixture(scope="module")
def tables(polar_files, tmp_path_factory):
    out = tmp_path_factory.mktemp("aero")
    return {c: build_table(c, 3, polar_files, out) for c in database.COMPONENTS}, out


@pytest.mark.parametrize("component", database.COMPONENTS)
def test_sharded_tables_equal_single_process_for_any_shard_count(component, polar_files, tables, tmp_path):
    """Exactly: every row's numbers are independent of how the grid is split (issue 16), so the
    gathered file has the same bytes for any shard count and a new count reruns nothing after it."""
    sharded = tables[0][component]
    gathered = (tables[1] / f"{component}.parquet").read_bytes()
    for shards in (1, 2, 5):
        (tmp_path / str(shards)).mkdir()
        other = build_table(component, shards, polar_files, tmp_path / str(shards))
        pd.testing.assert_frame_equal(sharded, other, check_exact=True)
        assert (tmp_path / str(shards) / f"{component}.parquet").read_bytes() == gathered, shards
    assert sharded["converged"].all()


def test_killed_shard_leaves_no_partial_file_and_rerun_completes(polar_files, tmp_path, monkeypatch):
    import pyarrow.parquet as pq

    out = tmp_path / "tail_1-of-2.parquet"
    real = pq.write_table

    def dying_write(table, where, *args, **kwargs):
        real(table.slice(0, 3), where, *args, **kwargs)  # something reached the disk...
        raise KeyboardInterrupt("killed mid-write")  # ...then the job dies

    monkeypatch.setattr(pq, "write_table", dying_write)
    with pytest.raises(KeyboardInterrupt):
        stage.run_shard(
            component="tail",
            scatteritem="1-of-2",
            cfg=CFG,
            geometry=geometry_slice("tail"),
            polars=polars_for("tail", polar_files),
            output=str(out),
        )
    assert list(tmp_path.iterdir()) == []
    monkeypatch.setattr(pq, "write_table", real)
    frame = stage.run_shard(
        component="tail",
        scatteritem="1-of-2",
        cfg=CFG,
        geometry=geometry_slice("tail"),
        polars=polars_for("tail", polar_files),
        output=str(out),
    )
    assert len(read_parquet(out)[0]) == len(frame) > 0


def test_gather_rejects_missing_shard(tables):
    _, out = tables
    with pytest.raises(ValueError, match="complete grid"):
        stage.gather(
            component="tail",
            inputs=[str(out / "tail_1-of-3.parquet"), str(out / "tail_3-of-3.parquet")],
            cfg=CFG,
            geometry=geometry_slice("tail"),
            output=str(out / "broken.parquet"),
        )
    assert not (out / "broken.parquet").exists()


def test_scatteritem_parsing():
    assert stage.parse_scatteritem("2-of-4") == (1, 4)
    with pytest.raises(ValueError, match="K-of-N"):
        stage.parse_scatteritem("two")
    slices = [stage.shard_slice(10, i, 3) for i in range(3)]
    assert sum(s.stop - s.start for s in slices) == 10 and slices[0].start == 0 and slices[-1].stop == 10


def test_lookup_reproduces_grid_and_interpolates(tables, polar_files):
    wb, tl = tables[0]["wingbody"], tables[0]["tail"]
    db = database.AeroDatabase(wb, tl, {})
    for method in ("linear", "cubic"):
        f = db.interpolants(method)
        np.testing.assert_allclose(
            f["wb_CL"](wb.alpha_deg, wb.incidence_deg, wb.flaperon_deg, wb.boom_deg), wb.CL, atol=1e-12
        )
        np.testing.assert_allclose(f["tail_CM_c4"](tl.alpha_tail_deg, tl.elevator_deg), tl.CM_c4, atol=1e-12)
    # Between grid points: against a direct solve at α = 2.5°, i_w = -2.5°, δa = 2.5°.
    geometry = geometry_slice("wingbody")
    s = aero_tables.setup(
        "wingbody",
        aircraft.wing_from_mapping(geometry["wing"]),
        aircraft.tail_from_mapping(geometry["tail"]),
        {k: PolarTable.from_frame(read_parquet(p)[0], k) for k, p in polars_for("wingbody", polar_files).items()},
        {**CFG, "wingbody": {**CFG["wingbody"], "flaperon_deg": {"start": 2.5, "stop": 2.5, "step": 1.0}}},
    )
    twist = np.radians(-2.5) * aircraft.incidence_stations(s.wing, s.system.y)
    direct = s.system.solve_sections(np.radians(2.5), s.tables, 0, extra_twist_rad=twist)

    # Linear interpolation error bound h²|f''|/8 per axis, |f''|h² from the table's second differences.
    def bound(column):
        g = wb.set_index(list(database.WINGBODY_AXES))[column]

        def d2(axis, centres, at):
            out = []
            for c in centres:
                pts = []
                for step in (-5.0, 0.0, 5.0):
                    key = list(at)
                    key[axis] = c + step
                    pts.append(g[tuple(key)])
                out.append(abs(pts[0] - 2 * pts[1] + pts[2]))
            return max(out)

        # second differences over the cells around the point (α 0..5, i_w -5..0, δa 0..5)
        total = (
            d2(0, (0.0, 5.0), (0.0, -5.0, 5.0, 5.0))
            + d2(1, (-10.0, -5.0), (0.0, -5.0, 5.0, 5.0))
            + d2(2, (0.0, 5.0), (0.0, -5.0, 5.0, 5.0))
        )
        return 1.5 * total / 8

    linear, cubic = db.interpolants("linear"), db.interpolants("cubic")
    for column, value in (("CL", direct.CL), ("CM_nose", direct.CM)):
        err_linear = abs(linear[f"wb_{column}"](2.5, -2.5, 2.5, 5.0) - value)
        err_cubic = abs(cubic[f"wb_{column}"](2.5, -2.5, 2.5, 5.0) - value)
        assert err_linear <= bound(column)
        assert err_cubic < 0.25 * err_linear


def test_lookup_extends_linearly_beyond_the_table(tables):
    db = database.AeroDatabase(tables[0]["wingbody"], tables[0]["tail"], {})
    for method in ("linear", "cubic"):
        cl = db.interpolants(method)["wb_CL"]
        edge = cl(15.0, 0.0, 0.0, 15.0)
        slope = (edge - cl(15.0 - 1e-3, 0.0, 0.0, 15.0)) / 1e-3
        for beyond in (16.0, 20.0, 30.0):
            assert cl(beyond, 0.0, 0.0, 15.0) == pytest.approx(edge + slope * (beyond - 15.0), rel=1e-3)


def test_flaperon_effect_matches_thin_airfoil_flap_theory(tables):
    """ΔC_L/δa against C_Lα τ (S_flapped/S), the area-weighted thin-airfoil estimate."""
    wb = tables[0]["wingbody"]
    sel = wb[(wb.incidence_deg == 0.0) & (wb.boom_deg == -15.0) & (wb.alpha_deg == 0.0)].set_index("flaperon_deg")
    dcl = (sel.CL[10.0] - sel.CL[-10.0]) / np.radians(20.0)
    a = wb[(wb.incidence_deg == 0.0) & (wb.boom_deg == -15.0) & (wb.flaperon_deg == 0.0)].set_index("alpha_deg")
    cla = (a.CL[5.0] - a.CL[-5.0]) / np.radians(10.0)
    wing = aircraft.wing_from_mapping(ARES["wing"])
    planform = aircraft.wing_planform(wing)
    y = np.linspace(-1, 1, 200001)
    flapped = np.trapezoid(aircraft.wing_chord(wing, y) * aircraft.flaperon_stations(wing, y), y)
    estimate = cla * TAU * flapped / planform.area
    assert dcl > 0.0
    assert 0.7 < dcl / estimate < 1.3


def test_neutral_point_agrees_with_tail_volume_estimate(tables):
    """x_np from the database against the tail-volume formula (Etkin & Reid eq. 2.4.5).

    Independent of the database: the wing-body a.c. (the straight quarter-chord line), the
    tail arm, the tail volume and the far-field downwash gradient dε/dα = 2a/(πA). Taken from
    the tables: the local lift slopes a (wing-body) and a_t (tail at its operating angle).
    """
    db = database.AeroDatabase(tables[0]["wingbody"], tables[0]["tail"], {})
    f = db.interpolants("linear")
    wing, tail = aircraft.wing_from_mapping(ARES["wing"]), aircraft.tail_from_mapping(ARES["tail"])
    wp, tp = aircraft.wing_planform(wing), aircraft.tail_planform(tail)
    S, mac, St = wp.area, wp.mean_aerodynamic_chord, tail.area_m2
    boom, theta_t = -15.0, -15.0
    xt, _ = aircraft.tail_position(tail, np.radians(boom))
    alpha = np.array([1.0, 3.0])
    eps = f["wb_downwash_tail_deg"](alpha, 0.0, 0.0, boom)
    at = alpha + theta_t - eps
    k = tail.efficiency * St / S
    CL = f["wb_CL"](alpha, 0.0, 0.0, boom) + k * f["tail_CL"](at, 0.0)
    CM = f["wb_CM_nose"](alpha, 0.0, 0.0, boom) + k * (
        f["tail_CM_c4"](at, 0.0) * tp.mean_aerodynamic_chord / mac - f["tail_CL"](at, 0.0) * float(xt) / mac
    )
    x_np = -np.diff(CM)[0] / np.diff(CL)[0] * mac
    a_w = np.diff(f["wb_CL"](alpha, 0.0, 0.0, boom))[0] / np.radians(np.diff(alpha)[0])
    at_mid = at.mean()
    a_t = (f["tail_CL"](at_mid + 1.0, 0.0) - f["tail_CL"](at_mid - 1.0, 0.0)) / np.radians(2.0)
    deps = 2 * a_w / (np.pi * wp.aspect_ratio)
    ratio = k * a_t / a_w * (1 - deps)
    x_ac = wing.quarter_chord_x_m  # straight quarter-chord line
    estimate = (x_ac + ratio * float(xt)) / (1 + ratio)
    assert x_np == pytest.approx(estimate, abs=0.06 * mac)
    assert x_ac < x_np < float(xt)


def test_chunked_solve_equals_single_batch(polar_files, tables, monkeypatch, tmp_path):
    monkeypatch.setattr(aero_tables, "CHUNK_CASES", 7)
    chunked = build_table("wingbody", 1, polar_files, tmp_path)
    pd.testing.assert_frame_equal(chunked, tables[0]["wingbody"])


def test_casadi_interpolants_match_the_numpy_lookup(tables):
    db = database.AeroDatabase(tables[0]["wingbody"], tables[0]["tail"], {})
    ca_f = database.casadi_interpolants(db, "linear")
    np_f = db.interpolants("linear")
    for point in ((2.5, -2.5, 2.5, 5.0), (0.0, -10.0, 5.0, 25.0), (20.0, 0.0, 0.0, -15.0), (-8.0, -15.0, -10.0, 45.0)):
        got = np.array(ca_f["wb"](point)).ravel()
        np.testing.assert_allclose(got, np_f["wb_all"](*point), rtol=1e-10, atol=1e-12)
    for point in ((3.3, 4.0), (25.0, -20.0)):
        np.testing.assert_allclose(
            np.array(ca_f["tail"](point)).ravel(), np_f["tail_all"](*point), rtol=1e-10, atol=1e-12
        )
    wb = tables[0]["wingbody"]
    row = wb.iloc[37]
    smooth = database.casadi_interpolants(db, "bspline", {"flaperon_deg": row.flaperon_deg})["wb"]
    grid_point = [row.alpha_deg, row.incidence_deg, row.flaperon_deg, row.boom_deg]
    # the padded B-spline still interpolates the grid, at every node of the slice
    at_nodes = wb[wb.flaperon_deg == row.flaperon_deg]
    got = np.array(
        [float(smooth([r.alpha_deg, r.incidence_deg, r.flaperon_deg, r.boom_deg])[0]) for r in at_nodes.itertuples()]
    )
    np.testing.assert_allclose(got, at_nodes.CL, atol=1e-8)
    assert float(smooth(grid_point)[0]) == pytest.approx(row.CL, abs=1e-9)
    # and beyond the grid it continues linearly, like the numpy lookup
    far = [wb.alpha_deg.max() + 30.0, row.incidence_deg, row.flaperon_deg, row.boom_deg]
    assert float(smooth(far)[0]) == pytest.approx(float(np_f["wb_all"](*far)[0]), rel=1e-3, abs=1e-3)


def test_separable_spline_fit_equals_casadis_kronecker_fit():
    """The tensor-product coefficients, fitted axis by axis, give the same spline as CasADi's
    ``interpolant('bspline')`` (which solves the whole Kronecker system), in and beyond the grid."""
    import casadi as ca

    rng = np.random.default_rng(3)
    axes = [np.linspace(-5.0, 15.0, 9), np.array([-15.0, -10.0, -6.0, -2.5, 0.0]), np.linspace(-15.0, 45.0, 6)]
    values = rng.normal(size=(2, 9, 5, 6))
    padded_axes, padded = splines.pad_linearly(axes, values)
    knots, coefficients = splines.tensor_spline_coefficients(padded_axes, padded)
    x = ca.MX.sym("x", 3)
    ours = ca.Function("ours", [x], [ca.bspline(x, ca.DM(coefficients.ravel(order="F")), knots, [3, 3, 3], 2, {})])
    theirs = ca.interpolant("theirs", "bspline", [list(a) for a in padded_axes], padded.ravel(order="F"))
    points = np.stack([rng.uniform(-30.0, 40.0, 300), rng.uniform(-40.0, 25.0, 300), rng.uniform(-60.0, 90.0, 300)])
    # (1e-8: the round-off of either fit far out on the padding, where the values reach ~100)
    np.testing.assert_allclose(np.array(ours(points)), np.array(theirs(points)), rtol=1e-9, atol=1e-8)
    # and it interpolates the table at its own nodes
    nodes = np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")])
    np.testing.assert_allclose(np.array(ours(nodes)), values.reshape(2, -1), atol=1e-9)


def test_spline_slopes_are_the_exact_alpha_derivatives(tables):
    """``wb_slope`` and ``tail_slope`` are ∂ε/∂α and ∂C_L,t/∂α_t of the B-spline lookups: equal
    to a central difference of those lookups (h = 1e-4°, truncation ~1e-9), and, in 1-D, to
    SciPy's ``BSpline.derivative`` of the same spline."""
    from scipy.interpolate import BSpline

    db = database.AeroDatabase(tables[0]["wingbody"], tables[0]["tail"], {})
    f = database.casadi_interpolants(db, "bspline", {"flaperon_deg": 0.0})
    rng = np.random.default_rng(5)
    h = 1e-4
    for _ in range(20):
        p = np.array([rng.uniform(-30.0, 60.0), rng.uniform(-20.0, 5.0), 0.0, rng.uniform(-20.0, 50.0)])
        central = (float(f["wb"](p + [h, 0, 0, 0])[3]) - float(f["wb"](p - [h, 0, 0, 0])[3])) / (2 * h)
        assert float(f["wb_slope"](p)) == pytest.approx(central, rel=1e-6, abs=1e-8)
        q = np.array([rng.uniform(-60.0, 60.0), rng.uniform(-20.0, 20.0)])
        central = (float(f["tail"](q + [h, 0])[0]) - float(f["tail"](q - [h, 0])[0])) / (2 * h)
        assert float(f["tail_slope"](q)) == pytest.approx(central, rel=1e-6, abs=1e-8)
    # beyond the padding the lookup is held constant, so its slope is zero
    assert float(f["wb_slope"](np.array([1e4, -5.0, 0.0, 5.0]))) == 0.0
    x = np.linspace(0.0, 4.0, 9)
    knots, c = splines.tensor_spline_coefficients([x], np.sin(x)[None, :])
    knots_d, d = splines.spline_derivative_first_axis(knots, c)
    ref = BSpline(np.array(knots[0]), c[0], 3).derivative()
    np.testing.assert_allclose(knots_d[0], ref.t, atol=1e-15)
    np.testing.assert_allclose(d[0], ref.c[: d.shape[1]], rtol=1e-12, atol=1e-12)


def test_continue_incidence_reads_the_wings_at_their_local_angle():
    """Beyond the incidence axis the body's share is held and the wings' share is theirs at
    α + Δi (their local angle): on a table whose wings' share is g(α + i_w) (g piecewise
    linear on the α nodes, linear beyond them) and whose body share depends on α only, the
    continued grid is that function exactly at every new node and, through GridFunction's
    linear continuation, at any incidence beyond the new nodes too (Table 3.1's ±90°)."""
    alpha = np.linspace(-5.0, 15.0, 9)
    inc = np.array([-15.0, -10.0, -5.0, -2.5, 0.0])
    rng = np.random.default_rng(11)
    knots_g = rng.normal(size=alpha.size)

    def g(x):  # linear inside, continued with the end intervals' slopes
        return database._linear_along_first_axis(alpha, knots_g[None, :, None], np.atleast_1d(x))[0, :, 0]

    def body_of(a):
        return database._linear_along_first_axis(
            alpha, (0.3 * np.cos(np.radians(alpha)))[None, :, None], np.atleast_1d(a)
        )[0, :, 0]

    A, I = np.meshgrid(alpha, inc, indexing="ij")
    body = body_of(A.ravel()).reshape(A.shape)[None]
    totals = body + g((A + I).ravel()).reshape(A.shape)[None]
    axis, cont_totals, cont_body = database.continue_incidence(alpha, inc, totals, body, step_deg=5.0)
    assert axis[0] <= inc[0] - (alpha[-1] - alpha[0]) and axis[-1] >= inc[-1] + (alpha[-1] - alpha[0])
    inside = np.isin(axis, inc)
    np.testing.assert_array_equal(cont_totals[:, :, inside], totals)  # unchanged within the axis
    np.testing.assert_array_equal(cont_body[:, :, inside], body)
    A2, I2 = np.meshgrid(alpha, axis, indexing="ij")
    np.testing.assert_allclose(cont_body[0], np.broadcast_to(body[0, :, :1], A2.shape), atol=1e-15)
    np.testing.assert_allclose(cont_totals[0], body[0, :, :1] + g((A2 + I2).ravel()).reshape(A2.shape), atol=1e-12)
    f = database.GridFunction([alpha, axis], cont_totals[0], "linear")
    far_a, far_i = np.array([-3.0, 7.5, 14.0, 40.0, 2.0]), np.array([80.0, -85.0, 120.0, 95.0, -90.0])
    np.testing.assert_allclose(f(far_a, far_i), body_of(far_a) + g(far_a + far_i), atol=1e-12)
    # an output that ``follows`` the lift (the downwash): whatever its own α-dependence (here
    # a wake-geometry term w(α) that rotating the wings does not change), the wings' part of
    # it keeps its ratio to the wings' lift over the axis, k(α) = Δε_w/ΔC_L,w
    wake = 2.0 + np.sin(np.radians(4 * A))
    k = 0.5 + 0.02 * A
    eps_wings = wake + k * g((A + I).ravel()).reshape(A.shape)
    two = np.stack([totals[0], eps_wings + 0.1 * body[0]])
    two_body = np.stack([body[0], 0.1 * body[0]])
    _, cont, held = database.continue_incidence(alpha, inc, two, two_body, step_deg=5.0, follows={1: 0})
    wings = cont - held
    np.testing.assert_allclose(wings[1], wake[:, :1] + k[:, :1] * wings[0], atol=1e-12)
    np.testing.assert_allclose(cont[0], cont_totals[0], atol=1e-15)  # the lift itself is unchanged


def test_body_share_of_the_lifting_line_table(tables):
    """The centre body's share of the table: a part of the lift, not all of it, and nearly
    independent of the wing incidence: only the wings' upwash on it changes it, by about a
    quarter of what the wings' own share changes (which continue_incidence leaves out beyond
    the axis). Measured on the synthetic database: a body fraction of 0.14–0.50
    of the lift; over the 15° axis ΔC_L,body = 0.08–0.12 where the wings' share changes by
    0.32–0.47."""
    wb = tables[0]["wingbody"]
    wb = wb[(wb.flaperon_deg == 0.0) & (wb.boom_deg == wb.boom_deg.min())]
    fraction = (wb.CL_body / wb.CL)[wb.CL.abs() > 0.2]
    assert fraction.between(0.1, 0.6).all()
    by_alpha = wb.groupby("alpha_deg")
    body_change = by_alpha.CL_body.agg(lambda x: x.max() - x.min())
    wing_change = by_alpha.apply(lambda g: (g.CL - g.CL_body).max() - (g.CL - g.CL_body).min(), include_groups=False)
    assert (body_change < 0.35 * wing_change).all()
    assert (wing_change > 0.25).all()


def test_lookups_agree_beyond_the_incidence_axis(tables):
    """numpy (linear), CasADi linear and the padded CasADi B-spline read the same continued
    table at Table 3.1's incidences (±90°) and boom angles beyond the axis."""
    db = database.AeroDatabase(tables[0]["wingbody"], tables[0]["tail"], {})
    np_f = db.interpolants("linear")
    ca_lin = database.casadi_interpolants(db, "linear")["wb"]
    smooth = database.casadi_interpolants(db, "bspline", {"flaperon_deg": 0.0})["wb"]
    axes, _ = db.grid("wb")
    for point in ((2.5, 90.0, 0.0, 5.0), (0.0, -90.0, 0.0, 25.0), (12.0, 40.0, 0.0, 85.0), (-4.0, -60.0, 0.0, -15.0)):
        expected = np_f["wb_all"](*point)
        np.testing.assert_allclose(np.array(ca_lin(point)).ravel(), expected, rtol=1e-10, atol=1e-12)
    # on α and boom nodes, far beyond the axis, the spline is the same linear continuation
    # (between α nodes it differs from the linear lookup by its curvature, 3 % at i_w = 90°;
    # the kinks at the axis ends ring out to ~1e-6 relative there)
    for point in ((5.0, 90.0, 0.0, 5.0), (0.0, -90.0, 0.0, 25.0), (10.0, 60.0, 0.0, 45.0), (-5.0, -60.0, 0.0, -15.0)):
        np.testing.assert_allclose(np.array(smooth(point)).ravel(), np_f["wb_all"](*point), rtol=1e-5, atol=1e-6)
    # at a new incidence node the body's share is the edge's
    at_edge = np_f["wb_all"](5.0, float(np.max(tables[0]["wingbody"].incidence_deg)), 0.0, 5.0)
    beyond = np_f["wb_all"](5.0, float(axes[1][-1]), 0.0, 5.0)
    np.testing.assert_allclose(beyond[4:], at_edge[4:], atol=1e-14)
    assert abs(beyond[0] - beyond[4]) > abs(at_edge[0] - at_edge[4])  # the wings' lift grows with their angle
