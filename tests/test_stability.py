"""Linear longitudinal stability ((2.17); qualitative results of Ch. 2 §6).

On the synthetic thin-airfoil database of ``conftest.synthetic_database`` (no NeuralFoil). The
references are independent of the plant's algebra: a numerical Jacobian of the nonlinear EOM
(:func:`perchpipe.flight.dynamics.body_rhs`), closed-form phugoid approximations and constructed
matrices with known eigenvalues.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest

from perchpipe.aero.tables import grid_values
from perchpipe.aircraft import loads as aircraft_loads
from perchpipe.flight import dynamics, stability, trim
from perchpipe.stages import stability as stability_stage
from perchpipe.stages.trim import schedules as trim_schedules
from perchpipe.tools.io import read_parquet, write_parquet

BOOM = np.radians(-15.0)
FLAP = np.radians(5.0)
G = 9.80665


@pytest.fixture(scope="module")
def smooth_model(synthetic_database):
    """Cubic-spline lookup: the loads are smooth, so finite differences of any step agree."""
    database, aircraft = synthetic_database
    return aircraft_loads.AircraftModel.build(aircraft, database, method="cubic")


def trim_row(model, alpha_deg, flap=FLAP, boom=BOOM, incidence=0.0):
    frame = trim.trim_points(model, np.radians([alpha_deg]), flap, incidence, boom, boom)
    row = frame.iloc[0].to_dict()
    assert row["status"] == trim.TRIMMED, row
    return row


def analyse_point(model, row):
    A, B = stability.plant(model, row)
    recs = stability.modes(A, V=row["V_mps"])
    return A, B, recs


def jacobian_plant(model, row, rel=1e-5):
    """Central-difference Jacobian of body_rhs in [u, w, q, θ], transformed to [V, α, q, θ].

    y = T(x) with V = √(u² + w²), α = atan(w/u); at an equilibrium ẋ = 0, so ẏ ≈ T J Δx = T J T⁻¹ Δy.
    """
    c = stability.controls_of(row)
    V, a = row["V_mps"], np.radians(row["alpha_deg"])
    x0 = dynamics.body_state(V, a, 0.0, a + np.radians(row["gamma_deg"]))
    assert np.max(np.abs(dynamics.body_rhs(model, x0, c)[:3])) < 1e-7  # an equilibrium
    steps = np.array([rel * V, rel * V, rel * V, rel])
    J = np.zeros((4, 4))
    for j in range(4):
        e = np.zeros(6)
        e[j] = steps[j]
        J[:, j] = (dynamics.body_rhs(model, x0 + e, c)[:4] - dynamics.body_rhs(model, x0 - e, c)[:4]) / (2 * steps[j])
    u, w = x0[0], x0[1]
    T = np.array([[u / V, w / V, 0, 0], [-w / V**2, u / V**2, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    return T @ J @ np.linalg.inv(T)


def matched_error(la, lb):
    """Largest |λa − λb|/|λb| over the nearest-neighbour pairing of two spectra."""
    lb = list(lb)
    worst = 0.0
    for x in la:
        k = int(np.argmin([abs(x - y) for y in lb]))
        worst = max(worst, abs(x - lb[k]) / abs(lb[k]))
        lb.pop(k)
    return worst


def family(recs, name):
    return stability.equivalent_second_order(recs, name)


# ---------------------------------------------------------------------------- plant vs EOM


@pytest.mark.parametrize("method", ["linear", "cubic"])
@pytest.mark.parametrize("alpha_deg", [-2.0, 3.0, 8.0])
def test_plant_matches_numerical_jacobian_of_the_eom(model, smooth_model, method, alpha_deg):
    """(2.17) against the linearised nonlinear EOM: every entry within 2 % of its row's largest
    entry (or 1e-3), every eigenvalue within 2 % of its magnitude.

    The residual difference is what (2.17) leaves out: X_q and X_α̇ (the tail's drag changes
    with q and α̇), so the largest errors sit in row 1; it moves the phugoid's real part by a few
    per cent of itself, far below 2 % of |λ|. Measured: entries within 0.7 % of the row scale,
    eigenvalues within 0.22 %.
    """
    m = smooth_model if method == "cubic" else model
    row = trim_row(m, alpha_deg)
    A, B = stability.plant(m, row)
    Aj = jacobian_plant(m, row)
    scale = np.abs(Aj).max(axis=1, keepdims=True)
    err = np.abs(A - Aj)
    assert np.all((err <= 0.02 * scale) | (err <= 1e-3)), f"\nplant\n{A}\njacobian\n{Aj}\nerr/scale\n{err / scale}"
    assert matched_error(np.linalg.eigvals(A), np.linalg.eigvals(Aj)) < 0.02


def test_plant_structure_and_control_column(model):
    row = trim_row(model, 3.0)
    A, B = stability.plant(model, row)
    assert A[0, 2] == 0.0 and A[0, 3] == pytest.approx(-G)  # stability axes; level flight: −g cos γ0
    np.testing.assert_array_equal(A[3], [0.0, 0.0, 1.0, 0.0])
    assert B[3] == 0.0 and B[2] < 0.0  # trailing-edge-down ruddervator pitches nose down
    d = stability.stability_derivatives(model, row)
    for key in ("CL_u", "CD_u", "Cm_u"):  # the database is frozen at one Reynolds number
        assert abs(d[key]) < 1e-9, key
    assert abs(d["Cm"]) < 1e-6  # a trim point
    assert d["Cm_alpha"] < 0 and d["Cm_q"] < 0 and d["Cm_alphadot"] < 0 and d["Cm_de"] < 0
    # B against a finite difference of the EOM in δe (in [V, α, q, θ])
    c = stability.controls_of(row)
    h = np.radians(0.25)
    a = np.radians(row["alpha_deg"])
    x0 = dynamics.body_state(row["V_mps"], a, 0.0, a)
    up, dn = (dynamics.body_rhs(model, x0, c.with_(elevator_rad=c.elevator_rad + s * h)) for s in (1, -1))
    V = row["V_mps"]
    Bj = np.array(
        [
            (x0[0] * (up[0] - dn[0]) + x0[1] * (up[1] - dn[1])) / V,
            (x0[0] * (up[1] - dn[1]) - x0[1] * (up[0] - dn[0])) / V**2,
            up[2] - dn[2],
            0.0,
        ]
    ) / (2 * h)
    np.testing.assert_allclose(B[1:3], Bj[1:3], rtol=0.02)
    # X_δ: (2.17) leaves out X_α̇ (tail drag with α̇, and δe makes α̇), measured 18 % of this small
    # entry; held to 2 % of row 1's scale as in the Jacobian test
    assert abs(B[0] - Bj[0]) <= 0.02 * np.abs(A[0]).max()


def test_rotary_derivatives_agree_with_datcom(model):
    """The finite-difference C_mq and C_mα̇ against the Datcom tail-volume forms recorded beside them
    (with the database's own dε/dα for C_mα̇): within 15 %."""
    d = stability.stability_derivatives(model, trim_row(model, 3.0))
    assert d["Cm_q"] == pytest.approx(d["Cm_q_datcom"], rel=0.15)
    cmad_db = d["Cm_alphadot_datcom"] / d["deps_dalpha_datcom"] * d["deps_dalpha_db"]
    assert d["Cm_alphadot"] == pytest.approx(cmad_db, rel=0.15)
    x_t = model.aircraft.tail.hinge_x_m + model.aircraft.tail.boom_length_m * np.cos(BOOM)
    assert d["tail_arm_m"] == pytest.approx(x_t - float(model.mass(BOOM).x_cg_m), rel=1e-12)


# ---------------------------------------------------------------------------- modes


def test_modes_on_constructed_matrices():
    """Block-diagonal matrices with known roots: labels, ω_n, ζ, period and half/double times."""

    def block(lam):
        return np.array([[lam.real, -lam.imag], [lam.imag, lam.real]])

    sp, ph = complex(-3.0, 4.0), complex(-0.02, 0.5)
    A = np.zeros((4, 4))
    A[:2, :2], A[2:, 2:] = block(ph), block(sp)
    recs = {(r["mode"], np.sign(r["imag_radps"])): r for r in stability.modes(A)}
    r = recs[("short_period", 1.0)]
    assert r["wn_radps"] == pytest.approx(5.0) and r["zeta"] == pytest.approx(0.6)
    assert r["period_s"] == pytest.approx(2 * np.pi / 4.0) and r["t_half_s"] == pytest.approx(np.log(2) / 3.0)
    assert np.isnan(r["t_double_s"])
    assert recs[("phugoid", 1.0)]["period_s"] == pytest.approx(2 * np.pi / 0.5)
    assert recs[("phugoid", -1.0)]["imag_radps"] == pytest.approx(-0.5)
    # four real roots, one unstable: real_1 (fastest) … real_4
    recs = stability.modes(np.diag([-8.0, -2.0, 0.3, -0.05]))
    assert [r["mode"] for r in recs] == ["real_1", "real_2", "real_3", "real_4"]
    assert [r["family"] for r in recs] == ["short_period"] * 2 + ["phugoid"] * 2
    unstable = recs[2]
    assert unstable["t_double_s"] == pytest.approx(np.log(2) / 0.3) and np.isnan(unstable["t_half_s"])
    assert unstable["zeta"] == pytest.approx(-1.0)
    wn, zeta = stability.equivalent_second_order(recs, "short_period")
    assert wn == pytest.approx(4.0) and zeta == pytest.approx(10.0 / 8.0)


def test_lone_pair_is_named_by_its_eigenvector(model):
    """One pair + two real roots: the pair is the phugoid if speed dominates its eigenvector."""
    V = 12.0
    # phugoid-like pair in (Δu, Δθ), two real roots in (Δα, q)
    A = np.zeros((4, 4))
    A[np.ix_([0, 3], [0, 3])] = [[-0.05, -G], [0.07, 0.0]]
    A[np.ix_([1, 2], [1, 2])] = [[-6.0, 1.0], [0.0, -3.0]]
    recs = stability.modes(A, V=V)
    assert {r["mode"] for r in recs} == {"phugoid", "real_fast", "real_slow"}
    assert {r["family"] for r in recs if r["mode"].startswith("real")} == {"short_period"}


# ---------------------------------------------------------------------------- textbook checks


def move_static_margin(model, margin):
    """Model with the body c.g. moved so the aircraft's c.g. is ``margin`` c̄ ahead of the neutral point."""
    ac = model.aircraft
    x_np = aircraft_loads.neutral_point(model, aircraft_loads.Controls(boom_rad=BOOM))
    x_cg = float(model.mass(BOOM).x_cg_m)
    m_body = ac.mass_kg - ac.mass.tail_mass_kg - ac.mass.boom_mass_kg
    shift = (x_np - margin * model.mac - x_cg) * ac.mass_kg / m_body
    return dataclasses.replace(model, body_cg_x_m=model.body_cg_x_m + shift)


def test_phugoid_matches_the_quasi_static_approximation(model):
    """Phugoid at a cruise point (α = 3°) against the classical reduced-order approximation.

    With the short period quasi-static (α̇ = q̇ = 0 in the α and q equations; M_u = 0):
    ω_p² = −g Z_u M_α / ((V + Z_q) M_α − Z_α M_q), which tends to Lanchester's ω_p = √2 g/V when
    the static stiffness M_α dominates the pitch-damping coupling Z_α M_q/V. Band: 3 %.
    """
    row = trim_row(model, 3.0)
    d = stability.stability_derivatives(model, row)
    D = stability.dimensional_derivatives(model, row, d)
    A, _, recs = analyse_point(model, row)
    wn, _ = family(recs, "phugoid")
    V = row["V_mps"]
    approx = np.sqrt(-G * D["Z_u"] * D["M_alpha"] / ((V + D["Z_q"]) * D["M_alpha"] - D["Z_alpha"] * D["M_q"]))
    assert wn == pytest.approx(approx, rel=0.03)


def test_phugoid_period_approaches_lanchester_with_static_margin(model):
    """Lanchester's T = √2 π V/g. At the default 5 % static margin this stand-in's phugoid period is
    1.55 T (the pitch-damping coupling of the long tail arm, see the test above); the ratio falls
    monotonically toward 1 as the c.g. moves forward: 1.25 at 15 %, 1.13 at 30 % (band: 15 %)."""
    ratios = []
    for margin in (0.05, 0.15, 0.30):
        m = move_static_margin(model, margin)
        row = trim_row(m, 3.0)
        _, _, recs = analyse_point(m, row)
        wn, zeta = family(recs, "phugoid")
        assert zeta < 1.0
        ratios.append((2 * np.pi / wn) / (np.sqrt(2) * np.pi * row["V_mps"] / G))
    assert ratios[0] > ratios[1] > ratios[2] > 0.95, ratios
    assert ratios[2] == pytest.approx(1.0, rel=0.15), ratios


def test_short_period_frequency_grows_with_static_margin(model):
    wns = []
    for margin in (0.05, 0.15, 0.25):
        m = move_static_margin(model, margin)
        _, _, recs = analyse_point(m, trim_row(m, 3.0))
        wns.append(family(recs, "short_period")[0])
    assert wns[0] < wns[1] < wns[2], wns
    # ω_sp² ≈ Z_α M_q/V − M_α: the static part (−M_α) grows linearly with the margin
    assert wns[2] ** 2 - wns[1] ** 2 == pytest.approx(wns[1] ** 2 - wns[0] ** 2, rel=0.3)


# ---------------------------------------------------------------------------- dissertation §2.6


def test_two_complex_pairs_near_cruise(model):
    for alpha in (2.0, 3.0, 4.0):
        _, _, recs = analyse_point(model, trim_row(model, alpha))
        oscillatory = [r for r in recs if r["imag_radps"] > 0]
        assert sorted(r["mode"] for r in oscillatory) == ["phugoid", "short_period"], (alpha, recs)
        assert all(r["real_per_s"] < 0 for r in recs)


def test_short_period_loses_damping_at_high_alpha(model):
    """Fig. 2.10: the short period loses damping at high α (ζ and the distance from the axis)."""
    low = analyse_point(model, trim_row(model, 2.0))[2]
    high = analyse_point(model, trim_row(model, 10.0))[2]
    z_low, z_high = family(low, "short_period")[1], family(high, "short_period")[1]
    assert z_high < z_low, (z_low, z_high)
    margin = [-max(r["real_per_s"] for r in recs if r["family"] == "short_period") for recs in (low, high)]
    assert margin[1] < margin[0], margin


def test_perch_initiation_short_period_damping_falls(model):
    """Ch. 2 §6: "during the perch initiation the short-period damping falls, because the tail
    moment arm shrinks": with the boom swung down (θ_b −15° → 45°, down positive) and the tail kept
    level, the arm x_tail − x_cg shrinks and ζ falls."""
    cfg = {
        "perch_initiation": {
            "alpha_deg": [0.0, 5.0],
            "incidence_deg": [0.0, -5.0],
            "boom_deg": [-15.0, 45.0],
            "tail_incidence_deg": [-15.0, 45.0],
        }
    }
    frame = trim.maneuvers(model, trim_schedules(cfg), 11)
    assert (frame.status == trim.TRIMMED).all()
    zetas, arms = [], []
    for row in frame.to_dict("records"):
        _, _, recs = analyse_point(model, row)
        zetas.append(family(recs, "short_period")[1])
        arms.append(stability.stability_derivatives(model, row)["tail_arm_m"])
    assert arms[-1] < arms[0]
    assert zetas[-1] < zetas[0]


# ---------------------------------------------------------------------------- the stage


def test_run_writes_every_trim_point(model, synthetic_database, tmp_path):
    """rule stability's entry: one plant row per trim point, four eigenvalue rows per point;
    untrimmable points are kept with their status and NaN values."""
    database, _ = synthetic_database
    from test_aerotable import ARES

    paths = {k: str(tmp_path / f"{k}.parquet") for k in ("wingbody", "tail", "sweep", "maneuvers")}
    write_parquet(database.wingbody, paths["wingbody"], artifact="aero/wingbody", config_slice={})
    write_parquet(database.tail, paths["tail"], artifact="aero/tail", config_slice={})
    sweep = trim.sweep(model, grid_values({"start": -2.0, "stop": 10.0, "step": 3.0}), [0.0, 5.0])
    sweep.loc[0, "status"] = trim.ELEVATOR_LIMIT  # as if the ruddervator had saturated
    cfg = {"pitch_up": {"alpha_deg": [0.0, 5.0], "boom_deg": [-15.0, -15.0]}}
    mv = trim.maneuvers(model, trim_schedules(cfg), 5)
    extra = {"body_cg_x_m": model.body_cg_x_m}
    write_parquet(sweep, paths["sweep"], artifact="trim/sweep", config_slice={}, extra=extra)
    write_parquet(mv, paths["maneuvers"], artifact="trim/maneuvers", config_slice={}, extra=extra)
    outputs = {"eigenvalues": str(tmp_path / "eig.parquet"), "plants": str(tmp_path / "plants.parquet")}
    stability_stage.run(
        cfg={"fd_step_deg": 0.01, "fd_speed_step": 0.01},
        aircraft=ARES,
        wingbody=paths["wingbody"],
        tail=paths["tail"],
        sweep=paths["sweep"],
        maneuvers=paths["maneuvers"],
        outputs=outputs,
    )
    eig, meta = read_parquet(outputs["eigenvalues"])
    plants, _ = read_parquet(outputs["plants"])
    n = len(sweep) + len(mv)
    assert len(plants) == n and len(eig) == 4 * n
    assert meta["config"]["stability"]["fd_step_deg"] == 0.01 and meta["extra"]["state"] == list(stability.STATE)
    assert set(plants.source) == {"sweep", "maneuver"} and list(plants.maneuver.dropna().unique()) == ["pitch_up"]
    for col in [f"a{i}{j}" for i in range(1, 5) for j in range(1, 5)] + ["b1", "b2", "b3", "b4", "Cm_q", "Cm_q_datcom"]:
        assert col in plants, col
    bad = plants[plants.status != trim.TRIMMED]
    assert len(bad) == 1 and bad[["a11", "a33", "Cm_alpha", "sp_zeta"]].isna().all(axis=None)
    bad_eig = eig[eig.point == bad.point.iloc[0]]
    assert len(bad_eig) == 4 and bad_eig.real_per_s.isna().all() and (bad_eig.status == trim.ELEVATOR_LIMIT).all()
    good = eig[eig.status == trim.TRIMMED]
    assert good[["real_per_s", "wn_radps"]].notna().all(axis=None) and good["mode"].notna().all()
    # the plant stored in the artifact is the one plant() builds
    row = plants[plants.status == trim.TRIMMED].iloc[2]
    A, B = stability.plant(model, row.to_dict())
    stored = row[[f"a{i}{j}" for i in range(1, 5) for j in range(1, 5)]].to_numpy(dtype=float).reshape(4, 4)
    np.testing.assert_allclose(stored, A, rtol=1e-12)
    # a trim artifact from a different c.g. placement is refused, naming the cause
    write_parquet(mv, paths["maneuvers"], artifact="trim/maneuvers", config_slice={}, extra={"body_cg_x_m": 0.0})
    with pytest.raises(ValueError, match="body c.g."):
        stability_stage.run(
            cfg={"fd_step_deg": 0.01, "fd_speed_step": 0.01},
            aircraft=ARES,
            wingbody=paths["wingbody"],
            tail=paths["tail"],
            sweep=paths["sweep"],
            maneuvers=paths["maneuvers"],
            outputs=outputs,
        )
    assert isinstance(eig, pd.DataFrame)
