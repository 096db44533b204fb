"""The trajectory study's bookkeeping (perchpipe.stages.trajectory): the dissertation's orderings
checked on a summary (Figs 3.8–3.23) and the elevator-authority fraction (Fig. 3.23)."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from perchpipe.stages.trajectory import cases as tr_cases
from perchpipe.stages.trajectory import claims as tr_claims
from perchpipe.stages.trajectory import frames as tr_frames
from perchpipe.stages.trajectory import run as tr_run
from perchpipe.stages.trajectory import summary as tr_summary
from perchpipe.stages.trajectory import wiring as tr_wiring
from perchpipe.stages.trajectory.settings import TrajectorySettings

ROOT = Path(__file__).resolve().parents[1]


def settings_of(section: dict) -> TrajectorySettings:
    """A partial ``trajectories`` section as the workflow sees it: in the default config, validated
    against the schema with its defaults set (the Snakefile's ``validate``), then typed."""
    from snakemake.utils import validate

    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    cfg["trajectories"] = copy.deepcopy(section)
    validate(cfg, str(ROOT / "workflow" / "schemas" / "config.schema.yaml"))
    return TrajectorySettings.from_config(cfg["trajectories"])


BASELINE = {"thrust_to_weight": 0.1, "alpha_max_deg": 60.0, "final_speed": 0.1}


def _row(kind, J, T=0.1, a=60.0, vf=0.1, cg="neutral", success=True, dive=0.0, authority=None):
    return {
        "name": f"{kind}_{T}_{a}_{vf}_{cg}",
        "kind": kind,
        "cg": cg,
        "thrust_to_weight": T,
        "alpha_max_deg": a,
        "final_speed": vf,
        "undershoot": J,
        "success": success,
        "dive_success": True,
        "dive_altitude": dive,
        "authority_both_fraction": authority,
    }


def _study(override=None):
    rows = [
        _row("point_mass", 1.2, T=0.0, dive=1.5),
        _row("point_mass", 1.0, T=0.1),
        _row("point_mass", 0.8, T=0.25),
        _row("point_mass", 1.3, a=20.0),
        _row("point_mass", 0.9, vf=0.3),
        _row("morphing", 1.1, authority=0.8),
        _row("morphing", 1.12, cg="stable"),
        _row("morphing", 1.08, cg="unstable"),
        _row("morphing", 0.9, T=0.25),
        _row("conventional", 1.4, authority=0.3),
        _row("conventional", 1.5, cg="stable"),
        _row("conventional", 1.3, cg="unstable"),
        _row("conventional", 1.2, T=0.25, dive=0.01),
    ]
    frame = pd.DataFrame(rows)
    for (name, column), value in (override or {}).items():
        frame.loc[frame["name"] == name, column] = value
    return frame


def _holds(frame):
    claims = tr_claims.orderings(frame, BASELINE)
    assert claims["claim"].is_unique
    return dict(zip(claims["claim"], claims["holds"])), claims


def test_orderings_hold_on_a_study_that_satisfies_them():
    holds, claims = _holds(_study())
    assert all(v is True for v in holds.values()), claims.to_string()
    ev = claims.set_index("claim")["evidence"]
    assert "T/W 0, 0.1, 0.25: undershoot 1.2, 1, 0.8 l" == ev["point_mass_thrust"]
    assert "T/W 0.1: 1, 1.1, 1.4 l" in ev["point_mass_morphing_conventional"]


@pytest.mark.parametrize(
    ("name", "column", "value", "claim"),
    [
        ("morphing_0.1_60.0_0.1_neutral", "undershoot", 1.45, "point_mass_morphing_conventional"),
        ("conventional_0.1_60.0_0.1_unstable", "undershoot", 1.6, "conventional_unstable_below_stable"),
        ("conventional_0.1_60.0_0.1_neutral", "undershoot", 1.55, "conventional_cg_order"),
        ("morphing_0.1_60.0_0.1_stable", "undershoot", 1.5, "morphing_cg_insensitive"),
        ("conventional_0.25_60.0_0.1_neutral", "dive_altitude", 0.3, "no_dive_at_high_thrust"),
        ("conventional_0.1_60.0_0.1_neutral", "authority_both_fraction", 0.9, "morphing_keeps_authority"),
    ],
)
def test_each_claim_fails_when_its_numbers_contradict_it(name, column, value, claim):
    holds, claims = _holds(_study({(name, column): value}))
    assert holds[claim] is False, claims.to_string()


@pytest.mark.parametrize(
    ("name", "value", "claim", "missed"),
    [
        ("point_mass_0.25_60.0_0.1_neutral", 1.05, "point_mass_thrust", "point_mass_0.1_60.0_0.1_neutral"),
        ("point_mass_0.1_60.0_0.1_neutral", 1.35, "point_mass_alpha_max", "point_mass_0.1_20.0_0.1_neutral"),
    ],
)
def test_a_nested_ordering_broken_by_a_search_holds_by_construction_and_names_the_hole(name, value, claim, missed):
    """A larger T/W or α_max contains the smaller one's feasible set, so an undershoot that rises
    along such a sweep is a hole in that case's search: the ordering holds by construction (the
    true optimum cannot rise), and the evidence names the optimum the search missed (issue 19)."""
    holds, claims = _holds(_study({(name, "undershoot"): value}))
    row = claims.set_index("claim").loc[claim]
    assert holds[claim] is True and row["basis"] == "by construction", claims.to_string()
    assert name in row["evidence"] and missed in row["evidence"]
    holds, claims = _holds(_study())
    assert claims.set_index("claim").loc[claim, "basis"] == "by search"


def test_failed_cases_are_not_evidence():
    frame = _study({("morphing_0.1_60.0_0.1_neutral", "success"): False})
    holds, _ = _holds(frame)
    # without the baseline morphing case, T/W 0.1 has no triple; T/W 0.25 still does
    assert holds["point_mass_morphing_conventional"] is True
    frame = _study({("conventional_0.1_60.0_0.1_stable", "success"): False})
    holds, claims = _holds(frame)
    assert holds["conventional_cg_order"] is None and holds["conventional_unstable_below_stable"] is None


def test_authority_fraction_is_the_time_share_with_both_directions():
    t = np.linspace(0.0, 10.0, 1001)
    up = np.where(t < 4.0, 0.2, 0.01)  # up authority lost after 40 % of the time
    down = np.full_like(t, -0.3)
    assert tr_frames.authority_both_fraction(t, up, down) == pytest.approx(0.4, abs=2e-3)
    down = np.where(t > 9.0, 0.0, -0.3)  # and the down authority in the last 10 %
    assert tr_frames.authority_both_fraction(t, up, down) == pytest.approx(0.4, abs=2e-3)
    assert tr_frames.authority_both_fraction(t, np.full_like(t, 0.2), np.full_like(t, -0.3)) == pytest.approx(1.0)
    assert np.isnan(tr_frames.authority_both_fraction(t, np.zeros_like(t), down))  # no authority at cruise


STUDY_CFG = {
    "baseline": BASELINE,
    "point_mass": {
        "alpha_max_deg": [30.0, 60.0],
        "thrust_to_weight": [0.0, 0.1, 0.25],
        "final_speed": [0.1],
    },
    "aircraft": {
        "configurations": ["conventional", "morphing"],
        "cg": ["stable", "neutral"],
        "cg_static_margin": {"stable": 0.1, "neutral": 0.0},
        "thrust_to_weight": [0.05, 0.1],
        "alpha_max_deg": [45.0, 60.0],
        "alpha_max_configurations": ["conventional"],
    },
    "V0_bounds": [0.3, 3.0],
}


def test_every_case_gathers_its_own_batches_and_no_other_case():
    """No case starts from another's optimum (issue 19): rule trajectory's inputs are the common
    tables and the case's own batches, as many as its class's search has."""
    cfg = {**copy.deepcopy(STUDY_CFG), "search": {"point_mass": {"batches": 3}, "aircraft": {"batches": 2}}}
    cs = tr_cases.cases(cfg)
    for name, c in cs.items():
        inputs = tr_wiring.gather_inputs(name, c.kind, cfg)
        n = 3 if c.kind == "point_mass" else 2
        assert inputs["batches"] == [f"results/trajectories/search/{name}/batch{b}.parquet" for b in range(n)]
        others = [v for k, v in inputs.items() if k != "batches"]
        assert set(others) == set(tr_wiring.COMMON_INPUTS.values())
        assert not [p for p in inputs["batches"] if name not in p]


def test_case_settings_exclude_the_sweeps():
    """A trajectory job's params are its case settings: adding a value to a sweep (a new case)
    or a margin for another c.g. leaves every existing case's settings, and so its job, alone;
    a solver setting changes all of them."""

    base = {
        **copy.deepcopy(STUDY_CFG),
        "n_intervals": {"point_mass": 60, "climb": 40, "dive": 40},
        "V0_bounds": [0.3, 3.0],
    }
    cs = tr_cases.cases(base)
    before = {name: tr_cases.case_settings(base, c) for name, c in cs.items()}
    grown = copy.deepcopy(base)
    grown["point_mass"]["thrust_to_weight"] = [*grown["point_mass"]["thrust_to_weight"], 0.75]
    grown["aircraft"]["thrust_to_weight"] = [*grown["aircraft"]["thrust_to_weight"], 0.75]
    grown["aircraft"]["cg_static_margin"] = {**grown["aircraft"]["cg_static_margin"], "far_aft": -0.2}
    grown_cases = tr_cases.cases(grown)
    assert set(grown_cases) > set(cs)
    for name, c in cs.items():
        assert tr_cases.case_settings(grown, c) == before[name], name
    finer = copy.deepcopy(base)
    finer["n_intervals"]["climb"] = 60
    assert all(tr_cases.case_settings(finer, c) != before[name] for name, c in cs.items())


def test_split_timings_takes_every_computer_time_out_of_a_record():
    record = {
        "undershoot": 1.0,
        "climb_time": 2.5,
        "wall_time_s": 3.0,
        "case_wall_time_s": 4.0,
        "start_speed_scan": [{"V0": 1.8, "wall_time_s": 0.1}, {"V0": 2.4, "wall_time_s": 0.2}],
        "lexicographic": {"status": "ok", "wall_time_s": 0.5, "weighted": {"undershoot": 1.0}},
    }
    kept, times = tr_run.split_timings(record)
    assert kept == {
        "undershoot": 1.0,
        "climb_time": 2.5,
        "start_speed_scan": [{"V0": 1.8}, {"V0": 2.4}],
        "lexicographic": {"status": "ok", "weighted": {"undershoot": 1.0}},
    }
    assert times == {
        "wall_time_s": 3.0,
        "case_wall_time_s": 4.0,
        "start_speed_scan[0].wall_time_s": 0.1,
        "start_speed_scan[1].wall_time_s": 0.2,
        "lexicographic.wall_time_s": 0.5,
    }
    assert not [c for c in tr_summary.SUMMARY_COLUMNS if tr_run.is_timing(c)]


def test_case_artifact_carries_no_wall_time_and_has_the_same_bytes_on_a_second_run(tmp_path):
    """A point-mass case solved twice from the same inputs: the two artifacts have the same bytes
    and no computer time anywhere in them; the times are in the job's timing file (issue 16)."""
    import json

    from test_aerotable import ARES, CFG, geometry_slice, polars_for, thin_airfoil_polar

    from perchpipe.stages import aero as aerotable
    from perchpipe.stages import trim
    from perchpipe.tools.io import read_parquet, write_parquet

    polars = {}
    for name, a0l in (("center_body", -1.0), ("wing_root", -3.0), ("wing_tip", -2.5), ("tail", 0.0)):
        polars[name] = str(tmp_path / f"{name}.parquet")
        write_parquet(thin_airfoil_polar(name, a0l).to_frame(), polars[name], artifact="polars", config_slice={})
    tables = {}
    for component in aerotable.COMPONENTS:
        shard, tables[component] = str(tmp_path / f"{component}_1-of-1.parquet"), str(tmp_path / f"{component}.parquet")
        aerotable.run_shard(
            component=component,
            scatteritem="1-of-1",
            cfg=CFG,
            geometry=geometry_slice(component),
            polars=polars_for(component, polars),
            output=shard,
        )
        aerotable.gather(
            component=component, inputs=[shard], cfg=CFG, geometry=geometry_slice(component), output=tables[component]
        )
    sweep = str(tmp_path / "sweep.parquet")
    trim.run(
        cfg={
            "sweep": {"alpha_deg": {"start": -2.0, "stop": 10.0, "step": 2.0}, "flaperon_deg": [0.0]},
            "maneuvers": {"pitch_up": {"alpha_deg": [0.0, 5.0]}},
            "maneuver_steps": 2,
        },
        aircraft=ARES,
        wingbody=tables["wingbody"],
        tail=tables["tail"],
        outputs={"sweep": sweep, "maneuvers": str(tmp_path / "maneuvers.parquet")},
    )
    study = yaml.safe_load((Path(__file__).resolve().parents[1] / "config" / "config.yaml").read_text())["trajectories"]
    study["n_intervals"] = {"point_mass": 20, "climb": 12, "dive": 8}
    study["coarse_intervals"] = {"point_mass": 12, "climb": 8, "dive": 8}
    study["search"] = {
        "seed": 5,
        "tolerance": 1e-3,
        "point_mass": {"starts": 4, "batches": 2, "refine": 1, "hops": 1, "patience": 1, "hop_scale": 0.15,
                       "coarse_max_iter": 150},
        "aircraft": study["search"]["aircraft"],
    }  # fmt: skip
    case = tr_cases.cases(study)["point_mass_T0p1_a60_vf0p1"]
    cfg = tr_cases.case_settings(study, case)
    common = dict(case=vars(case), cfg=cfg, aircraft=ARES, wingbody=tables["wingbody"], tail=tables["tail"])
    outputs = []
    for run in (1, 2):
        batches = []
        for b in range(2):
            batches.append(str(tmp_path / f"batch{b}.parquet"))
            tr_run.run_batch(**common, trim_sweep=sweep, calibration=None, batch=b, output=batches[-1])
        out, times = tmp_path / "case.parquet", tmp_path / "timings" / f"case_{run}.json"  # the record names its path
        table = tmp_path / "table.parquet"
        record = tr_run.run_case(
            **common,
            trim_sweep=sweep,
            batches=batches,
            output=str(out),
            table=str(table),
            timings=str(times),
        )
        outputs.append(out.read_bytes() + table.read_bytes() + b"".join(Path(p).read_bytes() for p in batches))
        timing = json.loads(times.read_text())
        assert timing["case"] == case.name and timing["case_wall_time_s"] > 0
        assert all(r["wall_time_s"] > 0 for r in timing["rows"])
    assert outputs[0] == outputs[1]
    meta = read_parquet(out)[1]
    assert record["success"] and meta["extra"]["record"] == json.loads(json.dumps(record))

    def keys(obj):
        if isinstance(obj, dict):
            return set(obj) | set().union(*(keys(v) for v in obj.values()))
        return set().union(*(keys(v) for v in obj)) if isinstance(obj, list) else set()

    assert not [k for k in keys(meta) if tr_run.is_timing(k) or "wall" in k]
