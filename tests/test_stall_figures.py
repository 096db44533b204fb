"""Figs 3.5-3.7 (issue 18.4): the curves of perchpipe.flight.stall_curves against closed forms and
first-order-lag theory, and the stage perchpipe.stages.stall_figures on the synthetic database.

Everything runs on the session's thin-airfoil database (``model`` and ``synthetic_database`` in
tests/conftest.py): α −5..15°, tail α −20..20°, continued linearly beyond.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from perchpipe.aero import stall
from perchpipe.aircraft.loads import AircraftModel, Separation, loads
from perchpipe.flight import stall_curves as sc
from perchpipe.tools.io import read_parquet, write_parquet

ATAN = stall.StallModel(p0_form="atan")
SMOOTH = stall.StallModel(p0_form="smooth")
K_P = 1.0 / np.sqrt(2.0)  # per degree, docs/methods/ch3-perching.md (3.14)


def _atan_p0(a_deg: np.ndarray) -> np.ndarray:
    """(3.14) written out: 1 below 4°, 0 beyond 37°, 0.5 − 0.3326 atan(k_p(|α| − 16)) between, >= 0."""
    a = np.abs(a_deg)
    mid = np.clip(0.5 - 0.3326 * np.arctan(K_P * (a - 16.0)), 0.0, 1.0)
    return np.where(a < 4.0, 1.0, np.where(a > 37.0, 0.0, mid))


def test_p0_curves_are_3_14_at_the_marks() -> None:
    marks = np.array([0.0, 4.0, 16.0, 37.0, 60.0])
    frame = sc.mixing_curves(marks, SMOOTH)
    assert set(frame["p0_form"]) == set(sc.P0_FORMS)
    atan = frame[frame["p0_form"] == "atan"]["p0"].to_numpy()
    # the spec's numbers for k_p = 1/√2: p0(4°) = 0.983, p0(16°) = 0.5, p0(37°) = 0.000
    np.testing.assert_allclose(atan, [1.0, 0.983, 0.5, 0.0, 0.0], atol=5e-4)
    np.testing.assert_allclose(atan, _atan_p0(marks), atol=5e-6)  # the model's k_p is 0.7071, 1/√2 to 4 digits
    # the logistic: same centre and slope at the centre as (3.14): 1/(1 + exp(4·0.3326 k_p (|α| − 16)))
    smooth = frame[frame["p0_form"] == "smooth"]["p0"].to_numpy()
    np.testing.assert_allclose(smooth, 1.0 / (1.0 + np.exp(4 * 0.3326 * K_P * (marks - 16.0))), atol=5e-6)
    cont = frame[frame["p0_form"] == "continuous"]["p0"].to_numpy()
    np.testing.assert_allclose(cont[[1, 3]], [1.0, 0.0], atol=1e-12)  # exactly 1 at 4°, 0 at 37°


def test_steady_separation_is_the_fixed_point_of_every_surface(model: AircraftModel) -> None:
    a = np.radians(np.linspace(-10.0, 60.0, 57))
    c = sc.nominal_controls(model).with_(incidence_rad=np.radians(-5.0))
    sep, ld = sc.steady_separation(model, a, c, ATAN)
    np.testing.assert_allclose(sep.p_body, _atan_p0(np.degrees(a)), atol=5e-6)
    np.testing.assert_allclose(sep.p_wing, _atan_p0(np.degrees(a) - 5.0), atol=5e-6)
    np.testing.assert_allclose(sep.p_tail, _atan_p0(np.degrees(ld.alpha_tail_rad)), atol=5e-6)
    np.testing.assert_array_equal(sep.p_tail, stall.steady_mixing(ld.alpha_tail_rad, ATAN))  # the fixed point
    # the loads at that state are the loads function's at the same p (nothing recomputed differently)
    again = loads(model, 25.0, a, 0.0, 0.0, c, Separation(sep.p_body, sep.p_wing, sep.p_tail, ATAN))
    np.testing.assert_allclose(again.CL, ld.CL, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(again.CM, ld.CM, rtol=1e-12, atol=1e-14)


def test_static_curves_are_attached_at_small_alpha(model: AircraftModel) -> None:
    for sm, tol in ((ATAN, 1e-13), (SMOOTH, 2e-4)):  # the logistic is 1 − O(1e-5) below 4°
        frame = sc.static_curves(model, sm, np.linspace(-3.5, 3.5, 15), [0.0])
        steady, attached = (frame[frame["state"] == s].reset_index(drop=True) for s in ("steady", "attached"))
        small = (np.abs(steady["alpha_tail_deg"]) < 3.5).to_numpy()
        assert small.sum() >= 5
        for coef in ("CL", "CM", "CD"):
            np.testing.assert_allclose(steady[coef][small], attached[coef][small], rtol=tol, atol=tol)


def test_static_curves_are_flat_plates_at_large_alpha(model: AircraftModel) -> None:
    a_deg = np.linspace(45.0, 90.0, 10)
    frame = sc.static_curves(model, SMOOTH, a_deg, [0.0])
    steady, separated = (frame[frame["state"] == s].reset_index(drop=True) for s in ("steady", "separated"))
    for coef in ("CL", "CM", "CD"):
        np.testing.assert_allclose(steady[coef], separated[coef], rtol=1e-9, atol=1e-9)
    # the separated lift in closed form: the wing-body's plates (area fractions summing to 1 at i_w = 0)
    # give 1.1 sin 2α; the tail's plate, on k_t = η S_t/S and the V-tail's cos²Γ, is turned by ε
    a = np.radians(a_deg)
    ac = model.aircraft
    ld = loads(model, 10.0, a, 0.0, 0.0, sc.nominal_controls(model), Separation(0.0, 0.0, 0.0, SMOOTH))
    a_t, eps = ld.alpha_tail_rad, ld.downwash_rad
    k_t = ac.tail.efficiency * ac.tail.area_m2 / model.S
    tail = k_t * (
        ac.tail.pitch_factor * 1.1 * np.sin(2 * a_t) * np.cos(eps) - 0.9 * (1 - np.cos(2 * a_t)) * np.sin(eps)
    )
    np.testing.assert_allclose(steady["CL"], 1.1 * np.sin(2 * a) + tail, atol=1e-12)
    # without the tail's dynamic pressure the aircraft's separated lift is one plate scaled by S
    no_tail = replace(model, aircraft=replace(ac, tail=replace(ac.tail, efficiency=0.0)))
    bare = sc.static_curves(no_tail, SMOOTH, a_deg, [0.0])
    np.testing.assert_allclose(bare[bare["state"] == "steady"]["CL"], 1.1 * np.sin(2 * a), atol=1e-12)


def _branches(frame, column: str, alpha_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``column`` on the upstroke and on the downstroke, interpolated at ``alpha_deg``."""
    out = []
    for stroke in ("up", "down"):
        sub = frame[frame["stroke"] == stroke].sort_values("alpha_deg")
        out.append(np.interp(alpha_deg, sub["alpha_deg"], sub[column]))
    return out[0], out[1]


def _loop(model: AircraftModel, k: float, n_cycles: int = 3) -> sc.LoopResult:
    return sc.hysteresis_loop(
        model,
        SMOOTH,
        sc.nominal_controls(model),
        alpha_mean_deg=15.0,
        amplitude_deg=10.0,
        reduced_frequency=k,
        n_cycles=n_cycles,
        points_per_cycle=241,
        rtol=1e-8,
        atol=1e-10,
    )


def test_hysteresis_loop_closes_and_lags(model: AircraftModel) -> None:
    r = _loop(model, 0.05)
    f = r.frame
    assert r.closure < 1e-5  # the transient is gone: periodic to the integrator's tolerance
    assert f["CL"].iloc[-1] == pytest.approx(f["CL"].iloc[0], abs=1e-5)
    np.testing.assert_allclose(f["alpha_deg"].iloc[[0, 60, 120, 180]], [15.0, 25.0, 15.0, 5.0], atol=1e-9)
    # Goman–Khrabrov lag: separation is delayed going up and reattachment going down, so through
    # stall (attached lift above the plate's there) the upstroke carries more lift: a clockwise loop
    a = np.linspace(8.0, 22.0, 15)
    up, down = _branches(f, "CL", a)
    assert np.all(up > down)
    p_up, p_down = _branches(f, "p_wing", a)
    assert np.all(p_up > p_down)
    p0 = stall.steady_mixing(np.radians(a), SMOOTH)
    assert np.all(p_up > p0 - 1e-9) and np.all(p_down < p0 + 1e-9)
    # ∮ C_L dα a second way, in the phase: ∫ C_L (dα/dφ) dφ with α = α_m + Δα sin φ
    phase = f["phase_rad"].to_numpy()
    in_phase = np.trapezoid(f["CL"].to_numpy() * np.radians(10.0) * np.cos(phase), phase)
    assert r.area_rad > 0.0 and r.area_rad == pytest.approx(in_phase, rel=1e-3)


def test_hysteresis_tends_to_the_static_curve(model: AircraftModel) -> None:
    """Quasi-steady limit: with a first-order lag the loop's width, hence its area, is linear in k."""
    slow, slower = _loop(model, 0.01), _loop(model, 0.005)
    assert slower.area_rad / slow.area_rad == pytest.approx(0.5, rel=0.03)
    fast = _loop(model, 0.05)
    assert 0 < slow.area_rad < fast.area_rad
    f = slower.frame
    static = sc.static_curves(model, SMOOTH, f["alpha_deg"].to_numpy(), [0.0])
    steady = static[static["state"] == "steady"]["CL"].to_numpy()
    dev_slower = np.max(np.abs(f["CL"].to_numpy() - steady))
    static_slow = sc.static_curves(model, SMOOTH, slow.frame["alpha_deg"].to_numpy(), [0.0])
    dev_slow = np.max(np.abs(slow.frame["CL"].to_numpy() - static_slow[static_slow["state"] == "steady"]["CL"]))
    assert dev_slower < 0.6 * dev_slow and dev_slower < 0.06


def test_loop_area_of_a_circle() -> None:
    t = np.linspace(0.0, 2 * np.pi, 2001)[:-1]
    # clockwise in (α, C): C = sin t, α = −cos t... upstroke (α rising) on top
    assert sc.loop_area(-np.cos(t), np.sin(t)) == pytest.approx(np.pi, rel=1e-5)
    assert sc.loop_area(np.cos(t), np.sin(t)) == pytest.approx(-np.pi, rel=1e-5)


def test_stage_writes_the_figures_and_the_curves(model, synthetic_database, tmp_path) -> None:
    from test_aerotable import ARES

    from perchpipe.report.figures.names import STALL_FIGURES
    from perchpipe.stages import stall_figures

    database, _ = synthetic_database
    paths = {k: str(tmp_path / f"{k}.parquet") for k in ("wingbody", "tail")}
    write_parquet(database.wingbody, paths["wingbody"], artifact="aero/wingbody", config_slice={})
    write_parquet(database.tail, paths["tail"], artifact="aero/tail", config_slice={})
    outputs = {n: str(tmp_path / "figures" / f"{n}.png") for n in STALL_FIGURES}
    outputs["curves"] = str(tmp_path / "stall" / "curves.parquet")
    cfg = {"stall": {"flat_plate": "dissertation", "p0_form": "atan", "tau1_chords": 4.0, "tau2_chords": 1.5}}
    quick = stall_figures.FigureSettings(
        p0_alpha_deg=(0.0, 90.0, 1.0), static_alpha_deg=(-10.0, 90.0, 2.0), reduced_frequencies=(0.1,), n_cycles=3
    )
    stall_figures.run(cfg=cfg, aircraft=ARES, **paths, outputs=outputs, log=str(tmp_path / "job.log"), figures=quick)
    for name in STALL_FIGURES:
        assert (tmp_path / "figures" / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    curves, meta = read_parquet(outputs["curves"], expected="stall/curves")
    assert set(curves["figure"]) == {"fig_3_5", "fig_3_6", "fig_3_7"}
    assert meta["config"]["trajectories"] == cfg and meta["config"]["aircraft"]["name"] == ARES["name"]
    assert set(curves.columns) <= set(meta["extra"]["columns"])
    summary = meta["extra"]["summary"]
    assert summary["stall_model"]["p0_form"] == "atan"  # the config's form, not the model's default
    assert summary["loop_area_rad"]["0.1"] > 0
    assert max(summary["loop_closure"].values()) < 1e-5
    p0 = curves[(curves["figure"] == "fig_3_5") & (curves["p0_form"] == "atan")]
    np.testing.assert_allclose(p0["p0"], _atan_p0(p0["alpha_deg"].to_numpy()), atol=5e-6)
    with pytest.raises(ValueError, match="outputs lack"):
        stall_figures.run(cfg=cfg, aircraft=ARES, **paths, outputs={"curves": outputs["curves"]})


def test_stage_flies_the_calibrated_aircraft(model, synthetic_database, tmp_path) -> None:
    """With the calibration's parameters artifact, the curves are those of the calibrated aircraft."""
    import pandas as pd
    from test_aerotable import ARES

    from perchpipe.aircraft import airframe as ac_mod
    from perchpipe.report.figures.names import STALL_FIGURES
    from perchpipe.stages import stall_figures

    database, _ = synthetic_database
    paths = {k: str(tmp_path / f"{k}.parquet") for k in ("wingbody", "tail")}
    write_parquet(database.wingbody, paths["wingbody"], artifact="aero/wingbody", config_slice={})
    write_parquet(database.tail, paths["tail"], artifact="aero/tail", config_slice={})
    margin = float(ARES["mass"]["static_margin"])
    fitted = pd.DataFrame({"key": ["mass.static_margin"], "initial": [margin], "fitted": [margin + 0.07]})
    calibration = str(tmp_path / "parameters.parquet")
    write_parquet(fitted, calibration, artifact="calibration/parameters", config_slice={})
    outputs = {n: str(tmp_path / f"{n}.png") for n in STALL_FIGURES} | {"curves": str(tmp_path / "curves.parquet")}
    cfg = {"stall": {"flat_plate": "dissertation", "p0_form": "smooth", "tau1_chords": 4.0, "tau2_chords": 1.5}}
    quick = stall_figures.FigureSettings(
        p0_alpha_deg=(0.0, 90.0, 5.0), static_alpha_deg=(-10.0, 90.0, 5.0), reduced_frequencies=(0.1,), n_cycles=2
    )
    stall_figures.run(cfg=cfg, aircraft=ARES, **paths, outputs=outputs, calibration=calibration, figures=quick)
    cg = read_parquet(outputs["curves"], expected="stall/curves")[1]["extra"]["summary"]["body_cg_x_m"]
    calibrated = {**ARES, "mass": {**ARES["mass"], "static_margin": margin + 0.07}}
    expected = AircraftModel.build(ac_mod.aircraft_from_mapping(calibrated), database).body_cg_x_m
    assert cg == pytest.approx(expected, abs=1e-12) and abs(cg - model.body_cg_x_m) > 1e-3
