"""The wing-study stage: artifacts carry our numbers, the published ones and a verdict."""

from __future__ import annotations

import numpy as np
import pytest

from perchpipe.aero import wingstudy
from perchpipe.stages import wing_study
from perchpipe.tools.io import read_parquet

CFG = dict(
    span_m=2.0,
    aspect_ratio=10.0,
    alpha_deg=3.0,
    rho_kgpm3=1.225,
    speed_mps=1.0,
    m=101,
    M=101,
    table_a=[0.0, 0.1, 0.2],
    sweep_a={"start": 0.0, "stop": 0.2, "num": 5},
    distribution_a=[0.0, 0.2],
    twist_max_deg=5.0,
)


def test_table_1_1_artifact(tmp_path):
    out = tmp_path / "table_1_1.parquet"
    wing_study.run(product="table_1_1", cfg=CFG, output=str(out))
    df, meta = read_parquet(out)
    assert meta["config"]["alpha_deg"] == 3.0
    straight = df[df["a"] == 0.0]
    assert set(straight["verdict"]) == {"reproduced"}
    assert np.all(np.abs(straight["rel_diff_lift_to_drag"]) < 5e-3)
    curved = df[df["a"] > 0.0]
    assert curved["verdict"].str.startswith("differs").all()
    # The published rows: drag rises with curvature; the validated kernel: it falls.
    for _, g in df.groupby("family"):
        g = g.sort_values("a")
        assert np.all(g["published_drag_N"].iloc[1:] > g["published_drag_N"].iloc[0])
        assert np.all(np.diff(g["drag_N"]) < 0.0)


def test_table_verdict_refuses_other_flow_conditions():
    df = wingstudy.table_1_1(wing_study.settings({**CFG, "alpha_deg": 5.0}))
    assert not (df["verdict"] == "reproduced").any()


def test_cp_shift_twist_moves_cp_forward_cg_fixed():
    df = wingstudy.cp_shift(wing_study.settings(CFG))
    assert np.all(df["x_cp_twisted_m"].iloc[1:] < df["x_cp_untwisted_m"].iloc[1:])
    np.testing.assert_allclose(df["x_cg_m"], df["x_cg_m"].iloc[0], rtol=1e-9)
    np.testing.assert_allclose(df["x_cg_twisted_m"], df["x_cg_m"], rtol=1e-9)
    assert df["cp_shift_twisted_root_chords"].iloc[-1] > 0.05


def test_distributions_cover_both_families():
    df = wingstudy.distributions(wing_study.settings(CFG))
    assert set(df["family"]) == set(wingstudy.FAMILIES)
    straight = df[(df["family"] == "constant_span") & (df["a"] == 0.0)]
    # Straight elliptic wing: the downwash is nearly constant (Prandtl, Munk) over the inner span.
    inner = straight[np.abs(straight["y_m"]) < 0.8]
    assert inner["downwash_deg"].std() / inner["downwash_deg"].mean() < 0.02
    # Lift per length ≈ ρUΓ (small downwash), as the text notes.
    np.testing.assert_allclose(straight["lift_per_span_Npm"], 1.225 * straight["circulation_m2ps"], rtol=2e-4)


def test_unknown_product_is_rejected(tmp_path):
    with pytest.raises(ValueError, match="unknown wing-study product"):
        wing_study.run(product="table_9", cfg=CFG, output=str(tmp_path / "x.parquet"))


def test_stage_settings_build_from_the_schema_defaults():
    """Every Chapter 1-2 stage reads its settings from a config the schema validated (defaults set):
    an empty config takes every value from the schema, and no stage repeats a default of its own."""
    from pathlib import Path

    from snakemake.utils import validate

    from perchpipe.stages import polars, simulate, stability, trim

    repo = Path(__file__).resolve().parents[1]
    cfg: dict = {}
    validate(cfg, str(repo / "workflow" / "schemas" / "config.schema.yaml"))
    assert wing_study.settings(cfg["wing_study"]).sweep_values().size == cfg["wing_study"]["sweep_a"]["num"]
    assert trim.settings(cfg["trim"]).maneuver_steps == cfg["trim"]["maneuver_steps"]
    assert stability.StabilitySettings.from_config(cfg["stability"]).fd_step_deg == cfg["stability"]["fd_step_deg"]
    assert simulate.SimulationSettings.from_config(cfg["simulation"]).interpolation == "linear"
    for entry in cfg["airfoils"].values():
        source = polars.polar_source({"airfoil": entry, "polar_grid": cfg["polar_grid"]})
        assert source.hinge_x_over_c == entry["hinge_x_over_c"]


@pytest.mark.parametrize(
    "product, keys",
    [
        ("table_1_1", ("table_a",)),
        ("distributions", ("distribution_a",)),
        ("cp_shift", ("sweep_a", "twist_max_deg")),
        ("sweep", ("sweep_a",)),
        ("planforms", None),
    ],
)
def test_each_product_runs_from_its_own_slice(product, keys, tmp_path):
    """A wing_study job is given only its product's keys (workflow/rules/wing_study.smk)."""
    base = ("span_m", "aspect_ratio", "alpha_deg", "rho_kgpm3", "speed_mps", "m", "M")
    used = ("span_m", "aspect_ratio", "distribution_a") if keys is None else base + keys
    df = wing_study.run(product=product, cfg={k: CFG[k] for k in used}, output=str(tmp_path / "p.parquet"))
    assert len(df) > 0
