"""Calibration stage (issue 18.3): metrics against hand-computed cases, the fit's recovery of known
parameters from targets the model itself generated, bounds, refused keys, calibrated_aircraft."""

from __future__ import annotations

import copy
import dataclasses
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from test_aerotable import ARES

from perchpipe.calibration import keys, targets
from perchpipe.calibration.evaluate import Evaluator
from perchpipe.calibration.fit import FitSettings, Parameter, fit
from perchpipe.flight.trim import ManeuverSchedule
from perchpipe.stages import calibration as stage
from perchpipe.stages.simulate import SimulationSettings
from perchpipe.stages.stability import StabilitySettings
from perchpipe.stages.trim import TrimSettings
from perchpipe.tools.io import write_parquet

TABLE = Path(__file__).resolve().parents[1] / "resources" / "dissertation" / "calibration_targets.csv"


def target(metric: str, condition: str = "", kind: str = "number", published: float = 1.0, sigma: float = 1.0, **kw):
    fields = dict(id=f"t.{metric}.{condition}", kind=kind, metric=metric, condition=condition, published=published,
                  published_min=math.nan, published_max=math.nan, sigma=sigma, unit="-", description="",
                  source="", ocr_lines="")  # fmt: skip
    return targets.Target(**(fields | kw))


# ------------------------------------------------------------------ the table and the metrics


def test_the_target_table_reads_and_names_its_sources():
    table = targets.read_targets(TABLE)
    ids = {t.id for t in table}
    assert {"fig_2_9.max_endurance_thrust_to_weight", "fig_2_16.pitch_up.peak_alpha_deg"} <= ids
    assert all(t.source and t.ocr_lines.startswith("L") for t in table)
    assert {t.kind for t in table} == {"number", "qualitative", "record"}


def test_parabola_vertex_is_exact_for_a_parabola_and_clamped_at_an_end():
    x = np.arange(-3.0, 10.01, 0.5)
    y = (x - 3.3) ** 2 + 1.0
    xv, yv, other = targets.parabola_vertex(x, y, 2.0 * x + 1.0)
    assert xv == pytest.approx(3.3, abs=1e-9) and yv == pytest.approx(1.0, abs=1e-9)
    assert other == pytest.approx(7.6, abs=1e-9)  # a linear quantity read at the vertex
    xv, _ = targets.parabola_vertex(x, (x - 12.0) ** 2)  # minimum beyond the grid
    assert xv == pytest.approx(10.0)


def _sweep(rows):
    return pd.DataFrame(rows).assign(status="trimmed")


def test_trim_metrics_against_hand_computed_curves():
    alpha = np.arange(-3.0, 10.01, 0.5)
    rows = []
    for flap, a_thrust, a_power in ((0.0, 4.0, 7.0), (5.0, 3.7, 6.5), (10.0, 3.1, 6.0)):
        for a in alpha:
            rows.append({"alpha_deg": a, "flaperon_deg": flap, "thrust_N": (a - a_thrust) ** 2 + 2.0,
                         "power_W": (a - a_power) ** 2 + 1.0, "thrust_to_weight": 0.01 * a})  # fmt: skip
    frames = targets.Frames(_sweep(rows), pd.DataFrame(), pd.DataFrame(), {}, 0.0)
    tw = targets.max_endurance_thrust_to_weight(frames, target("x", "flaperon_deg=nominal"))
    assert tw.value == pytest.approx(0.07, abs=1e-9)  # T/W = 0.01 alpha at alpha = 7
    amin = targets.alpha_min_thrust_positive_flaperon(frames, target("x", "flaperon_deg>0"))
    assert amin.value == pytest.approx((3.7 + 3.1) / 2, abs=1e-9)
    falls = targets.min_power_alpha_falls_with_flaperon(frames, target("x", kind="qualitative"))
    assert falls.holds and falls.value == pytest.approx(0.5, abs=1e-9)


def _eig_rows(alpha, sp_complex, sp_real, ph_complex=True):
    rows = []
    base = {"source": "sweep", "flaperon_deg": 5.0, "status": "trimmed", "alpha_deg": alpha}
    if sp_complex:
        rows += [base | {"mode": "short_period", "family": "short_period", "real_per_s": sp_real, "imag_radps": s}
                 for s in (3.0, -3.0)]  # fmt: skip
    else:
        rows += [base | {"mode": m, "family": "short_period", "real_per_s": r, "imag_radps": 0.0}
                 for m, r in (("real_fast", 2 * sp_real), ("real_slow", sp_real))]  # fmt: skip
    im = 0.5 if ph_complex else 0.0
    rows += [base | {"mode": "phugoid", "family": "phugoid", "real_per_s": -0.05, "imag_radps": s} for s in (im, -im)]
    return rows


def test_eigenstructure_metrics_against_a_constructed_sweep():
    rows = []
    for a, cplx, re in ((-2.0, False, -10.0), (-1.0, False, -9.0), (1.0, True, -5.0), (2.0, True, -4.0),
                        (3.0, False, -3.0)):  # fmt: skip
        rows += _eig_rows(a, cplx, re)
    frames = targets.Frames(pd.DataFrame(), pd.DataFrame(), pd.DataFrame(rows), {}, 0.0)
    pairs = targets.two_complex_pairs_positive_alpha(frames, target("x", "flaperon_deg=5", published=0.5))
    assert pairs.value == pytest.approx(2 / 3) and pairs.holds
    neg = targets.negative_alpha_no_oscillation(frames, target("x", "flaperon_deg=5"))
    assert neg.holds and neg.value == 0.0
    # the real roots at alpha = -2: -20 and -10 (largest -10); alpha = 3: -6 and -3 (largest -3)
    sp = targets.sp_less_stable_high_alpha(frames, target("x", "flaperon_deg=5"))
    assert sp.holds and sp.value == pytest.approx(7.0)


def test_schedule_trends_and_verdicts():
    plants = pd.DataFrame(
        {
            "source": "maneuver",
            "maneuver": "m",
            "status": "trimmed",
            "s": [0.0, 0.5, 1.0],
            "sp_wn_radps": [10.0, 9.0, 8.0],
            "sp_zeta": [0.6, 0.65, 0.7],
        }  # fmt: skip
    )
    frames = targets.Frames(pd.DataFrame(), plants, pd.DataFrame(), {}, 0.0)
    wn = targets.sp_frequency_falls(frames, target("x", "maneuver=m", kind="qualitative"))
    zeta = targets.sp_damping_falls(frames, target("x", "maneuver=m", kind="qualitative"))
    assert wn.holds and wn.value == pytest.approx(-2.0)
    assert zeta.holds is False and zeta.value == pytest.approx(0.1)
    ranged = target("x", published=3.5, sigma=0.5, published_min=3.0, published_max=4.0)
    assert targets.verdict(ranged, targets.MetricValue(3.9, None, "")) == "pass"
    # within one sigma of the range passes (the report's tolerance), beyond it fails
    assert targets.verdict(ranged, targets.MetricValue(4.4, None, "")) == "pass"
    assert targets.verdict(ranged, targets.MetricValue(4.6, None, "")) == "fail"
    assert targets.verdict(ranged, targets.MetricValue(2.4, None, "")) == "fail"
    assert targets.verdict(target("x", published=0.1, sigma=0.02), targets.MetricValue(0.125, None, "")) == "fail"


# ------------------------------------------------------------------ keys


def test_a_key_the_database_depends_on_is_refused_by_name():
    problems = keys.check_keys(["tail.area_m2", "mass.static_margin"], ARES)
    assert len(problems) == 1 and "'tail.area_m2'" in problems[0] and "aero database" in problems[0]
    assert "not in the aircraft file" in keys.check_keys(["tail.efficiency"], {"tail": {}})[0]


def test_apply_copies_and_sets_dotted_keys():
    out = keys.apply(ARES, {"mass.static_margin": 0.12})
    assert out["mass"]["static_margin"] == 0.12 and out["mass"] is not ARES["mass"]
    assert ARES["mass"]["static_margin"] != 0.12  # the input is not changed
    assert keys.get(out, "mass.static_margin") == 0.12
    with pytest.raises(KeyError, match="no key 'mass.nothing'"):
        keys.apply(ARES, {"mass.nothing": 1.0})


# ------------------------------------------------------------------ the fit on the synthetic database

# a short, cheap study: the fit's plumbing, not the default study's numbers
TRIM = TrimSettings(
    sweep_alpha_deg=tuple(np.arange(-2.0, 8.01, 1.0)),
    sweep_flaperon_deg=(0.0, 5.0),
    maneuvers=(ManeuverSchedule("pitch_up", alpha_deg=(0.0, 4.0)),),
    maneuver_steps=5,
)
STAB = StabilitySettings(fd_step_deg=0.01, fd_speed_step=0.01)
SIM = SimulationSettings(t_start_s=1.0, t_end_s=3.0, t_final_s=5.0, method="RK45", rtol=1e-7, atol=1e-7,
                         output_step_s=0.05, interpolation="linear")  # fmt: skip
KEYS = ("parasite_drag_coefficient", "mass.static_margin")


@pytest.fixture(scope="module")
def aircraft_map():
    ac = copy.deepcopy(ARES)
    ac.setdefault("parasite_drag_coefficient", 0.01)
    return ac


@pytest.fixture(scope="module")
def evaluator_factory(synthetic_database, aircraft_map):
    database, _ = synthetic_database

    def make(table):
        return Evaluator(aircraft_map, database, table, trim=TRIM, stability=STAB, simulation=SIM)

    return make


def _table(values=None):
    rows = [
        target("max_endurance_thrust_to_weight", "flaperon_deg=nominal", sigma=0.005),
        target("peak_alpha", "maneuver=pitch_up", sigma=0.1),
        target("final_alpha", "maneuver=pitch_up", sigma=0.1),
    ]
    if values is not None:
        rows = [dataclasses.replace(t, published=values[t.id]) for t in rows]
    return rows


def test_the_reused_model_equals_a_fresh_build(evaluator_factory):
    ev = evaluator_factory(_table())
    assert ev.check_model({"parasite_drag_coefficient": 0.03, "mass.static_margin": 0.12}) < 1e-12


def test_the_fit_recovers_parameters_from_targets_the_model_generated(evaluator_factory, aircraft_map):
    truth = {"parasite_drag_coefficient": 0.025, "mass.static_margin": 0.11}
    synthetic = evaluator_factory(_table()).evaluate(truth)
    published = {k: v.value for k, v in synthetic.metrics.items()}
    assert all(math.isfinite(v) for v in published.values())
    ev = evaluator_factory(_table(published))
    settings = FitSettings(True, tuple(Parameter(k, lo, hi) for k, lo, hi in
                                       ((KEYS[0], 0.0, 0.06), (KEYS[1], 0.03, 0.15))), 30, 1e-3, 1e-10, 1e-10,
                           SIM.rtol, SIM.output_step_s)  # fmt: skip
    result = fit(ev, settings)
    assert result.initial == (aircraft_map["parasite_drag_coefficient"], aircraft_map["mass"]["static_margin"])
    assert result.fitted[0] == pytest.approx(truth[KEYS[0]], rel=2e-2)
    assert result.fitted[1] == pytest.approx(truth[KEYS[1]], rel=5e-2)
    assert result.cost < 1e-2 * result.cost_initial and result.at_bound == ("", "")


def test_bounds_hold_when_a_target_is_out_of_reach(evaluator_factory):
    unreachable = [target("max_endurance_thrust_to_weight", "flaperon_deg=nominal", published=5.0, sigma=0.01)]
    settings = FitSettings(True, (Parameter(KEYS[0], 0.0, 0.04),), 10, 1e-3, 1e-8, 1e-8, SIM.rtol, 0.05)
    result = fit(evaluator_factory(unreachable), settings)
    assert 0.0 <= result.fitted[0] <= 0.04 and result.at_bound == ("upper",)


def test_the_fit_refuses_a_database_key_and_disabled_keeps_the_initial_values(evaluator_factory, aircraft_map):
    bad = FitSettings(True, (Parameter("wing.span_m", 1.0, 3.0),), 5, 1e-3, 1e-8, 1e-8, 1e-6, 0.05)
    with pytest.raises(ValueError, match="'wing.span_m'.*aero database"):
        fit(evaluator_factory(_table()), bad)
    off = FitSettings(False, (Parameter(KEYS[1], 0.03, 0.15),), 5, 1e-3, 1e-8, 1e-8, 1e-6, 0.05)
    result = fit(evaluator_factory(_table()), off)
    assert result.fitted == result.initial == (aircraft_map["mass"]["static_margin"],)


def test_calibrated_aircraft_round_trip(evaluator_factory, aircraft_map, tmp_path):
    off = FitSettings(False, (Parameter(KEYS[1], 0.03, 0.15),), 5, 1e-3, 1e-8, 1e-8, 1e-6, 0.05)
    result = dataclasses.replace(fit(evaluator_factory(_table()), off), fitted=(0.123,))
    path = tmp_path / "parameters.parquet"
    write_parquet(stage.parameters_frame(result, aircraft_map), path, artifact="calibration/parameters",
                  config_slice={})  # fmt: skip
    out = stage.calibrated_aircraft(aircraft_map, str(path))
    assert out["mass"]["static_margin"] == 0.123
    assert {k: v for k, v in out.items() if k != "mass"} == {k: v for k, v in aircraft_map.items() if k != "mass"}
    moved = keys.apply(aircraft_map, {KEYS[1]: 0.07})
    with pytest.raises(ValueError, match="calibrated from another aircraft"):
        stage.calibrated_aircraft(moved, str(path))


def test_a_published_range_is_a_dead_band_of_the_residual():
    from perchpipe.calibration.fit import residual

    ranged = target("x", published=3.5, sigma=0.5, published_min=3.0, published_max=4.0)
    assert residual(3.2, ranged) == 0.0 and residual(4.5, ranged) == pytest.approx(1.0)
    assert residual(2.0, ranged) == pytest.approx(-2.0) and residual(math.nan, ranged) == 100.0
    assert residual(0.07, target("x", published=0.1, sigma=0.02)) == pytest.approx(-1.5)
