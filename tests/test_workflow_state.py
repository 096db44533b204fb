"""perchpipe.tools.workflow_state: what --summary hides, read from a workflow directory and a dry run."""

from __future__ import annotations

import base64
from pathlib import Path

from perchpipe.tools import workflow_state as ws

DRY_RUN = """\
Building DAG of jobs...
Job stats:
job               count
--------------  -------
airfoil_polars        1
trajectory            1
total                 2


[Wed Dec 16 15:43:17 2026]
localrule airfoil_polars:
    output: results/polars/wing_tip.parquet
    log: results/logs/airfoil_polars/wing_tip.log
    jobid: 4
    reason: Missing output files: results/polars/wing_tip.parquet
    wildcards: airfoil=wing_tip
    resources: tmpdir=/tmp

[Wed Dec 16 15:43:17 2026]
rule trajectory_search:
    input: results/aero/wingbody.parquet, results/aero/tail.parquet
    output: results/trajectories/search/a/batch0.parquet, results/timings/trajectories/search/a/batch0.json
    jobid: 9
    reason: Missing output files: results/trajectories/search/a/batch0.parquet; \
Input files updated by another job: results/aero/wingbody.parquet
    wildcards: case=a
"""


def test_parse_dry_run_and_the_first_round_of_a_recovery() -> None:
    jobs = ws.parse_dry_run(DRY_RUN)
    assert [(j.rule, j.outputs) for j in jobs] == [
        ("airfoil_polars", ("results/polars/wing_tip.parquet",)),
        (
            "trajectory_search",
            ("results/trajectories/search/a/batch0.parquet", "results/timings/trajectories/search/a/batch0.json"),
        ),
    ]
    assert [j.waits_for_another_job for j in jobs] == [False, True]
    targets = [
        "results/trajectories/search/a/batch0.parquet",
        "results/polars/wing_tip.parquet",
        "results/not/planned.parquet",
    ]
    assert ws.independent_targets(jobs, targets) == ["results/polars/wing_tip.parquet"]


def test_summary_states_and_recovery_targets(tmp_path: Path) -> None:
    text = (
        "output_file\tdate\trule\tlog-file(s)\tstatus\tplan\n"
        "results/a.parquet\t-\tr\tresults/logs/a.log\tmissing\tno update\n"
        "results/b.parquet\t-\tr\t-\tmissing\tupdate pending\n"
        "results/c.parquet\tMon\tr\t-\tok\tno update\n"
        "results/d.parquet\tMon\tr\t-\tparams changed\tupdate pending\n"
    )
    rows = ws.parse_summary(text)
    assert [r.state for r in rows] == ["lost", "missing", "up to date", "pending"]
    assert rows[0].log_files == ("results/logs/a.log",)
    marker = tmp_path / ".snakemake" / "incomplete" / base64.urlsafe_b64encode(b"results/c.parquet").decode()
    marker.parent.mkdir(parents=True)
    marker.write_text("{}")
    state = ws.inspect(tmp_path, rows)
    assert state.incomplete == ("results/c.parquet",) and not state.up_to_date
    assert [r.output_file for r in state.lost] == ["results/a.parquet"]
    assert ws.recovery_targets(state) == ["results/a.parquet", "results/b.parquet", "results/c.parquet"]


def test_long_incomplete_markers_are_split_into_at_directories(tmp_path: Path) -> None:
    """Snakemake splits a marker name longer than a file name may be into '@'-prefixed parts."""
    path = "results/trajectories/" + "x" * 300 + ".parquet"
    encoded = base64.urlsafe_b64encode(path.encode()).decode()
    parts = [encoded[i : i + 254] for i in range(0, len(encoded), 254)]
    marker = tmp_path / ".snakemake" / "incomplete" / Path(*["@" + p for p in parts[:-1]], parts[-1])
    marker.parent.mkdir(parents=True)
    marker.write_text("{}")
    assert ws.incomplete_outputs(tmp_path) == [path]


def test_temporary_and_untracked_files(tmp_path: Path) -> None:
    results = tmp_path / "results"
    (results / "logs").mkdir(parents=True)
    (results / "logs" / "x.log").write_text("")
    (results / "a.parquet").write_text("")
    (results / ".a.parquet.x1y2.tmp.parquet").write_text("")
    (results / "old.parquet").write_text("")
    (results / "report.html").write_text("")
    rows = [ws.SummaryRow("results/a.parquet", "r", "ok", "no update")]
    assert ws.leftover_temporary_files(tmp_path) == ["results/.a.parquet.x1y2.tmp.parquet"]
    assert ws.untracked_results(tmp_path, rows) == ["results/old.parquet"]
