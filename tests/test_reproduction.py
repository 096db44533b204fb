"""The reproduction report (perchpipe.report.reproduction, perchpipe.stages.reproduction, rule reproduction).

Unit tests build results/reproduction.md from small synthetic artifacts (written with
perchpipe.tools.io.write_parquet) and the shipped reference tables: the report's numbers follow the
artifacts, a number moved across its tolerance flips the verdict, config-disabled stages are
"not computed", anything else missing fails naming it. The end-to-end test reuses the tiny
workflow of tests/test_workflow.py: the report exists after the run and `snakemake --report`
holds every figure and the report.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest

from perchpipe.report.reproduction import render
from perchpipe.stages import reproduction
from perchpipe.tools.io import write_parquet

REPO = Path(__file__).resolve().parents[1]
PUBLISHED_CSV = REPO / "resources" / "dissertation" / "published.csv"
CLAIMS_CSV = REPO / "resources" / "dissertation" / "claims.csv"

AIRCRAFT = {
    "limits": {
        "boom_deg": [-15.0, 90.0],
        "elevator_deg": [-20.0, 20.0],
        "incidence_deg": [-90.0, 90.0],
        "tail_incidence_deg": [-90.0, 90.0],
        "flaperon_deg": [-20.0, 20.0],
        "rate_dps": {"boom": 20.0, "elevator": 40.0, "incidence": 20.0, "tail_incidence": 20.0},
    },
    "nominal": {
        "boom_deg": -15.0,
        "elevator_deg": 0.0,
        "flaperon_deg": 0.0,
        "incidence_deg": 0.0,
        "tail_incidence_deg": -15.0,
    },
}
BASELINE = {"thrust_to_weight": 0.1, "alpha_max_deg": 60.0, "final_speed": 0.1}


# ---------------------------------------------------------------------------- synthetic artifacts


def _table_1_1(lift0: float) -> pd.DataFrame:
    rows = []
    for family in ("constant_span", "constant_arc_length"):
        for a, lift, drag, pl, pd_ in (
            (0.0, lift0, 5.45e-4, 0.0645, 5.436e-4),
            (0.1, 0.0625, 5.10e-4, 0.0695, 6.296e-4),
        ):
            rows.append(
                {
                    "family": family,
                    "a": a,
                    "lift_N": lift,
                    "drag_N": drag,
                    "lift_to_drag": lift / drag,
                    "published_lift_N": pl,
                    "published_drag_N": pd_,
                    "published_lift_to_drag": pl / pd_,
                }
            )
    return pd.DataFrame(rows)


def _wing_sweep() -> pd.DataFrame:
    rows = []
    for family, ld in (("constant_span", (118.8, 121.0, 127.8)), ("constant_arc_length", (118.8, 111.1, 100.0))):
        for a, l_d, lift, x_cp in zip((0.0, 0.1, 0.2), ld, (0.0647, 0.0625, 0.0586), (0.0637, 0.0724, 0.0752)):
            rows.append(
                {
                    "family": family,
                    "a": a,
                    "lift_N": lift,
                    "drag_N": lift / l_d,
                    "lift_to_drag": l_d,
                    "x_cp_m": x_cp,
                    "mac_m": 0.216152,
                }
            )
    return pd.DataFrame(rows)


def _distributions() -> pd.DataFrame:
    phi = np.arange(1, 22) * np.pi / 22
    y = np.cos(phi)
    rows = []
    for a in (0.0, 0.2):
        gamma = 0.034 * np.sqrt(1 - y**2) * (1 - a * y**4)
        eps = 0.49 + a * (0.5 - 2.0 * y**2)
        for yi, g, e in zip(y, gamma, eps):
            rows.append(
                {
                    "family": "constant_span",
                    "a": a,
                    "y_m": yi,
                    "circulation_m2ps": g,
                    "downwash_deg": e,
                    "lift_per_span_Npm": 1.225 * g,
                }
            )
    return pd.DataFrame(rows)


def _cp_shift() -> pd.DataFrame:
    a = np.array([0.0, 0.1, 0.2])
    return pd.DataFrame(
        {
            "a": a,
            "x_cp_untwisted_m": 0.0637 + 0.06 * a,
            "x_cp_twisted_m": 0.0637 - 0.08 * a,
            "x_cg_m": 0.1199,
            "x_cg_twisted_m": 0.1199,
            "cp_shift_twisted_root_chords": 0.3 * a,
            "cp_shift_by_twist_root_chords": 0.55 * a,
        }
    )


def _grid(**axes: list[float]) -> pd.DataFrame:
    names = list(axes)
    mesh = np.meshgrid(*axes.values(), indexing="ij")
    return pd.DataFrame({n: m.ravel() for n, m in zip(names, mesh)})


def _trim_sweep(tw_scale: float = 1.0) -> pd.DataFrame:
    rows = []
    for flap in (0.0, 5.0):
        for alpha in (-2.0, 0.0, 3.0, 6.0, 10.0):
            rows.append(
                {
                    "alpha_deg": alpha,
                    "flaperon_deg": flap,
                    "V_mps": 20.0 - alpha,
                    "thrust_to_weight": tw_scale * (0.09 + 0.001 * abs(alpha - 3)),
                    "elevator_deg": -0.3 * alpha - 0.1,
                    "status": "trimmed",
                }
            )
    return pd.DataFrame(rows)


def _maneuvers() -> pd.DataFrame:
    rows = []
    for m, v1, de1 in (("perch_initiation", 16.0, -3.2), ("pitch_up", 12.5, -6.5)):
        for s in (0.0, 0.5, 1.0):
            rows.append(
                {
                    "maneuver": m,
                    "s": s,
                    "V_mps": 20.8 + s * (v1 - 20.8),
                    "thrust_N": 2.8 - 0.5 * s,
                    "elevator_deg": -3.0 + s * (de1 + 3.0),
                    "status": "trimmed",
                }
            )
    return pd.DataFrame(rows)


def _eigenvalues() -> pd.DataFrame:
    rows = []
    for alpha in (-2.0, 0.0, 3.0, 6.0, 10.0):
        base = {"source": "sweep", "flaperon_deg": 5.0, "status": "trimmed", "alpha_deg": alpha, "V_mps": 20.0 - alpha}
        sp_real = -12.0 + alpha  # less stable at high alpha
        for sign in (1, -1):
            rows.append(
                {
                    **base,
                    "mode": "short_period",
                    "family": "short_period",
                    "real_per_s": sp_real,
                    "imag_radps": sign * 8.0,
                    "wn_radps": 14.0,
                    "zeta": 0.8,
                    "period_s": 0.8,
                    "t_half_s": 0.06,
                    "t_double_s": np.nan,
                }
            )
            rows.append(
                {
                    **base,
                    "mode": "phugoid",
                    "family": "phugoid",
                    "real_per_s": -0.05,
                    "imag_radps": sign * 0.6,
                    "wn_radps": 0.6,
                    "zeta": 0.08,
                    "period_s": 10.0,
                    "t_half_s": 13.0,
                    "t_double_s": np.nan,
                }
            )
    return pd.DataFrame(rows)


def _plants() -> pd.DataFrame:
    rows = []
    for m, z1, arm1, boom in (("perch_initiation", 0.6, 0.9, (45.0, -15.0)), ("pitch_up", 0.65, 0.96, (45.0, 45.0))):
        for s, z, arm, b in ((0.0, 0.72, 0.96, boom[0]), (1.0, z1, arm1, boom[1])):
            rows.append(
                {
                    "maneuver": m,
                    "s": s,
                    "status": "trimmed",
                    "sp_wn_radps": 12.0 - 3 * s,
                    "sp_zeta": z,
                    "tail_arm_m": arm,
                    "boom_deg": b,
                    "Cm_alpha": -0.5 - 0.1 * s,
                    "CL_alpha": 4.0,
                }
            )
    return pd.DataFrame(rows)


def _simulation(peak: float, final: float, swing: float) -> pd.DataFrame:
    t = np.arange(0.0, 40.05, 0.5)
    gamma = np.where(t >= 30.0, 0.5 * swing * np.sin(t), 0.0)
    return pd.DataFrame({"t_s": t, "gamma_deg": gamma, "alpha_deg": final + 0 * t})


def _summary() -> pd.DataFrame:
    cases = [
        ("pm_T0p1", "point_mass", "neutral", 0.1, 60.0, 0.1, 0.95, 0.1, 1.4),
        ("pm_T0p25", "point_mass", "neutral", 0.25, 60.0, 0.1, 0.86, 0.0, 1.5),
        ("pm_T0p1_a30", "point_mass", "neutral", 0.1, 30.0, 0.1, 1.1, 0.0, 49.0),
        ("conv_T0p1", "conventional", "neutral", 0.1, 60.0, 0.1, 1.36, 2.1, 2.0),
        ("morph_T0p1", "morphing", "neutral", 0.1, 60.0, 0.1, 0.63, 1.9, 1.7),
    ]
    rows = []
    for name, kind, cg, T, amax, vf, J, dive, tc in cases:
        rows.append(
            {
                "name": name,
                "kind": kind,
                "group": "thrust",
                "cg": cg,
                "thrust_to_weight": T,
                "alpha_max_deg": amax,
                "final_speed": vf,
                "undershoot": J,
                "undershoot_m": 9.48 * J,
                "dive_altitude": dive,
                "start_speed": 2.0,
                "climb_time": tc,
                "dive_time": 5.0,
                "status": "Solve_Succeeded",
                "success": True,
                "dive_status": "Solve_Succeeded",
                "dive_success": True,
                "iterations": 100,
                "wall_time_s": 1.0,
                "dive_wall_time_s": 1.0,
                "constraint_violation": 1e-9,
                "resimulation_defect": 1e-3,
                "method": None if kind == "point_mass" else "joint",
                "climb_only_undershoot": np.nan,
                "case_wall_time_s": 2.0,
                "authority_both_fraction": np.nan if kind == "point_mass" else 0.9,
                "start": None if kind == "point_mass" else "cold",
            }
        )
    return pd.DataFrame(rows)


def _orderings(holds: bool | None) -> pd.DataFrame:
    return pd.DataFrame(
        [
            {
                "claim": "point_mass_thrust",
                "statement": "point mass: undershoot falls with T/W",
                "holds": True,
                "evidence": "T/W 0.1, 0.25: undershoot 0.95, 0.86 l",
            },
            {
                "claim": "conventional_cg_order",
                "statement": "conventional: unstable < neutral < stable c.g.",
                "holds": holds,
                "evidence": "neutral 1.36 l",
            },
        ]
    )


def _calibration() -> dict[str, tuple[pd.DataFrame, str, dict[str, Any], dict[str, Any]]]:
    """The calibration stage's two artifacts: one fitted parameter, a number and a qualitative target."""
    params = pd.DataFrame(
        [
            {
                "key": "parasite_drag_coefficient",
                "unit": "-",
                "initial": 0.01,
                "fitted": 0.028,
                "lower": 0.01,
                "upper": 0.06,
                "at_bound": "",
                "typical": "0.01-0.03",
                "note": "",
            }
        ]  # fmt: skip
    )
    base = {"published_min": float("nan"), "published_max": float("nan"), "description": "", "metric": "m",
            "condition": "", "unit": "-", "uncalibrated_evidence": "", "calibrated_evidence": "e"}  # fmt: skip
    targets = pd.DataFrame(
        [
            base
            | {
                "id": "fig_2_9.max_endurance_thrust_to_weight",
                "kind": "number",
                "published": 0.1,
                "sigma": 0.02,
                "uncalibrated": 0.078,
                "calibrated": 0.0995,
                "uncalibrated_verdict": "fail",
                "calibrated_verdict": "pass",
                "source": "around 1/10",
                "ocr_lines": "L1164",
            },
            base
            | {
                "id": "fig_2_10.two_complex_pairs",
                "kind": "qualitative",
                "published": 0.5,
                "sigma": float("nan"),
                "uncalibrated": 0.0,
                "calibrated": 0.6,
                "uncalibrated_verdict": "fail",
                "calibrated_verdict": "pass",
                "source": "two pairs",
                "ocr_lines": "L1180-1182",
            },
        ]  # fmt: skip
    )
    extra = {"enabled": True, "status": 2, "message": "ftol", "nfev": 7, "cost_initial": 1.2, "cost": 0.01}
    return {
        "calibration_parameters": (params, "calibration/parameters", {}, extra),
        "calibration_targets": (targets, "calibration/targets", {}, extra),
    }


def write_artifacts(
    root: Path,
    *,
    lift0: float = 0.0645 * 1.003,
    pitch_peak: float = 7.9,
    cg_holds: bool | None = True,
    maneuvers: tuple[str, ...] = reproduction.MANEUVERS,
    tw_scale: float = 1.0,
) -> dict[str, str]:
    """Synthetic artifacts under ``root`` (the workflow layout) and the shipped reference tables;
    returns the input mapping of perchpipe.stages.reproduction.build."""
    inputs = reproduction.standard_inputs(maneuvers, root)
    wing_cfg = {"twist_max_deg": 5.0}
    frames: dict[str, tuple[pd.DataFrame, str, dict[str, Any], dict[str, Any]]] = {
        "table_1_1": (_table_1_1(lift0), "wing_study/table_1_1", wing_cfg, {}),
        "wing_sweep": (_wing_sweep(), "wing_study/sweep", wing_cfg, {}),
        "distributions": (_distributions(), "wing_study/distributions", wing_cfg, {}),
        "cp_shift": (_cp_shift(), "wing_study/cp_shift", wing_cfg, {"published_cp_shift_root_chords": 0.18}),
        "wingbody": (
            _grid(
                alpha_deg=[-5.0, 5.0, 15.0],
                incidence_deg=[-15.0, 0.0],
                flaperon_deg=[-20.0, 20.0],
                boom_deg=[-15.0, 45.0],
            ),
            "aero/wingbody",
            {},
            {},
        ),
        "tail": (_grid(alpha_tail_deg=[-20.0, 0.0, 20.0], elevator_deg=[-20.0, 20.0]), "aero/tail", {}, {}),
        "trim_sweep": (
            _trim_sweep(tw_scale),
            "trim/sweep",
            {"aircraft": AIRCRAFT},
            {
                "optimum": {
                    "0": {"alpha_min_thrust_deg": 3.0, "alpha_min_power_deg": 6.0},
                    "5": {"alpha_min_thrust_deg": 3.0, "alpha_min_power_deg": 6.0},
                }
            },
        ),
        "trim_maneuvers": (_maneuvers(), "trim/maneuvers", {"aircraft": AIRCRAFT}, {}),
        "eigenvalues": (_eigenvalues(), "stability/eigenvalues", {}, {}),
        "plants": (_plants(), "stability/plants", {}, {}),
        "summary": (
            _summary(),
            "trajectories/summary",
            {"trajectories": {"baseline": BASELINE, "dive_weight": 0.01}},
            {"units": {"undershoot": "l"}},
        ),
        "orderings": (_orderings(cg_holds), "trajectories/orderings", {"trajectories": {"baseline": BASELINE}}, {}),
        **_calibration(),
    }
    sims = {"perch_initiation": (5.4, 5.0, 2.0), "pitch_up": (pitch_peak, 5.1, 1.0)}
    for m in maneuvers:
        peak, final, swing = sims[m]
        extra = {
            "success": True,
            "status": "completed",
            "message": "integrated to t_final",
            "peak_alpha_deg": peak,
            "final_alpha_deg": final,
            "final_V_mps": 16.0 if m == "perch_initiation" else 12.0,
            "t_peak_alpha_s": 33.0,
            "t_reached_s": 40.0,
        }
        frames[f"simulation_{m}"] = (
            _simulation(peak, final, swing),
            "simulation",
            {"simulation": {"t_end_s": 30.0}},
            extra,
        )
    for key, (frame, artifact, cfg, extra) in frames.items():
        write_parquet(frame, inputs[key], artifact=artifact, config_slice=cfg, extra=extra)
    for key, src in (("published", PUBLISHED_CSV), ("claims", CLAIMS_CSV)):
        Path(inputs[key]).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(src, inputs[key])
    return inputs


def row_of(text: str, rid: str) -> list[str]:
    """Cells of the report's table row whose id is ``rid``."""
    for line in text.splitlines():
        if line.startswith(f"| `{rid}` |"):
            return [c.strip() for c in re.split(r"(?<!\\)\|", line)[1:-1]]
    raise AssertionError(f"no row {rid} in the report")


def verdict(text: str, rid: str) -> str:
    return row_of(text, rid)[7].strip("*")


# ---------------------------------------------------------------------------- unit tests


def test_shipped_reference_tables_load_and_every_claim_is_decidable() -> None:
    ref = reproduction.Reference(str(PUBLISHED_CSV), str(CLAIMS_CSV))
    assert {c.chapter for c in ref.claims.values()} == {1, 2, 3}
    for claim in ref.claims.values():
        assert claim.source and claim.statement, claim.id
    for p in ref.published.values():
        assert p.source.startswith(("Table", "text", "caption", "Fig")), p.id


def test_build_from_synthetic_artifacts(tmp_path: Path) -> None:
    inputs = write_artifacts(tmp_path)
    out = tmp_path / "results" / "reproduction.md"
    text = reproduction.build(inputs, out)
    assert out.read_text(encoding="utf-8") == text
    assert not [p for p in out.parent.iterdir() if p.name.startswith(".")]  # atomic write left nothing behind
    for title in render.CHAPTER_TITLES.values():
        assert f"## {title}" in text
    # each section names its artifacts with version and config hash
    assert f"| table_1_1 | `{inputs['table_1_1']}` | wing_study/table_1_1 | " in text
    assert reproduction.config_hash({"twist_max_deg": 5.0}) in text
    # Table 1.1: published value from the artifact, ours, relative difference, verdict
    cells = row_of(text, "table_1_1.constant_span.a0.lift_N")
    assert cells[3] == "0.0645 N" and cells[4] == f"{0.0645 * 1.003:.4g} N" and cells[5] == "+0.30 %"
    assert verdict(text, "table_1_1.constant_span.a0.lift_N") == "reproduced"
    assert verdict(text, "table_1_1.constant_span.a0.1.drag_N") == "differs"
    assert "D(a = 0.1)/D(0): published 1.158" in row_of(text, "table_1_1.constant_span.a0.1.drag_N")[8]
    # published numbers from the reference table, claims from the artifacts
    assert row_of(text, "fig_2_16.pitch_up.peak_alpha_deg")[3] == "8 deg"
    assert verdict(text, "fig_2_16.pitch_up.peak_alpha_deg") == "reproduced"  # 7.9 vs 8: -1.25 %
    assert verdict(text, "fig_1_9.cp_shift") == "differs"  # 0.11 vs 0.18 root chords
    assert verdict(text, "fig_2_13.perch_sp_damping_falls") == "reproduced"
    assert verdict(text, "fig_2_10.two_complex_pairs") == "reproduced"
    assert verdict(text, "fig_2_16.pitch_up_more_damped") == "reproduced"
    assert verdict(text, "table_3_1.tail_incidence.nominal") == "reproduced"  # θ_t from the boom: level
    # the calibration block: every target published / uncalibrated / calibrated, the fitted values
    assert "### Calibration of the stand-in (issue 18)" in text
    tw = [line for line in text.splitlines() if line.startswith("| fig_2_9.max_endurance_thrust_to_weight |")]
    assert len(tw) == 1 and "| 0.1 (σ 0.02) | 0.078 (fail) | 0.0995 (**pass**) |" in tw[0]
    assert "| `parasite_drag_coefficient` | - | 0.01 | 0.028 | [0.01, 0.06] | no |" in text
    assert verdict(text, "orderings.conventional_cg_order") == "reproduced"
    assert verdict(text, "summary.morphing_tighter") == "reproduced"
    assert verdict(text, "none.alpha20_hover") == "not checked"
    assert verdict(text, "fig_2_9.alpha_min_power_deg") == "not reproducible"
    assert "| pm_T0p1 | point_mass | neutral | 0.1 | 60 | 0.1 | 0.95 |" in text  # per-case summary
    # deterministic: the same artifacts give the same bytes
    assert reproduction.build(inputs, tmp_path / "again.md") == text


def test_a_changed_number_changes_the_report_and_across_the_tolerance_its_verdict(tmp_path: Path) -> None:
    inside = reproduction.build(write_artifacts(tmp_path / "a", lift0=0.0645 * 1.003), tmp_path / "a.md")
    outside = reproduction.build(write_artifacts(tmp_path / "b", lift0=0.0645 * 1.05), tmp_path / "b.md")
    rid = "table_1_1.constant_span.a0.lift_N"
    assert row_of(inside, rid)[4] == f"{0.0645 * 1.003:.4g} N" and row_of(outside, rid)[4] == f"{0.0645 * 1.05:.4g} N"
    assert row_of(inside, rid)[5] == "+0.30 %" and row_of(outside, rid)[5] == "+5.00 %"
    assert verdict(inside, rid) == "reproduced" and verdict(outside, rid) == "differs"
    assert row_of(outside, rid)[8] != "—"  # a differing row always says why
    # the same with a number from the reference table: trim T/W against the published 1/10 (25 %)
    low = reproduction.build(write_artifacts(tmp_path / "c", tw_scale=0.5), tmp_path / "c.md")
    assert verdict(inside, "fig_2_9.thrust_to_weight") == "reproduced"
    assert verdict(low, "fig_2_9.thrust_to_weight") == "differs"
    assert row_of(low, "fig_2_9.thrust_to_weight")[4].startswith("0.0465 ")
    # and a claim: a simulated peak α outside 5 % of the published 8°
    far = reproduction.build(write_artifacts(tmp_path / "d", pitch_peak=5.8), tmp_path / "d.md")
    assert verdict(far, "fig_2_16.pitch_up.peak_alpha_deg") == "differs"
    assert "overshoots its final value by 0.70°" in row_of(far, "fig_2_16.pitch_up.peak_alpha_deg")[8]


def test_orderings_claim_follows_the_artifact(tmp_path: Path) -> None:
    fails = reproduction.build(write_artifacts(tmp_path / "a", cg_holds=False), tmp_path / "a.md")
    empty = reproduction.build(write_artifacts(tmp_path / "b", cg_holds=None), tmp_path / "b.md")
    assert verdict(fails, "orderings.conventional_cg_order") == "differs"
    assert verdict(empty, "orderings.conventional_cg_order") == "not computed"
    assert "neutral 1.36 l" in row_of(fails, "orderings.conventional_cg_order")[4]  # the evidence column


def test_a_maneuver_the_config_does_not_define_is_not_computed(tmp_path: Path) -> None:
    inputs = write_artifacts(tmp_path, maneuvers=("perch_initiation",))
    assert "simulation_pitch_up" not in inputs
    text = reproduction.build(inputs, tmp_path / "r.md")
    assert verdict(text, "fig_2_16.pitch_up.peak_alpha_deg") == "not computed"
    assert "no pitch_up" in row_of(text, "fig_2_16.pitch_up.peak_alpha_deg")[8]
    assert verdict(text, "fig_2_16.perch_initiation.peak_alpha_deg") == "reproduced"
    assert verdict(text, "fig_2_15.pitch_up_slower_sim") == "not computed"


def test_a_study_without_trajectory_cases_is_not_computed(tmp_path: Path) -> None:
    inputs = write_artifacts(tmp_path)
    cfg = {"trajectories": {"baseline": BASELINE, "dive_weight": 0.01}}
    write_parquet(pd.DataFrame(), inputs["summary"], artifact="trajectories/summary", config_slice=cfg)
    write_parquet(
        pd.DataFrame(columns=["claim", "statement", "holds", "evidence"]),
        inputs["orderings"],
        artifact="trajectories/orderings",
        config_slice=cfg,
    )
    text = reproduction.build(inputs, tmp_path / "r.md")
    for rid in ("orderings.point_mass_thrust", "summary.morphing_tighter", "summary.lower_alpha_max_longer"):
        assert verdict(text, rid) == "not computed", rid
    assert "No trajectory case in this study" in text


def test_missing_inputs_fail_naming_them(tmp_path: Path) -> None:
    inputs = write_artifacts(tmp_path)
    out = tmp_path / "r.md"
    with pytest.raises(ValueError, match="eigenvalues"):
        reproduction.build({k: v for k, v in inputs.items() if k != "eigenvalues"}, out)
    with pytest.raises(ValueError, match="unknown input"):
        reproduction.build({**inputs, "simulation_barrel_roll": inputs["simulation_pitch_up"]}, out)
    Path(inputs["summary"]).unlink()
    with pytest.raises(FileNotFoundError, match="summary"):
        reproduction.build(inputs, out)
    assert not out.exists()


def test_bad_reference_table_fails_naming_the_line(tmp_path: Path) -> None:
    inputs = write_artifacts(tmp_path)
    claims = Path(inputs["claims"])
    claims.write_text(claims.read_text(encoding="utf-8").replace(",artifact,", ",eyeball,", 1), encoding="utf-8")
    with pytest.raises(ValueError, match=r"claims\.csv:2: check 'eyeball'"):
        reproduction.build(inputs, tmp_path / "r.md")


# ---------------------------------------------------------------------------- end to end

# The tiny workflow of tests/test_workflow.py (its session-scoped `workdir`, built once for both
# modules); `built` brings it up to date.
from test_workflow import built, smk, workdir  # noqa: E402,F401


@pytest.mark.e2e
def test_workflow_writes_the_report_and_the_html_report_holds_every_figure(built: Path) -> None:
    report = built / "results" / "reproduction.md"
    text = report.read_text(encoding="utf-8")
    for title in render.CHAPTER_TITLES.values():
        assert f"## {title}" in text
    assert verdict(text, "table_1_1.constant_span.a0.lift_N") in ("reproduced", "differs")
    assert (built / "results" / "logs" / "reproduction" / "reproduction.log").is_file()

    smk(built, "--report", "report.html")
    html = (built / "report.html").read_text(encoding="utf-8", errors="replace")
    figures = sorted(p.name for p in (built / "results" / "figures").glob("*.png"))
    assert len(figures) > 30
    missing = [name for name in figures if name not in html]
    assert missing == [], missing
    assert "reproduction.md" in html
