"""The workflow on a real Slurm cluster, through profiles/slurm (snakemake-executor-plugin-slurm).

Needs a cluster: `sbatch` on PATH and `sinfo` answering with a usable node. Without one the test
is skipped, unless PERCHPIPE_SLURM=1, which turns a missing cluster into a failure (CI starts
one with profiles/slurm/local-cluster.sh before the tests, and sets it).

On the tiny config of tests/test_workflow.py, a small target (the four airfoil polars, both
aero tables from two shards each, the calibration (its two local fits in forked workers on the
job's two CPUs) and the trim sweep: 12 jobs) is built twice, in two copies of
the workflow: once locally and once with every job submitted to Slurm. Checked:

* both give the same Parquet files (frames and provenance records equal);
* a change of one aero.tail value makes Snakemake submit only the jobs that depend on it (the
  two tail shards, the tail table, the calibration and the trim sweep), read from Snakemake's log ("Job N has
  been submitted with SLURM jobid J") and from Slurm's own job list (squeue, whose comment
  field names the rule; no sacct, which needs an accounting database), and the results again
  equal the local ones;
* a second cluster run submits nothing.
"""

from __future__ import annotations

import importlib.util
import os
import re
import shutil
import subprocess
from collections import Counter
from pathlib import Path

import pandas as pd
import pytest
from test_workflow import (
    AERO_SHARDS,
    AERO_TABLES,
    NOTHING_TO_DO,
    POLARS,
    TINY_CONFIG,
    _copy_workflow,
    _write_config,
    pending,
    smk,
)

from perchpipe.tools.io import read_parquet

pytestmark = pytest.mark.e2e

TRIM = {"results/trim/sweep.parquet", "results/trim/maneuvers.parquet"}
# the trim sweep flies the calibrated aircraft (issue 18)
CALIBRATION = {"results/calibration/parameters.parquet", "results/calibration/targets.parquet"}
# the target: everything up to the trim sweep (rule trim_sweep makes both TRIM files)
TARGET = "results/trim/sweep.parquet"
OUTPUTS = (
    set(POLARS.values())
    | AERO_SHARDS["wingbody"]
    | AERO_SHARDS["tail"]
    | set(AERO_TABLES.values())
    | CALIBRATION
    | TRIM
)
# A finer tail elevator grid: only the tail table and what reads it.
TAIL_EDIT = {
    **TINY_CONFIG,
    "aero": {
        **TINY_CONFIG["aero"],
        "tail": {**TINY_CONFIG["aero"]["tail"], "elevator_deg": {"start": -10.0, "stop": 10.0, "step": 5.0}},
    },
}
TAIL_DEPENDENTS = AERO_SHARDS["tail"] | {AERO_TABLES["tail"]} | CALIBRATION | TRIM
TAIL_JOBS = Counter({"aero_table_shard": 2, "aero_table_gather": 1, "calibration": 1, "trim_sweep": 1})

# The cluster run, as the README gives it (profiles/default still applies as the workflow
# profile, with the same rerun triggers). The plugin's first status check
# comes 3 s after a submission instead of 40 s (the jobs here take seconds); MinJobAge of the
# local cluster (600 s) is far above the plugin's 3 x 3 s threshold for squeue status checks.
SLURM_ARGS = ("--profile", "profiles/slurm", "--slurm-init-seconds-before-status-checks", "3")
SUBMITTED = re.compile(r"Job (\d+) has been submitted with SLURM jobid (\d+)")
RULE_BLOCK = re.compile(r"^(?:local)?rule (\w+):\n(?:    .*\n)*?    jobid: (\d+)$", re.MULTILINE)
# provenance keys that may legitimately differ between two runs
VOLATILE = re.compile(r"time|wall|elapsed|host|date", re.IGNORECASE)


def _cluster_problem() -> str | None:
    """Why no Slurm cluster can take jobs here (None: one can)."""
    if importlib.util.find_spec("snakemake_executor_plugin_slurm") is None:
        return "snakemake-executor-plugin-slurm is not installed"
    if shutil.which("sbatch") is None:
        return "sbatch is not on PATH"
    try:
        proc = subprocess.run(["sinfo", "--noheader", "--format=%t"], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"sinfo did not answer: {exc}"
    if proc.returncode != 0:
        return f"sinfo failed: {proc.stderr.strip()}"
    states = {s.strip().rstrip("*~#$@") for s in proc.stdout.split()}
    if not states & {"idle", "mix", "alloc", "comp"}:
        return f"no Slurm node can take jobs (node states: {sorted(states) or 'none'})"
    return None


@pytest.fixture(scope="module")
def cluster() -> None:
    problem = _cluster_problem()
    if problem is None:
        return
    hint = "start a local one with `profiles/slurm/local-cluster.sh start`"
    if os.environ.get("PERCHPIPE_SLURM") == "1":
        pytest.fail(f"PERCHPIPE_SLURM=1 but no Slurm cluster: {problem} ({hint})")
    pytest.skip(f"no Slurm cluster: {problem} ({hint}; PERCHPIPE_SLURM=1 makes this a failure)")


def _plain(value: object) -> object:
    """A provenance record without the keys that name times or hosts."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items() if not VOLATILE.search(k)}
    if isinstance(value, list):
        return [_plain(v) for v in value]
    return value


def assert_same_results(local: Path, cluster_wd: Path, outputs: set[str]) -> None:
    for rel in sorted(outputs):
        df_local, meta_local = read_parquet(local / rel)
        df_cluster, meta_cluster = read_parquet(cluster_wd / rel)
        pd.testing.assert_frame_equal(df_local, df_cluster, obj=rel)
        assert meta_local["config"] == meta_cluster["config"], rel
        assert _plain(meta_local) == _plain(meta_cluster), rel


def submitted_rules(proc: subprocess.CompletedProcess[str]) -> tuple[Counter[str], list[str]]:
    """Rules of the jobs this cluster run submitted, from Snakemake's log, and their Slurm ids."""
    out = proc.stdout + proc.stderr
    rule_of = {int(jobid): rule for rule, jobid in RULE_BLOCK.findall(out)}
    submitted = SUBMITTED.findall(out)
    assert all(int(job) in rule_of for job, _ in submitted), out
    return Counter(rule_of[int(job)] for job, _ in submitted), [slurm_id for _, slurm_id in submitted]


def slurm_rules(slurm_ids: list[str]) -> Counter[str]:
    """Rules of the given Slurm jobs from Slurm's own record (squeue lists finished jobs for
    MinJobAge seconds; the plugin puts rule_<name>[_wildcards_...] in each job's comment)."""
    proc = subprocess.run(
        ["squeue", "--noheader", "--states=all", f"--jobs={','.join(slurm_ids)}", "--format=%i|%T|%k"],
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    )
    rows = [line.split("|", 2) for line in proc.stdout.splitlines() if line.strip()]
    assert {row[0] for row in rows} == set(slurm_ids), proc.stdout
    assert {row[1] for row in rows} == {"COMPLETED"}, proc.stdout
    return Counter(re.match(r"rule_(.+?)(?:_wildcards_.*)?$", row[2]).group(1) for row in rows)


def targeted_pending(workdir: Path) -> set[str]:
    return pending(workdir) & OUTPUTS


def test_cluster_run_matches_local_and_reruns_only_dependents(cluster: None, tmp_path: Path) -> None:
    local = _copy_workflow(tmp_path / "local", TINY_CONFIG)
    remote = _copy_workflow(tmp_path / "slurm", TINY_CONFIG)
    smk(local, "-j2", TARGET)

    proc = smk(remote, *SLURM_ARGS, TARGET)
    rules, slurm_ids = submitted_rules(proc)
    assert rules == Counter(
        {"airfoil_polars": 4, "aero_table_shard": 4, "aero_table_gather": 2, "calibration": 1, "trim_sweep": 1}
    )
    assert slurm_rules(slurm_ids) == rules
    assert_same_results(local, remote, OUTPUTS)
    # the two trees agree on what is up to date (same rerun triggers in both profiles)
    assert targeted_pending(remote) == set()

    # one aero.tail value: only the tail shards, the tail table and the trim sweep are submitted
    for wd in (local, remote):
        _write_config(wd, TAIL_EDIT)
    assert targeted_pending(remote) == TAIL_DEPENDENTS
    before = {rel: (remote / rel).stat().st_mtime_ns for rel in OUTPUTS}
    proc = smk(remote, *SLURM_ARGS, TARGET)
    rules, slurm_ids = submitted_rules(proc)
    assert rules == TAIL_JOBS
    assert slurm_rules(slurm_ids) == TAIL_JOBS
    remade = {rel for rel in OUTPUTS if (remote / rel).stat().st_mtime_ns != before[rel]}
    assert remade == TAIL_DEPENDENTS
    smk(local, "-j2", TARGET)
    assert_same_results(local, remote, OUTPUTS)
    tail, _ = read_parquet(remote / AERO_TABLES["tail"])
    assert sorted(tail["elevator_deg"].unique()) == [-10.0, -5.0, 0.0, 5.0, 10.0]

    # up to date: a second cluster run submits nothing
    proc = smk(remote, *SLURM_ARGS, TARGET)
    assert NOTHING_TO_DO in proc.stdout + proc.stderr
    assert not SUBMITTED.search(proc.stdout + proc.stderr)
