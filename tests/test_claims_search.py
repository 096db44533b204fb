"""Claims by search (issue 19): the orderings' basis, cases on artificial bounds, the summary's
search columns, the report's evidence, the spread figure of a case's local optima and the
search benchmark's statistics.

The references are hand-computed: the running minimum of a nested sweep, the search holes it
names, which claims need which case; the figure's axes are compared with the table's numbers
sorted independently; the benchmark's statistics with sums and medians worked out by hand.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from perchpipe.stages.trajectory import claims as tr_claims
from perchpipe.stages.trajectory import summary as tr_summary
from perchpipe.tools.io import read_parquet, write_parquet

ROOT = Path(__file__).resolve().parents[1]
BASELINE = {"thrust_to_weight": 0.1, "alpha_max_deg": 60.0, "final_speed": 0.1}


def _name(kind: str, T: float, a: float, vf: float, cg: str) -> str:
    return f"{kind}_T{T:g}_a{a:g}_vf{vf:g}" + ("" if kind == "point_mass" else f"_{cg}")


def _row(kind: str, J: float, T: float = 0.1, a: float = 60.0, vf: float = 0.1, cg: str = "neutral", **kw):
    row = {
        "name": _name(kind, T, a, vf, cg),
        "kind": kind,
        "cg": cg,
        "thrust_to_weight": T,
        "alpha_max_deg": a,
        "final_speed": vf,
        "undershoot": J,
        "success": True,
        "dive_success": True,
        "dive_altitude": 0.0,
        "authority_both_fraction": {"morphing": 0.8, "conventional": 0.3}.get(kind) if cg == "neutral" else None,
    }
    return row | kw


def _study(**undershoots: float) -> pd.DataFrame:
    """A study that satisfies every claim; ``undershoots`` overrides cases by name."""
    rows = [
        _row("point_mass", 1.2, T=0.0),
        _row("point_mass", 1.0, T=0.1),
        _row("point_mass", 0.8, T=0.25),
        _row("point_mass", 1.3, a=20.0),
        _row("point_mass", 0.9, vf=0.3),
        _row("morphing", 1.1),
        _row("morphing", 1.12, cg="stable"),
        _row("morphing", 1.08, cg="unstable"),
        _row("morphing", 0.9, T=0.25),
        _row("conventional", 1.4),
        _row("conventional", 1.5, cg="stable"),
        _row("conventional", 1.3, cg="unstable"),
        _row("conventional", 1.2, T=0.25, dive_altitude=0.01),
    ]
    frame = pd.DataFrame(rows)
    for name, J in undershoots.items():
        assert name in set(frame["name"]), name
        frame.loc[frame["name"] == name, "undershoot"] = J
    return frame


def _claims(frame: pd.DataFrame) -> dict[str, dict[str, object]]:
    """The orderings of ``frame`` by claim, as Python values (holds True/False/None)."""
    out = tr_claims.orderings(frame, BASELINE)
    assert list(out.columns) == tr_claims.CLAIM_COLUMNS and out["claim"].is_unique
    return {r["claim"]: r for r in out.astype(object).where(out.notna(), None).to_dict("records")}


def test_every_claim_holds_by_search_on_optima_that_satisfy_it():
    c = _claims(_study())
    assert all(r["holds"] is True and r["basis"] == tr_claims.BY_SEARCH for r in c.values()), c
    assert c["point_mass_thrust"]["evidence"] == "T/W 0, 0.1, 0.25: undershoot 1.2, 1, 0.8 l"


def test_a_rise_along_a_nested_sweep_holds_by_construction_and_names_each_search_hole():
    # T/W 0, 0.1, 0.25 at 1.2, 1.25, 1.3: the running minimum is 1.2, 1.2, 1.2, and both more
    # capable cases missed the T/W 0 optimum, which is feasible for them
    c = _claims(_study(**{"point_mass_T0.1_a60_vf0.1": 1.25, "point_mass_T0.25_a60_vf0.1": 1.3}))
    row = c["point_mass_thrust"]
    assert row["holds"] is True and row["basis"] == tr_claims.BY_CONSTRUCTION
    ev = row["evidence"]
    assert ev.startswith("T/W 0, 0.1, 0.25: undershoot 1.2, 1.25, 1.3 l")
    for hole in ("point_mass_T0.1_a60_vf0.1", "point_mass_T0.25_a60_vf0.1"):
        assert f"case {hole}'s search missed the optimum of point_mass_T0_a60_vf0.1" in ev
    assert "(1.2 l < 1.25 l)" in ev and "(1.2 l < 1.3 l)" in ev
    assert "(running minimum 1.2, 1.2, 1.2 l)" in ev
    # the baseline is also in the α_max sweep: 20° at 1.3 and 60° at 1.25 still falls, by search
    assert c["point_mass_alpha_max"]["basis"] == tr_claims.BY_SEARCH


def test_a_rise_within_the_tolerance_holds_by_search_with_no_hole():
    c = _claims(_study(**{"point_mass_T0.25_a60_vf0.1": 1.0 + 5e-4}))
    assert c["point_mass_thrust"]["basis"] == tr_claims.BY_SEARCH
    assert "missed" not in c["point_mass_thrust"]["evidence"]


@pytest.mark.parametrize(
    ("case", "J", "claim", "hole", "missed"),
    [
        # 20° beats 60°: the 60° search missed the 20° optimum
        ("point_mass_T0.1_a20_vf0.1", 0.95, "point_mass_alpha_max", "point_mass_T0.1_a60_vf0.1", "case"),
        ("morphing_T0.25_a60_vf0.1_neutral", 1.2, "morphing_thrust", "case", "morphing_T0.1_a60_vf0.1_neutral"),
        (
            "conventional_T0.25_a60_vf0.1_neutral",
            1.45,
            "conventional_thrust",
            "case",
            "conventional_T0.1_a60_vf0.1_neutral",
        ),
    ],
)
def test_each_nested_sweep_holds_by_construction(case, J, claim, hole, missed):
    row = _claims(_study(**{case: J}))[claim]
    assert row["holds"] is True and row["basis"] == tr_claims.BY_CONSTRUCTION, row
    hole, missed = (case if n == "case" else n for n in (hole, missed))
    assert f"case {hole}'s search missed the optimum of {missed} " in row["evidence"]


@pytest.mark.parametrize(
    ("case", "J", "claim"),
    [
        ("point_mass_T0.1_a60_vf0.3", 1.1, "point_mass_final_speed"),  # V_f is a terminal equality: not nested
        ("morphing_T0.1_a60_vf0.1_neutral", 1.45, "point_mass_morphing_conventional"),
        ("conventional_T0.1_a60_vf0.1_unstable", 1.6, "conventional_unstable_below_stable"),
        ("conventional_T0.1_a60_vf0.1_neutral", 1.55, "conventional_cg_order"),
        ("morphing_T0.1_a60_vf0.1_stable", 1.5, "morphing_cg_insensitive"),
    ],
)
def test_a_non_nested_claim_that_fails_on_the_optima_fails_with_no_basis(case, J, claim):
    row = _claims(_study(**{case: J}))[claim]
    assert row["holds"] is False and row["basis"] is None, row
    assert "missed" not in row["evidence"]


def _flag(frame: pd.DataFrame, case: str, bounds: str) -> pd.DataFrame:
    frame = frame.assign(on_artificial_bound=False, artificial_bounds_active="")
    frame.loc[frame["name"] == case, ["on_artificial_bound", "artificial_bounds_active"]] = [True, bounds]
    return frame


def test_a_case_on_an_artificial_bound_leaves_the_claims_that_need_it_undecided():
    case = "point_mass_T0.1_a20_vf0.1"
    c = _claims(_flag(_study(), case, "t_final_max"))
    row = c["point_mass_alpha_max"]
    assert row["holds"] is None and row["basis"] is None
    assert f"{case} is on the artificial bound t_final_max" in row["evidence"]
    assert "counted: alpha_max 60: undershoot 1 l" in row["evidence"]  # the one counted case
    # claims that do not need it are unaffected
    undecided = {k for k, r in c.items() if r["holds"] is None}
    assert undecided == {"point_mass_alpha_max"}, c


def test_an_aircraft_case_on_an_artificial_bound_undecides_exactly_the_claims_that_compare_it():
    case = "conventional_T0.1_a60_vf0.1_stable"
    c = _claims(_flag(_study(), case, "dive_time_max,V0_max"))
    undecided = {k for k, r in c.items() if r["holds"] is None}
    # the stable c.g. is in both conventional c.g. claims and in the c.g. sensitivity comparison,
    # not in the T/W sweeps, the model ordering (neutral c.g.), the dives or the authority claim
    assert undecided == {"conventional_cg_order", "conventional_unstable_below_stable", "morphing_cg_insensitive"}
    assert all(f"{case} is on the artificial bound dive_time_max,V0_max" in c[k]["evidence"] for k in undecided)


def test_a_failed_case_is_still_dropped_not_flagged():
    frame = _study()
    frame.loc[frame["name"] == "point_mass_T0.1_a20_vf0.1", "success"] = False
    row = _claims(_flag(frame, "point_mass_T0.1_a20_vf0.1", "t_final_max"))["point_mass_alpha_max"]
    assert row["holds"] is None and "artificial" not in row["evidence"]  # one case left: nothing to order


# ---------------------------------------------------------------------------- the summary


RECORD = {
    "name": "point_mass_T0p1_a60_vf0p1",
    "kind": "point_mass",
    "group": "thrust",
    "cg": "neutral",
    "thrust_to_weight": 0.1,
    "alpha_max_deg": 60.0,
    "final_speed": 0.1,
    "undershoot": 1.0,
    "success": True,
    "dive_success": True,
    "dive_altitude": 0.2,
    "search": {"starts": 24, "solved": 22, "best_found_by": 5, "tolerance": 1e-3, "hops": 4, "hops_improved": 1},
    "active_bounds": ["alpha_max", "t_final_max"],
    "artificial_bounds_active": ["t_final_max"],
    "on_artificial_bound": True,
    "flown_through": False,
}


def test_summary_row_takes_the_search_fields_and_tolerates_a_record_without_them():
    row = tr_summary.summary_row(RECORD)
    assert list(row) == list(tr_summary.SUMMARY_COLUMNS)
    assert row["search_starts"] == 24 and row["search_best_found_by"] == 5
    assert row["active_bounds"] == "alpha_max,t_final_max" and row["artificial_bounds_active"] == "t_final_max"
    assert row["on_artificial_bound"] is True and row["flown_through"] is False
    assert tr_summary.summary_row({**RECORD, "active_bounds": []})["active_bounds"] == ""
    old = {k: v for k, v in RECORD.items() if k not in ("search", "active_bounds", "on_artificial_bound")}
    row = tr_summary.summary_row({**old, "round": 2, "round2": "improved", "start": "cold"})
    assert row["search_starts"] is None and row["active_bounds"] is None and row["on_artificial_bound"] is None
    for dropped in ("round", "round2", "round1_undershoot", "start"):
        assert dropped not in tr_summary.SUMMARY_COLUMNS


def test_summary_stage_writes_the_search_columns_and_the_orderings_basis(tmp_path: Path):
    paths = []
    records = [
        RECORD | {"name": "pm_T0", "thrust_to_weight": 0.0, "undershoot": 1.2, "on_artificial_bound": False},
        RECORD | {"name": "pm_T0p1", "undershoot": 1.25, "on_artificial_bound": False, "artificial_bounds_active": []},
        {k: v for k, v in RECORD.items() if k not in ("search", "on_artificial_bound")}
        | {"name": "pm_T0p25", "thrust_to_weight": 0.25, "undershoot": 1.1},  # a record of before the search
    ]
    for r in records:
        paths.append(str(tmp_path / f"{r['name']}.parquet"))
        write_parquet(
            pd.DataFrame({"t": [0.0]}), paths[-1], artifact="trajectories/case", config_slice={}, extra={"record": r}
        )
    out, orderings = tmp_path / "summary.parquet", tmp_path / "orderings.parquet"
    tr_summary.summary(inputs=paths, cfg={"baseline": BASELINE}, output=str(out), orderings_output=str(orderings))
    s, meta = read_parquet(out, expected="trajectories/summary")
    assert list(s.columns) == list(tr_summary.SUMMARY_COLUMNS)
    assert s["search_starts"].tolist()[:2] == [24, 24] and np.isnan(s["search_starts"].iloc[2])
    assert s["on_artificial_bound"].tolist() == [False, False, None]
    assert "search_best_found_by" in meta["extra"]["units"] and "round2" not in meta["extra"]["units"]
    c = read_parquet(orderings, expected="trajectories/orderings")[0].set_index("claim")
    # 1.2, 1.25, 1.1 along T/W: T/W 0.1 missed the T/W 0 optimum
    assert c.loc["point_mass_thrust", "basis"] == tr_claims.BY_CONSTRUCTION
    assert "case pm_T0p1's search missed the optimum of pm_T0" in c.loc["point_mass_thrust", "evidence"]


# ---------------------------------------------------------------------------- the report


def _report(tmp_path: Path, summary: pd.DataFrame) -> str:
    """The reproduction report of test_reproduction's synthetic artifacts with ``summary`` as the
    trajectory summary and the orderings computed from it."""
    from test_reproduction import row_of, verdict, write_artifacts  # noqa: F401

    from perchpipe.stages import reproduction

    inputs = write_artifacts(tmp_path)
    cfg = {"trajectories": {"baseline": BASELINE, "dive_weight": 0.01}}
    write_parquet(summary, inputs["summary"], artifact="trajectories/summary", config_slice=cfg)
    write_parquet(
        tr_claims.orderings(summary, BASELINE),
        inputs["orderings"],
        artifact="trajectories/orderings",
        config_slice=cfg,
    )
    return reproduction.build(inputs, tmp_path / "r.md")


def _report_summary(changes: dict[tuple[str, str], object] | None = None) -> pd.DataFrame:
    from test_reproduction import _summary

    s = _summary().drop(columns=["start"])
    s = s.assign(
        search_starts=16,
        search_best_found_by=3,
        active_bounds="alpha_max",
        artificial_bounds_active="",
        on_artificial_bound=False,
        flown_through=False,
    )
    for (name, column), value in (changes or {}).items():
        s.loc[s["name"] == name, column] = value
    return s


def test_the_report_says_on_which_basis_an_ordering_holds(tmp_path: Path):
    from test_reproduction import row_of, verdict

    # pm_T0p25 at 0.97 above pm_T0p1's 0.95: the T/W sweep holds by construction only
    text = _report(tmp_path, _report_summary({("pm_T0p25", "undershoot"): 0.97}))
    cells = row_of(text, "orderings.point_mass_thrust")
    assert verdict(text, "orderings.point_mass_thrust") == "reproduced"
    assert cells[4].startswith("by construction: T/W 0.1, 0.25: undershoot 0.95, 0.97 l")
    assert "case pm_T0p25's search missed the optimum of pm_T0p1" in cells[4]
    assert "by construction only" in cells[8]
    # a comparison of different models holds by search (morphing 0.63 < conventional 1.36)
    assert row_of(text, "summary.morphing_tighter")[4].startswith("by search: T/W 0.1: morphing 0.63")
    # a claim that fails has no basis (point mass 0.95 above morphing 0.63)
    assert verdict(text, "orderings.point_mass_morphing_conventional") == "differs"
    assert row_of(text, "orderings.point_mass_morphing_conventional")[4].startswith("T/W 0.1: 0.95, 0.63, 1.36 l")
    # the per-case table: "m / K" of the search, the active bounds, no flag
    line = next(ln for ln in text.splitlines() if ln.startswith("| pm_T0p1 |"))
    assert "| 3 / 16 | alpha_max | — |" in line


def test_the_report_does_not_count_a_case_on_an_artificial_bound(tmp_path: Path):
    from test_reproduction import row_of, verdict

    flagged = {("conv_T0p1", "on_artificial_bound"): True, ("conv_T0p1", "artificial_bounds_active"): "t_final_max"}
    text = _report(tmp_path, _report_summary(flagged))
    for rid in ("summary.conventional_larger_than_point_mass", "summary.morphing_tighter"):
        assert verdict(text, rid) == "not computed", rid
        assert "not counted: conv_T0p1 on t_final_max" in row_of(text, rid)[8], rid
    # the orderings claim comparing the three models at T/W 0.1 needs it too
    assert verdict(text, "orderings.point_mass_morphing_conventional") == "not computed"
    assert "conv_T0p1 on t_final_max" in row_of(text, "orderings.point_mass_morphing_conventional")[8]
    # a claim over every case leaves it out and says so
    extents = row_of(text, "summary.extents_order_one")
    assert verdict(text, "summary.extents_order_one") == "reproduced"
    assert "of 4 solved cases" in extents[4] and "conv_T0p1 on t_final_max" in extents[4]
    line = next(ln for ln in text.splitlines() if ln.startswith("| conv_T0p1 |"))
    assert "on t_final_max: not counted" in line


# ---------------------------------------------------------------------------- the spread figure


def _search_table() -> tuple[pd.DataFrame, dict[str, object]]:
    """A search of 6 design starts (one failed without an undershoot, one failed with one) refined
    at 3, and 2 hops from the best, one improving on it."""
    rows = []

    def add(start, source, stage, parent, success, J, reaches=False):
        rows.append(
            {
                "start": start,
                "source": source,
                "batch": -1 if source == "hop" else start // 3,
                "stage": stage,
                "parent": parent,
                "success": success,
                "status": "Solve_Succeeded" if success else "Infeasible_Problem_Detected",
                "undershoot": J,
                "dive_altitude": 0.1,
                "objective": J,
                "start_speed": 2.0,
                "climb_time": 3.0,
                "iterations": 50,
                "active_bounds": "",
                "reaches_best": reaches,
                "u_0": np.nan if source == "hop" else start / 6,
                "u_1": np.nan if source == "hop" else 1 - start / 6,
            }
        )

    for start, J in enumerate([1.30, 1.02, 1.55, 1.10]):
        add(start, "design", "coarse", -1, True, J)
    add(4, "design", "coarse", -1, False, np.nan)
    add(5, "design", "coarse", -1, False, 2.5)
    for start, J in ((1, 1.0004), (3, 1.08), (0, 1.2)):
        add(start, "design", "fine", start, True, J, reaches=J < 1.0003 + 1e-3)
    add(6, "hop", "fine", 1, True, 1.0003, reaches=True)
    add(7, "hop", "fine", 6, True, 1.4)
    # as perchpipe's search records it: starts and best_found_by count the design's starts, not the hops
    search = {"starts": 6, "solved": 4, "best_found_by": 1, "tolerance": 1e-3, "hops": 2, "hops_improved": 1}
    return pd.DataFrame(rows), search


def _line(fig, gid: str):
    (line,) = [a for ax in fig.axes for a in ax.get_lines() if a.get_gid() == gid]
    return np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)


def test_spread_figure_draws_each_stage_sorted_with_the_hops_and_failures_apart(tmp_path: Path):
    from perchpipe.report.figures.search import search_spread_figure
    from perchpipe.report.figures.style import plt
    from perchpipe.stages import search_figures

    table, search = _search_table()
    fig = search_spread_figure(table, "pm_case", search)
    # coarse, sorted by hand: 1.02 (start 1), 1.10 (3), 1.30 (0), 1.55 (2); the failures at ranks 5 and 6
    x, y = _line(fig, "coarse:design")
    assert x.tolist() == [1, 2, 3, 4] and y.tolist() == [1.02, 1.10, 1.30, 1.55]
    # the failure at 2.5 is clipped to the top of the successful solves' range, 1.0003 .. 1.55 padded by
    # 5 %; the one without an undershoot is not drawn
    x, y = _line(fig, "coarse:failed")
    top = 1.55 + 0.05 * (1.55 - 1.0003)
    assert x.tolist() == [5] and y.tolist() == [pytest.approx(top)] and fig.axes[0].get_ylim()[1] == pytest.approx(top)
    # fine: 1.0003 (hop), 1.0004, 1.08, 1.2, 1.4 (hop)
    assert [v.tolist() for v in _line(fig, "fine:design")] == [[2, 3, 4], [1.0004, 1.08, 1.2]]
    assert [v.tolist() for v in _line(fig, "fine:hop")] == [[1, 5], [1.0003, 1.4]]
    # the best is the least fine undershoot; the gap panel is the distance above it, floored
    assert _line(fig, "best")[1].tolist() == [1.0003, 1.0003]
    gap = _line(fig, "gap:fine:hop")[1]
    assert gap[0] == pytest.approx(1e-6) and gap[1] == pytest.approx(0.3997)
    assert _line(fig, "gap:fine:design")[1][0] == pytest.approx(1e-4)
    assert "pm_case: best found by 1 of 6 starts" == fig._suptitle.get_text()
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "coarse: failed (2, 1 without an undershoot)" in labels
    plt.close(fig)
    # the stage: read the table artifact, write the PNG
    path, png = tmp_path / "pm_case.parquet", tmp_path / "figures" / "search" / "pm_case.png"
    write_parquet(
        table, path, artifact="trajectories/search", config_slice={}, extra={"search": search, "dimensions": ["a", "b"]}
    )
    search_figures.run(table=str(path), output=str(png), log=str(tmp_path / "log.txt"))
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(ValueError, match="lacks the columns"):
        write_parquet(table.drop(columns=["stage"]), path, artifact="trajectories/search", config_slice={}, extra={})
        search_figures.run(table=str(path), output=str(png))


# ---------------------------------------------------------------------------- the search benchmark


def _bench():
    import importlib.util

    spec = importlib.util.spec_from_file_location("bench_search", ROOT / "bench" / "search.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # a dataclass resolves its module by name
    spec.loader.exec_module(module)
    return module


def test_search_benchmark_statistics_by_hand(tmp_path: Path, capsys):
    bench = _bench()
    table, search = _search_table()
    # solve times: coarse 1 s each (6), fine 3 s each (3), hops 2 s each (2): 19 s in all for 6 + 2
    # starts; the first solve at the best is the fine solve of start 1 (row 7): 6 + 3 = 9 s to the best
    per_stage = {"coarse": 1.0, "fine": 3.0}
    rows = [
        {"start": int(r.start), "stage": r.stage, "wall_time_s": 2.0 if r.source == "hop" else per_stage[r.stage]}
        for r in table.itertuples()
    ]
    results = tmp_path / "results"
    for name, scale in (("point_mass_T0p1_a60_vf0p1", 1.0), ("point_mass_T0_a60_vf0p1", 2.0), ("morphing_x", None)):
        write_parquet(
            table,
            results / "trajectories" / "search" / f"{name}.parquet",
            artifact="trajectories/search",
            config_slice={},
            extra={"search": search, "dimensions": ["a", "b"]},
        )
        if scale is not None:  # the timings file lists the rows in another order than the table
            timed = [r | {"wall_time_s": r["wall_time_s"] * scale} for r in reversed(rows)]
            # the first as the brief names it, the second where the gather job writes it
            path = results / "timings" / "trajectories" / ("search" if scale == 1.0 else "") / f"{name}.json"
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps({"case": name, "rows": timed, "case_wall_time_s": 99.0}))
    # the timings of the batch jobs alone (no gather file): the hops are untimed
    batch = results / "timings" / "trajectories" / "search" / "morphing_y" / "batch0.json"
    batch.parent.mkdir(parents=True, exist_ok=True)
    batch.write_text(json.dumps({"case": "morphing_y", "batch": 0, "rows": rows[:9]}))
    assert [t for t in bench.case_timings(results, "morphing_y")["rows"]] == rows[:9]
    assert bench.case_timings(results, "morphing_x") is None
    cases = {c.name: c for c in bench.load_cases(results)}
    s = bench.case_stats(cases["point_mass_T0p1_a60_vf0p1"])
    assert s["solve_time_s"] == pytest.approx(19.0) and s["time_to_best_s"] == pytest.approx(9.0)
    assert s["starts_per_s"] == pytest.approx(8 / 19) and s["time_to_best_share"] == pytest.approx(9 / 19)
    # of the 6 design starts only start 1 reaches the best (hop 6 does too, but a hop is no design start)
    assert s["reach_fraction"] == pytest.approx(1 / 6) and s["starts"] == 6 and s["hops"] == 2
    m = bench.class_medians(list(cases.values()))
    assert m["point_mass"]["cases"] == 2
    assert m["point_mass"]["starts_per_s"] == pytest.approx((8 / 19 + 8 / 38) / 2)
    assert m["point_mass"]["time_to_best_s"] == pytest.approx((9 + 18) / 2)
    assert np.isnan(m["morphing"]["time_to_best_s"]) and m["morphing"]["reach_fraction"] == pytest.approx(1 / 6)
    assert bench.main(["--results", str(results)]) == 0
    out = capsys.readouterr().out
    assert "no timings file for: morphing_x" in out
    assert any(line.startswith("point_mass") and " 2 " in line for line in out.splitlines())


def test_search_benchmark_study_copy_leaves_out_what_a_run_creates(tmp_path: Path, capsys):
    bench = _bench()
    bench._copy_tree(tmp_path / "repo")
    top = {p.name for p in (tmp_path / "repo").iterdir()}
    assert {"Snakefile", "workflow", "src", "config", "profiles"} <= top
    assert not top & {".git", ".venv", "results", ".snakemake"}
    assert not list((tmp_path / "repo").rglob("__pycache__"))
    # with no study run, the morphing solve is reported as not timed, with what is missing
    assert np.isnan(bench.bench_morphing_solve(results=tmp_path / "results"))
    out = capsys.readouterr().out
    assert "not timed:" in out and "batch0.parquet is missing: run the study first" in out
