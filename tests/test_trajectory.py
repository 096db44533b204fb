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
from perchpipe.stages.trajectory import solve as tr_solve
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
        ("point_mass_0.25_60.0_0.1_neutral", "undershoot", 1.05, "point_mass_thrust"),  # rises with T/W
        ("point_mass_0.1_20.0_0.1_neutral", "undershoot", 0.95, "point_mass_alpha_max"),  # 20° beats 60°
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
        "start_speeds": [2.0],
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


def test_nested_predecessors_chain_the_sweeps_without_cycles():
    cs = tr_cases.cases(STUDY_CFG)
    pred = {name: tr_wiring.nested_predecessors(c, cs) for name, c in cs.items()}
    # point mass: the baseline follows both sweeps; the sweep ends have one predecessor or none
    assert pred["point_mass_T0p1_a60_vf0p1"] == ["point_mass_T0_a60_vf0p1", "point_mass_T0p1_a30_vf0p1"]
    assert pred["point_mass_T0_a60_vf0p1"] == [] and pred["point_mass_T0p1_a30_vf0p1"] == []
    assert pred["point_mass_T0p25_a60_vf0p1"] == ["point_mass_T0p1_a60_vf0p1"]
    # conventional: the T/W and alpha_max chains at the neutral c.g.; another c.g. is not
    # nested, and starts from the neutral c.g.'s optimum (a guess)
    assert pred["conventional_T0p1_a60_vf0p1_neutral"] == [
        "conventional_T0p05_a60_vf0p1_neutral",
        "conventional_T0p1_a45_vf0p1_neutral",
    ]
    assert pred["conventional_T0p1_a60_vf0p1_stable"] == ["conventional_T0p1_a60_vf0p1_neutral"]
    # morphing: its T/W chain, the neutral c.g., then the conventional twin of the same parameters
    assert pred["morphing_T0p1_a60_vf0p1_neutral"] == [
        "morphing_T0p05_a60_vf0p1_neutral",
        "conventional_T0p1_a60_vf0p1_neutral",
    ]
    assert pred["morphing_T0p1_a60_vf0p1_stable"] == [
        "morphing_T0p1_a60_vf0p1_neutral",
        "conventional_T0p1_a60_vf0p1_stable",
    ]
    # a second root of the nested graph (the lowest alpha_max) starts from the first root's
    # optimum (largest alpha_max, lowest T/W), a guess; the first root stays cold
    assert pred["conventional_T0p1_a45_vf0p1_neutral"] == ["conventional_T0p05_a60_vf0p1_neutral"]
    assert pred["conventional_T0p05_a60_vf0p1_neutral"] == []
    roles = {
        name: [tr_solve.start_role(cs[name], vars(cs[p])) for p in pred[name]]
        for name in (
            "conventional_T0p1_a60_vf0p1_neutral",
            "morphing_T0p1_a60_vf0p1_stable",
            "conventional_T0p1_a45_vf0p1_neutral",
        )
    }
    assert roles == {
        "conventional_T0p1_a60_vf0p1_neutral": ["nested", "nested"],
        "morphing_T0p1_a60_vf0p1_stable": ["sibling", "twin"],
        "conventional_T0p1_a45_vf0p1_neutral": ["sibling"],
    }
    # rule trajectory's inputs: the tables, the trim sweep and those optima as warm starts
    inputs = tr_wiring.rule_inputs("morphing_T0p1_a60_vf0p1_stable", cs)
    assert inputs["warm_starts"] == [
        f"results/trajectories/{p}.parquet" for p in pred["morphing_T0p1_a60_vf0p1_stable"]
    ]
    assert {"wingbody", "tail", "trim_sweep"} <= set(inputs)
    assert "warm_starts" not in tr_wiring.rule_inputs("point_mass_T0_a60_vf0p1", cs)
    # every predecessor is a case of the study and the graph is acyclic (Snakemake needs a DAG)
    seen: dict[str, int] = {}

    def depth(name, stack=()):
        assert name not in stack, f"cycle through {name}"
        if name not in seen:
            seen[name] = 1 + max((depth(p, (*stack, name)) for p in pred[name]), default=0)
        return seen[name]

    for name in cs:
        assert set(pred[name]) <= set(cs)
        depth(name)


def test_point_mass_optimum_round_trips_through_its_case_frame():
    """A climb read back from its frame is accepted by climb_best as a feasible warm start on
    the same mesh: the bigger problem's optimum can never be worse than it."""
    from perchpipe.flight.perching import Scales
    from perchpipe.flight.point_mass import point_mass_aero
    from perchpipe.ocp import point_mass, point_mass_scan
    from perchpipe.ocp.settings import SolverSettings, TranscriptionSettings

    aero = point_mass_aero()
    small = point_mass.ClimbProblem(V0=2.0, Vf=0.1, alpha_max_rad=np.radians(30.0), aero=aero)
    r = point_mass.climb_collocation(small, TranscriptionSettings(n_climb=20), SolverSettings())
    assert r.success
    frame = tr_frames._frame_point_mass(None, r, Scales(length_m=1.0, speed_mps=1.0, time_s=1.0))
    g = tr_frames.climb_guess_from_frame(frame, 20)
    np.testing.assert_allclose(g.states, r.states, atol=1e-12)
    np.testing.assert_allclose(g.controls, r.controls, atol=1e-12)
    assert tr_frames.climb_guess_from_frame(frame, 25) is None  # another mesh: not a warm start
    big = point_mass.ClimbProblem(V0=2.0, Vf=0.1, alpha_max_rad=np.radians(60.0), aero=aero)
    scan = point_mass_scan.climb_best(
        big, [2.0], TranscriptionSettings(n_climb=20), SolverSettings(n_starts=1), warm_starts=[g]
    )
    assert scan.best.success
    assert scan.best.undershoot <= r.undershoot + 1e-9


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


@pytest.mark.parametrize(
    "kind, cg, cold_path, expected, to_beat",
    [
        # a nested start solved: nothing else runs
        ("conventional", "neutral", "unsolved", ["nested:warm"], None),
        # another c.g.: the neutral optimum is a guess (an intermediate barrier start, then the
        # warm one); the cold path runs only if nothing solved, or always if asked
        ("conventional", "stable", "unsolved", ["sibling:intermediate", "sibling:warm"], None),
        ("conventional", "stable", "always", ["sibling:intermediate", "sibling:warm", "cold"], None),
        # (and the twin only if the same configuration's start did not solve)
        ("morphing", "stable", "unsolved", ["sibling:intermediate", "sibling:warm"], None),
        ("morphing", "stable", "always", ["sibling:intermediate", "sibling:warm", "cold"], None),
        ("morphing", "neutral", "unsolved", ["twin:default"], None),
        # the second round (an incumbent to beat, never the cold path): the warm barrier start
        # first, the intermediate one only if the warm one did not beat the incumbent
        ("conventional", "stable", "never", ["sibling:warm"], 1.5),
        ("conventional", "stable", "never", ["sibling:warm", "sibling:intermediate"], 0.5),
    ],
)
def test_best_start_runs_the_starts_its_policy_names(monkeypatch, kind, cg, cold_path, expected, to_beat):
    """Which solves :func:`tr_solve.best_start` runs for each role of warm start and
    ``cold_path`` setting (solves faked: only the policy is under test)."""
    from types import SimpleNamespace

    from perchpipe.ocp import aircraft, aircraft_phases, perch, solver

    case = tr_cases.Case(
        name="x", kind=kind, group="g", thrust_to_weight=0.1, alpha_max_deg=60.0, final_speed=0.1, cg=cg
    )
    records = {
        "nested.parquet": {"kind": kind, "cg": cg},
        "sibling.parquet": {"kind": kind, "cg": "neutral"},
        "twin.parquet": {"kind": "conventional", "cg": cg},
    }
    paths = {
        "conventional": {"neutral": ["nested.parquet"], "stable": ["sibling.parquet"]},
        "morphing": {"stable": ["sibling.parquet", "twin.parquet"], "neutral": ["twin.parquet"]},
    }[kind][cg]
    ran = []

    def fake(success=True, undershoot=1.0):
        phase = SimpleNamespace(success=success, cost=undershoot, status="ok", iterations=1, wall_time_s=0.0)
        return SimpleNamespace(
            success=success, undershoot=undershoot, dive_altitude=0.0, climb=phase, dive=phase, method="joint"
        )

    def perch_joint(model, problem, ip, cruise, guess, transcription, solver_settings):
        barrier = {
            solver.WARM_START_IPOPT_OPTIONS["ipopt.mu_init"]: "warm",
            solver.GUESS_IPOPT_OPTIONS["ipopt.mu_init"]: "intermediate",
        }
        ran.append(f"{guess}:{barrier.get(solver_settings.ipopt_options.get('ipopt.mu_init'), 'default')}")
        return fake(undershoot=1.0 + 0.01 * len(ran))

    def perch_cold(*args, **kwargs):
        ran.append("cold")
        return fake(undershoot=2.0)

    monkeypatch.setattr(
        tr_solve, "read_parquet", lambda path, expected=None: (path, {"extra": {"record": records[path]}})
    )
    monkeypatch.setattr(tr_solve, "perch_guess_from_frame", lambda frame, problem, cruise: frame.split(".")[0])
    monkeypatch.setattr(tr_solve, "_no_worse_than_nested", lambda best, start, *a: (best, start))
    monkeypatch.setattr(perch, "perch_joint", perch_joint)
    monkeypatch.setattr(perch, "perch", perch_cold)
    # the morphing cold path first solves its conventional twin's climb: stubbed too
    monkeypatch.setattr(aircraft, "cruise_trim", lambda *a, **k: None)
    monkeypatch.setattr(aircraft, "interpolants_for", lambda *a, **k: {})
    monkeypatch.setattr(aircraft_phases, "climb", lambda *a, **k: SimpleNamespace(status="ok", wall_time_s=0.0))
    monkeypatch.setattr(aircraft_phases, "guess_from", lambda *a, **k: None)
    # "never" (the second round) is best_start's argument, not a config value
    argument = cold_path if cold_path == "never" else None
    section = {"n_intervals": {"dive": 5, "climb": 5}, "method": "joint"}
    settings = settings_of(section if argument else {**section, "cold_path": cold_path})
    problem = SimpleNamespace(fixed=SimpleNamespace())
    model = SimpleNamespace(aircraft=SimpleNamespace(nominal={"elevator_deg": 0.0}))
    monkeypatch.setattr(tr_solve, "replace", lambda obj, **kw: obj)
    incumbent = None if to_beat is None else SimpleNamespace(success=True, undershoot=to_beat, dive_altitude=0.0)
    setup = tr_solve.AircraftSetup(model, problem, {}, None, None, 0.0)
    best, start = tr_solve.best_start(case, settings, setup, paths, cold_path=argument, to_beat=incumbent)
    assert ran == expected
    assert start == ("cold" if expected[-1] == "cold" and best.undershoot == 2.0 else f"warm start from {paths[0]}")


def test_second_round_inputs_form_an_acyclic_gauss_seidel_sweep():
    """With ``aircraft.cg_second_round`` every case that differs from others in its c.g. alone
    has a round-1 artifact; the neutral c.g.'s round 2 starts from the other positions' round-1
    optima, theirs from the neutral's final optimum and each other's round 1; cases outside a
    c.g. group are unchanged, and the whole graph of artifacts stays acyclic."""

    cfg = copy.deepcopy(STUDY_CFG)
    cfg["aircraft"]["cg"] = ["stable", "neutral", "unstable"]
    cfg["aircraft"]["cg_static_margin"] = {"stable": 0.1, "neutral": 0.0, "unstable": -0.05}
    cfg["aircraft"]["thrust_to_weight"] = [0.05, 0.1, 0.25]
    cs = tr_cases.cases(cfg)
    final, r1 = tr_wiring.case_output, lambda n: tr_wiring.case_output(n, "round1")
    conv = {cg: f"conventional_T0p1_a60_vf0p1_{cg}" for cg in ("stable", "neutral", "unstable")}
    assert tr_wiring.cg_group(cs[conv["stable"]], cs) == [conv["neutral"], conv["stable"], conv["unstable"]]
    assert tr_wiring.cg_group(cs["conventional_T0p05_a60_vf0p1_neutral"], cs) == []
    assert tr_wiring.cg_group(cs["point_mass_T0p1_a60_vf0p1"], cs) == []
    assert set(tr_wiring.round1_cases(cs, True)) == {
        f"{k}_T0p1_a60_vf0p1_{cg}" for k in ("conventional", "morphing") for cg in ("stable", "neutral", "unstable")
    }
    assert tr_wiring.round1_cases(cs, False) == []
    inputs = lambda name, **kw: tr_wiring.rule_inputs(name, cs, second_round=True, **kw)  # noqa: E731
    # round 1: as without the round, but the neutral c.g.'s start is its round-1 optimum
    assert inputs(conv["stable"], stage="round1")["warm_starts"] == [r1(conv["neutral"])]
    assert inputs(conv["neutral"], stage="round1")["warm_starts"] == [
        final("conventional_T0p05_a60_vf0p1_neutral"),
        final("conventional_T0p1_a45_vf0p1_neutral"),
    ]
    # round 2: its own round 1 (kept unless beaten), and the others' optima
    assert inputs(conv["neutral"]) == {
        **inputs(conv["neutral"], stage="round1"),
        "previous": r1(conv["neutral"]),
        "warm_starts": [r1(conv["stable"]), r1(conv["unstable"])],
    }
    assert inputs(conv["unstable"])["warm_starts"] == [final(conv["neutral"]), r1(conv["stable"])]
    assert inputs(conv["unstable"])["previous"] == r1(conv["unstable"])
    # the next T/W reads the neutral c.g.'s final optimum; without the round nothing changes
    assert inputs("conventional_T0p25_a60_vf0p1_neutral")["warm_starts"] == [final(conv["neutral"])]
    for name in cs:
        if not tr_wiring.cg_group(cs[name], cs):
            assert inputs(name) == tr_wiring.rule_inputs(name, cs)
    with pytest.raises(ValueError, match="no first round"):
        tr_wiring.rule_inputs(conv["stable"], cs, stage="round1")
    # the artifacts' graph (Snakemake's DAG) is acyclic
    needs = {}
    for name in cs:
        for stage in ("final", "round1") if tr_wiring.cg_group(cs[name], cs) else ("final",):
            ins = inputs(name, stage=stage)
            needs[tr_wiring.case_output(name, stage)] = ins.get("warm_starts", []) + (
                [ins["previous"]] if "previous" in ins else []
            )
    assert all(set(v) <= set(needs) for v in needs.values())
    done: set[str] = set()

    def visit(node, stack=()):
        assert node not in stack, f"cycle through {node}"
        if node not in done:
            for p in needs[node]:
                visit(p, (*stack, node))
            done.add(node)

    for node in needs:
        visit(node)


@pytest.mark.parametrize(
    "candidate, refined, kept",
    [
        (None, None, True),  # no start solved: round 1 kept, nothing refined
        (1.10, None, True),  # a start far above round 1 (1.0): not refined
        (1.003, 1.0005, True),  # within the margin, refined, still not better: kept
        (1.003, 0.990, False),  # refined and better: the new optimum
        (1.003, 1.00005, True),  # a tie (within 1e-4 l, the same dive): round 1 kept
    ],
)
def test_second_round_keeps_round_one_unless_beaten(monkeypatch, candidate, refined, kept):
    """:func:`perchpipe.stages.trajectory.solve.solve_aircraft_case` with an incumbent (round 1's record): only the
    warm starts, no cold path, refinement only near the incumbent, and None (keep round 1)
    unless the refined optimum beats it (solves faked: the policy is under test)."""
    from types import SimpleNamespace

    from perchpipe.ocp import perch

    calls = []

    def fake(J):
        phase = SimpleNamespace(
            success=True,
            status="ok",
            extra={
                "mesh_refinement": {
                    "met": True,
                    "note": "",
                    "meshes": [
                        {
                            "pass": 1,
                            "n_dive": 4,
                            "n_climb": 4,
                            "dive_defect": {"flight": 0, "mixing": 0},
                            "climb_defect": {"flight": 0, "mixing": 0},
                        }
                    ],
                }
            },
        )
        return SimpleNamespace(success=True, undershoot=J, dive_altitude=0.0, method="joint", climb=phase, dive=phase)

    def best_start(*args, cold_path=None, **kw):
        calls.append(("start", cold_path))
        return (None if candidate is None else fake(candidate)), "warm start from x"

    def refine(*args, **kw):
        calls.append(("refine",))
        return fake(refined)

    monkeypatch.setattr(tr_solve, "best_start", best_start)
    monkeypatch.setattr(perch, "refine_perch", refine)
    case = tr_cases.Case(name="x", kind="conventional", thrust_to_weight=0.1, alpha_max_deg=60.0, final_speed=0.1)
    settings = settings_of({"n_intervals": {"dive": 5, "climb": 5}})
    incumbent = {"undershoot": 1.0, "success": True, "dive_success": True, "dive_altitude": 0.0}
    setup = tr_solve.AircraftSetup(None, None, {}, None, None, 0.0)
    res, start = tr_solve.solve_aircraft_case(case, settings, setup, ["x"], incumbent=incumbent)
    assert (res is None) == kept
    assert calls[0] == ("start", "never")
    assert (("refine",) in calls) == (refined is not None)
    if not kept:
        assert res.undershoot == refined
    # no start left to try: nothing runs at all
    calls.clear()
    assert tr_solve.solve_aircraft_case(case, settings, setup, [], incumbent=incumbent)[0] is None
    assert calls == []


# ---------------------------------------------------------------------------- issue 16: byte-stable artifacts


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
    study["point_mass"]["start_speeds"] = [1.8, 2.4]
    study["n_intervals"] = {"point_mass": 20, "climb": 12, "dive": 8}
    case = tr_cases.cases(study)["point_mass_T0p1_a60_vf0p1"]
    cfg = tr_cases.case_settings(study, case)
    outputs = []
    for run in (1, 2):
        out, times = tmp_path / "case.parquet", tmp_path / "timings" / f"case_{run}.json"  # the record names its path
        record = tr_run.run_case(
            case=vars(case),
            cfg=cfg,
            aircraft=ARES,
            wingbody=tables["wingbody"],
            tail=tables["tail"],
            trim_sweep=sweep,
            output=str(out),
            timings=str(times),
        )
        outputs.append(out.read_bytes())
        timing = json.loads(times.read_text())
        assert timing["case"] == case.name and timing["case_wall_time_s"] > 0 and "wall_time_s" in timing
        assert "start_speed_scan[0].wall_time_s" in timing
    assert outputs[0] == outputs[1]
    meta = read_parquet(out)[1]
    assert record["success"] and meta["extra"]["record"] == json.loads(json.dumps(record))

    def keys(obj):
        if isinstance(obj, dict):
            return set(obj) | set().union(*(keys(v) for v in obj.values()))
        return set().union(*(keys(v) for v in obj)) if isinstance(obj, list) else set()

    assert not [k for k in keys(meta) if tr_run.is_timing(k) or "wall" in k]
