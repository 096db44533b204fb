"""Modified-Weissinger lifting line against independent references (Ch. 1, (1.13)–(1.41))."""

from __future__ import annotations

import numpy as np
import pytest
from vortex_lattice import solve_lattice

from perchpipe.aero import geometry, liftingline, vortex

ALPHA = np.radians(3.0)


def lattice_lift_slope(wing: geometry.Planform, n: int = 800) -> tuple[float, float]:
    ref = solve_lattice(wing.semispan, wing.x_qc, wing.c, ALPHA, n=n)
    return ref.CL / np.sin(ALPHA), ref.e


@pytest.mark.parametrize("aspect_ratio", [4.0, 6.0, 8.0, 10.0, 15.0, 20.0])
def test_elliptic_lift_slope_matches_vortex_lattice(aspect_ratio):
    wing = geometry.elliptic(2.0, aspect_ratio)
    result = liftingline.solve(wing, ALPHA)
    cla_ref, _ = lattice_lift_slope(wing)
    assert result.CL / ALPHA == pytest.approx(cla_ref, rel=5e-3)
    assert result.e == pytest.approx(1.0, abs=2e-3)
    assert result.e <= 1.0


def _resolved_m(aspect_ratio: float) -> int:
    """Series length that keeps the resolution below the warning threshold."""
    return max(101, int(4 * aspect_ratio) + 1)


def test_elliptic_approaches_prandtl_as_aspect_ratio_grows():
    ratios = []
    for aspect_ratio in (4.0, 10.0, 20.0, 50.0, 100.0):
        m = _resolved_m(aspect_ratio)
        cla = liftingline.solve(geometry.elliptic(2.0, aspect_ratio), ALPHA, m=m, M=m).CL / ALPHA
        ratios.append(cla / (2 * np.pi * aspect_ratio / (aspect_ratio + 2)))
    gaps = 1.0 - np.array(ratios)
    assert np.all(gaps > 0.0)  # Weissinger < Prandtl at finite AR
    assert np.all(np.diff(gaps) < 0.0)  # and the gap closes monotonically
    assert gaps[-1] < 2e-3


def test_coarse_series_warns():
    with pytest.warns(liftingline.ResolutionWarning, match="increase m and M"):
        liftingline.build(geometry.elliptic(2.0, 50.0), m=51, M=51)


def test_elliptic_matches_spec_reference_values():
    """Ch. 1, the straight wing of the study: C_Lα = 5.05/rad, G(root) = 0.03392, ε ≈ 0.00857 for AR 10 at 3°."""
    result = liftingline.solve(geometry.elliptic(2.0, 10.0), ALPHA)
    root = np.argmin(np.abs(result.y))
    assert result.CL / ALPHA == pytest.approx(5.047, abs=1e-3)
    assert result.gamma[root] / 1.0 == pytest.approx(0.03392, rel=1e-3)  # y0 = 1 m, so Γ/U = G
    assert result.downwash_rad[root] == pytest.approx(0.00857, rel=2e-3)


@pytest.mark.parametrize("aspect_ratio", [6.0, 10.0])
@pytest.mark.parametrize("sweep_deg", [0.0, 30.0, -30.0])
def test_rectangular_and_swept_match_vortex_lattice(aspect_ratio, sweep_deg):
    wing = geometry.rectangular(2.0, aspect_ratio, sweep_deg)
    result = liftingline.solve(wing, ALPHA)
    cla_ref, e_ref = lattice_lift_slope(wing)
    assert result.CL / ALPHA == pytest.approx(cla_ref, rel=5e-3)
    assert result.e <= 1.0
    assert result.e == pytest.approx(e_ref, abs=5e-3)  # Trefftz-plane induced drag


def test_tapered_swept_matches_vortex_lattice():
    span, aspect_ratio, taper = 2.0, 8.0, 0.5
    root_chord = 2 * span**2 / aspect_ratio / (span * (1 + taper))
    wing = geometry.trapezoidal(span, root_chord, taper, 45.0)
    assert wing.aspect_ratio == pytest.approx(aspect_ratio, rel=1e-10)
    cla_ref, _ = lattice_lift_slope(wing)
    assert liftingline.solve(wing, ALPHA).CL / ALPHA == pytest.approx(cla_ref, rel=5e-3)


def test_weber_brebner_swept_wing_experiment():
    """Weber & Brebner (ARC R&M 2882): 45° swept, AR 5, untapered: C_L = 0.238 at 4.2°."""
    wing = geometry.rectangular(2.0, 5.0, 45.0)
    assert liftingline.solve(wing, np.radians(4.2)).CL == pytest.approx(0.238, rel=0.03)


def test_series_convergence():
    wing = geometry.elliptic(2.0, 10.0)
    with pytest.warns(liftingline.ResolutionWarning):
        cl = {21: liftingline.solve(wing, ALPHA, m=21, M=21).CL}
    cl.update({m: liftingline.solve(wing, ALPHA, m=m, M=m).CL for m in (51, 101, 201)})
    errors = [abs(cl[m] - cl[201]) for m in (21, 51, 101)]
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] / cl[201] < 1e-4
    swept = geometry.rectangular(2.0, 6.0, 30.0)
    cl_swept = {m: liftingline.solve(swept, ALPHA, m=m, M=m).CL for m in (101, 201)}
    assert cl_swept[101] == pytest.approx(cl_swept[201], rel=1e-3)


def test_multhopp_closed_form_equals_series():
    """(1.24): the closed form equals (1/(m+1)) Σ_k k sin kφ_n sin kφ_ν / sin φ_ν."""
    m = 15
    phi = np.arange(1, m + 1) * np.pi / (m + 1)
    k = np.arange(1, m + 1)
    series = np.einsum("k,kn,kv->vn", k, np.sin(np.outer(k, phi)), np.sin(np.outer(k, phi))) / (m + 1)
    series /= np.sin(phi)[:, None]
    np.testing.assert_allclose(vortex.multhopp_downwash_matrix(m), series, atol=1e-12)


def test_batch_equals_individual_solves():
    wing = geometry.rectangular(2.0, 6.0, 30.0)
    system = liftingline.build(wing)
    alphas = np.radians([-4.0, 0.0, 3.0, 9.0])
    batch = system.solve(alphas)
    for i, a in enumerate(alphas):
        single = liftingline.solve(wing, a)
        assert batch.CL[i] == pytest.approx(single.CL, rel=1e-12, abs=1e-15)
        np.testing.assert_allclose(batch.gamma[i], single.gamma, atol=1e-15)


def test_lift_is_linear_and_zero_at_zero_alpha():
    result = liftingline.solve(geometry.elliptic(2.0, 8.0), np.radians([0.0, 2.0, 4.0]))
    assert abs(result.CL[0]) < 1e-14
    np.testing.assert_allclose(result.gamma[2], 2 * result.gamma[1], rtol=1e-12)
    # Lift is ρUΓ cos ε: linear up to the O(ε²) rotation of eq. 30.
    assert result.CL[2] == pytest.approx(2 * result.CL[1], rel=1e-3)
    assert result.CL[2] < 2 * result.CL[1]


# --- real-airfoil correction (1.27) -------------------------------


def _linear_section_wing(a0, alpha0l):
    base = geometry.elliptic(2.0, 8.0)
    return geometry.Planform(
        semispan=base.semispan,
        quarter_chord_x=base.quarter_chord_x,
        chord=base.chord,
        lift_slope=lambda y: np.full_like(y, a0),
        alpha_zero_lift=alpha0l,
    )


def test_real_airfoil_correction_equals_equivalent_ideal_rhs():
    a0 = 0.9 * 2 * np.pi
    alpha0l = lambda y: np.radians(-2.0) * (1.0 - 0.5 * np.abs(y))  # noqa: E731  varies along span
    real = liftingline.solve(_linear_section_wing(a0, alpha0l), ALPHA)
    ideal_system = liftingline.build(geometry.elliptic(2.0, 8.0))
    rhs = (a0 / (2 * np.pi)) * (ALPHA - alpha0l(ideal_system.y))
    G = ideal_system.circulation(rhs[:, None])[:, 0]
    np.testing.assert_allclose(real.gamma, G * ideal_system.planform.semispan, rtol=1e-12)
    assert real.CL > liftingline.solve(geometry.elliptic(2.0, 8.0), ALPHA).CL  # α0L < 0 adds lift


def test_real_airfoil_correction_two_dimensional_limit():
    """At very high aspect ratio the wing lift tends to the section's a0 (α − α0L)."""
    a0, alpha0l = 0.85 * 2 * np.pi, np.radians(-2.5)
    aspect_ratio = 100.0
    base = geometry.elliptic(2.0, aspect_ratio)
    wing = geometry.Planform(
        base.semispan,
        base.quarter_chord_x,
        base.chord,
        lift_slope=lambda y: np.full_like(y, a0),
        alpha_zero_lift=lambda y: np.full_like(y, alpha0l),
    )
    m = _resolved_m(aspect_ratio)
    CL = liftingline.solve(wing, ALPHA, m=m, M=m).CL
    prandtl = a0 * (ALPHA - alpha0l) / (1 + a0 / (np.pi * aspect_ratio))
    assert CL == pytest.approx(prandtl, rel=5e-3)
    assert CL < a0 * (ALPHA - alpha0l)


# --- gull wing, (1.40)–(1.41) --------------------------------------------------


@pytest.mark.parametrize("family", ["constant_span", "constant_arc_length"])
def test_gull_cg_independent_of_curvature(family):
    x_cg = [geometry.gull(a, family).x_cg for a in (0.0, 0.05, 0.1, 0.2, 0.3)]
    np.testing.assert_allclose(x_cg, x_cg[0], rtol=1e-9)
    assert x_cg[0] == pytest.approx(0.1199, abs=1e-4)  # Ch. 1, (1.39)
    twisted = geometry.gull(0.2, family, twist_max_deg=5.0)
    assert twisted.x_cg == pytest.approx(x_cg[0], rel=1e-9)


def test_gull_constant_arc_length_semispan():
    """Ch. 1, (1.41): b′ = 1.763 m at a = 0.1 and 1.436 m at a = 0.2; the arc length stays 1 m."""
    assert geometry.gull(0.1, "constant_arc_length").span == pytest.approx(1.763, abs=1e-3)
    assert geometry.gull(0.2, "constant_arc_length").span == pytest.approx(1.436, abs=1e-3)
    wing = geometry.gull(0.2, "constant_arc_length")
    y = np.linspace(0.0, wing.semispan, 200001)
    arc = np.trapezoid(np.sqrt(1 + wing.slope(y) ** 2), y)
    assert arc == pytest.approx(1.0, rel=1e-6)


def test_table_1_1_straight_wing_row():
    """Table 1.1, a = 0: L = 0.0645 N, D = 5.436e-4 N, L/D = 118.6 (ρ 1.225, U 1 m/s, b 2 m)."""
    result = liftingline.solve(geometry.gull(0.0), ALPHA, rho_kgpm3=1.225, speed_mps=1.0)
    assert result.lift_N == pytest.approx(0.0645, rel=1e-2)
    assert result.drag_N == pytest.approx(5.436e-4, rel=1e-2)
    assert result.lift_N / result.drag_N == pytest.approx(118.6, rel=5e-3)


def test_gull_curvature_matches_vortex_lattice():
    """The curved quarter-chord kernel against the lattice on the same curved line."""
    for a in (0.1, 0.2):
        wing = geometry.gull(a)
        cla_ref, _ = lattice_lift_slope(wing, n=1200)
        assert liftingline.solve(wing, ALPHA).CL / ALPHA == pytest.approx(cla_ref, rel=5e-3)


def test_gull_twist_moves_cp_forward_without_moving_cg():
    plain = liftingline.solve(geometry.gull(0.2), ALPHA)
    twisted = liftingline.solve(geometry.gull(0.2, twist_max_deg=5.0), ALPHA)
    assert twisted.x_cp < plain.x_cp - 0.01
    assert twisted.x_cg == pytest.approx(plain.x_cg, rel=1e-12)


def test_moment_consistent_with_centre_of_pressure():
    result = liftingline.solve(geometry.gull(0.1), ALPHA)
    assert result.CM == pytest.approx(-result.CL * result.x_cp / result.mac, rel=1e-12)


# --- geometry validation -------------------------------------------------------


def test_planform_rejects_bad_geometry():
    with pytest.raises(geometry.PlanformError, match="semispan"):
        geometry.Planform(0.0, lambda y: 0 * y, lambda y: 0 * y + 1)
    with pytest.raises(geometry.PlanformError, match="chord must be positive"):
        geometry.Planform(1.0, lambda y: 0 * y, lambda y: 0.5 - np.abs(y))
    with pytest.raises(geometry.PlanformError, match="not finite"):
        geometry.Planform(1.0, lambda y: np.full_like(y, np.nan), lambda y: 0 * y + 1)
    with pytest.raises(geometry.PlanformError, match="taper"):
        geometry.trapezoidal(2.0, 0.3, -0.5, 0.0)
    with pytest.raises(geometry.PlanformError, match="family"):
        geometry.gull(0.1, "bent")


def test_planform_geometry_integrals():
    wing = geometry.elliptic(2.0, 10.0)
    c0 = 8.0 / (np.pi * 10.0)
    assert wing.area == pytest.approx(np.pi * c0 / 2, rel=1e-12)
    assert wing.mean_aerodynamic_chord == pytest.approx(8 * c0 / (3 * np.pi), rel=1e-10)
    tapered = geometry.trapezoidal(2.0, 0.4, 0.5, 10.0)
    assert tapered.area == pytest.approx(2.0 * 0.4 * 0.75, rel=1e-12)
    assert tapered.mean_aerodynamic_chord == pytest.approx((2 / 3) * 0.4 * (1 + 0.5 + 0.25) / 1.5, rel=1e-10)


# --- tabulated (nonlinear) sections ----------------------------------------------


def _tables(system, cl_of_alpha, cd=0.01, cm=-0.05, variants=1):
    alpha = np.radians(np.arange(-30.0, 30.01, 0.25))
    cl = np.broadcast_to(cl_of_alpha(alpha), (variants, system.m, alpha.size)).copy()
    full = lambda v: np.full((variants, system.m, alpha.size), v)  # noqa: E731
    return liftingline.SectionTables(alpha, cl, full(cd), full(cm))


def test_linear_polar_equals_ideal_solution_with_equivalent_rhs():
    a0, alpha0l = 0.9 * 2 * np.pi, np.radians(-2.0)
    wing = geometry.rectangular(2.0, 6.0, 20.0)
    system = liftingline.build(wing)
    alphas = np.radians([-4.0, 0.0, 5.0, 10.0])
    res = system.solve_sections(alphas, _tables(system, lambda a: a0 * (a - alpha0l)))
    assert res.converged.all() and res.iterations.max() <= 3
    rhs = (a0 / (2 * np.pi)) * (alphas[None, :] - alpha0l)
    ideal = system.circulation(np.broadcast_to(rhs, (system.m, alphas.size)).copy())
    np.testing.assert_allclose(res.gamma, ideal.T * wing.semispan, rtol=1e-10, atol=1e-14)
    linear = geometry.Planform(
        wing.semispan,
        wing.quarter_chord_x,
        wing.chord,
        quarter_chord_slope=wing.quarter_chord_slope,
        lift_slope=lambda y: np.full_like(y, a0),
        alpha_zero_lift=lambda y: np.full_like(y, alpha0l),
    )
    ref = liftingline.solve(linear, alphas)
    # Profile drag 0.01 and c_m = -0.05 rotate into C_L by -c_d sin ε only.
    np.testing.assert_allclose(res.CL, ref.CL, rtol=2e-3)
    np.testing.assert_allclose(
        res.CD - res.CDi,
        0.01 * np.cos(res.downwash_rad) @ (system.span_weights_m * system.chord_m) / system.S,
        rtol=1e-10,
    )
    assert np.allclose(
        res.CM - ref.CM, -0.05 * (system.span_weights_m * system.chord_m**2).sum() / (system.S * system.mac), rtol=1e-2
    )


def test_stalling_polar_converges_to_a_fixed_point_and_reports_failure():
    system = liftingline.build(geometry.rectangular(2.0, 6.0))
    stall = lambda a: 1.3 * np.tanh(0.9 * 2 * np.pi * a / 1.3) - 2.0 * np.clip(a - np.radians(14), 0, None)  # noqa: E731
    tables = _tables(system, stall)
    alphas = np.radians(np.linspace(-4.0, 22.0, 14))
    res = system.solve_sections(alphas, tables, tol_rad=1e-9)
    assert res.converged.all()
    # Fixed point: the circulation solves eq. 27 linearised at the returned α_eff.
    cl, slope = tables.lift_and_slope(res.alpha_eff_rad, np.zeros(alphas.size, dtype=int))
    slope = np.maximum(slope, 0.5)
    geo = alphas[:, None] + system.twist_rad[None, :]
    rhs = (slope * (geo - res.alpha_eff_rad) + cl) / (2 * np.pi)
    np.testing.assert_allclose(system.matrix @ (res.gamma / system.planform.semispan).T, rhs.T, atol=1e-8)
    assert np.all(np.diff(res.CL[:8]) > 0) and res.CL.max() < 1.3  # lift saturates with the section
    rough = system.solve_sections(alphas, tables, max_iter=1)
    assert not rough.converged[alphas > 0.0].any()


def test_section_tables_validate_input():
    alpha = np.radians([0.0, 1.0, 3.0])
    with pytest.raises(ValueError, match="uniform"):
        liftingline.SectionTables(alpha, np.zeros((1, 3, 3)), np.zeros((1, 3, 3)), np.zeros((1, 3, 3)))
    system = liftingline.build(geometry.elliptic(2.0, 8.0), m=31, M=31)
    tables = _tables(liftingline.build(geometry.elliptic(2.0, 8.0)), lambda a: 2 * np.pi * a)
    with pytest.raises(ValueError, match="stations"):
        system.solve_sections(0.05, tables)


@pytest.mark.parametrize("eta_b", [0.3, 0.5, 0.8])
def test_station_shares_add_up_and_match_the_elliptic_closed_form(eta_b):
    """The share of the lift the stations |y| < η_b s carry (what the wing-body table's centre
    body share is, aerotable.compute_wingbody): complementary shares add up to the whole, and
    for the elliptic wing (elliptic loading) the share is the closed form
    (2/π)(η √(1 − η²) + arcsin η), to within half a station's quadrature weight (the mask
    cuts the φ quadrature between stations; measured 0.002–0.003 against 0.005)."""
    wing = geometry.elliptic(2.0, 8.0)
    system = liftingline.build(wing, m=201, M=201)
    result = system.solve(ALPHA)
    cl, cd = result.cl[None, :], result.cd[None, :]
    inner = np.abs(system.y) < eta_b * wing.semispan
    CL_in, CD_in, CM_in = system.integrate(cl, cd, stations=inner)
    CL_out, CD_out, CM_out = system.integrate(cl, cd, stations=~inner)
    assert CL_in + CL_out == pytest.approx(result.CL, rel=1e-12)
    assert CD_in + CD_out == pytest.approx(result.CD, rel=1e-12)
    assert CM_in + CM_out == pytest.approx(result.CM, rel=1e-12, abs=1e-15)
    closed_form = 2.0 / np.pi * (eta_b * np.sqrt(1.0 - eta_b**2) + np.arcsin(eta_b))
    weights = system.span_weights_m * system.chord_m * cl[0]
    one_station = float(np.max(weights)) / float(np.sum(weights))
    assert abs(float(CL_in[0]) / result.CL - closed_form) < 0.5 * one_station
    assert one_station < 0.02
