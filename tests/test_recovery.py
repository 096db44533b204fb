"""End to end: bad input stops the workflow before any job; a kill or a lost file is recovered
without rerunning the study (issue 16, items 1, 5 and 6).

Uses the tiny workflow of tests/test_workflow.py (its session-scoped build). Each test leaves
the build as it found it.
"""

from __future__ import annotations

import hashlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from test_workflow import (  # noqa: F401  (fixtures)
    TINY_CONFIG,
    _copy_workflow,
    _write_config,
    assert_fails_before_any_job,
    assert_nothing_to_do,
    built,
    dry_run_jobs,
    smk,
    workdir,
)

pytestmark = pytest.mark.e2e

SEARCH_BATCH = "results/trajectories/search/conventional_T0p1_a60_vf0p3_stable/batch0.parquet"
WING_TIP = "results/polars/wing_tip.parquet"


def perchpipe(directory: Path, command: str, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "perchpipe.tools.cli", command, "-d", str(directory), *args],
        capture_output=True,
        text=True,
        stdin=subprocess.DEVNULL,
        timeout=900,
        env=dict(os.environ, MPLBACKEND="Agg"),
    )


def _artifacts(directory: Path) -> list[Path]:
    """Every file under results/ but the logs and the timing records (run-dependent by design,
    read by nothing)."""
    return [
        p
        for p in sorted((directory / "results").rglob("*"))
        if p.is_file() and not {"logs", "timings"} & set(p.relative_to(directory).parts)
    ]


def digests(directory: Path) -> dict[str, str]:
    return {str(p.relative_to(directory)): hashlib.md5(p.read_bytes()).hexdigest() for p in _artifacts(directory)}


def mtimes(directory: Path) -> dict[str, int]:
    return {str(p.relative_to(directory)): p.stat().st_mtime_ns for p in _artifacts(directory)}


# ---------------------------------------------------------------------------- bad input, before any job


def test_a_missing_polar_file_fails_before_any_job_even_when_its_polar_exists(built: Path) -> None:
    """Snakemake ignores a missing input whose output exists ("Nothing to be done")."""
    plate = {"source": "file", "path": "resources/polars/thin_plate_sample.csv"}
    config = {**TINY_CONFIG, "airfoils": {**TINY_CONFIG["airfoils"], "plate": plate}}
    try:
        _write_config(built, config)
        smk(built, "-j1", "results/polars/plate.parquet")
        missing = {**plate, "path": "resources/polars/moved_away.csv"}
        _write_config(built, {**config, "airfoils": {**config["airfoils"], "plate": missing}})
        for args in (("-n",), ("-n", "results/polars/plate.parquet")):
            proc = smk(built, *args, check=False)
            out = proc.stdout + proc.stderr
            assert proc.returncode != 0, out
            assert "config airfoils.plate.path: resources/polars/moved_away.csv: no such file" in out, out
        status = perchpipe(built, "status")
        assert status.returncode == 1 and "airfoils.plate.path" in status.stderr, status.stderr
    finally:
        _write_config(built, TINY_CONFIG)
        for rel in ("results/polars/plate.parquet", "results/logs/airfoil_polars/plate.log"):
            (built / rel).unlink(missing_ok=True)
    assert_nothing_to_do(built)


@pytest.mark.parametrize(
    ("edit", "words"),
    [
        (lambda text: text + "seed: 7\n", ["config/config.yaml:", "duplicate key 'seed' (first defined on line 1)"]),
        (
            lambda text: text.replace("shards: 2", "shards: 2.0"),
            ["config aero.tail.shards: 2.0 is not of type 'integer'", "config aero.wingbody.shards: 2.0"],
        ),
        (
            lambda text: text.replace("seed: 20260101", "seed: [20260101"),
            ["config/config.yaml:2:", "YAML syntax error"],
        ),
        (lambda text: text.replace("name: sd7037", "name: sd7073"), ["config airfoils.wing_tip.name: 'sd7073'"]),
        (
            lambda text: text.replace("aircraft: config/aircraft/ares_c.yaml", "aircraft: config/aircraft/ares.yaml"),
            ["config aircraft: config/aircraft/ares.yaml: no such file"],
        ),
    ],
)
def test_bad_config_text_fails_before_any_job(tmp_path: Path, edit, words: list[str]) -> None:
    wd = _copy_workflow(tmp_path / "bad", TINY_CONFIG)
    config = wd / "config" / "config.yaml"
    config.write_text(edit(config.read_text()))
    assert_fails_before_any_job(wd, words)


@pytest.mark.parametrize(
    ("old", "new", "words"),
    [
        ("  span_m: 2.0 ", "  span_m: 2.0\n  span_m: 2.5 ", ["config/aircraft/ares_c.yaml:", "duplicate key 'span_m'"]),
        ("gravity_mps2: 9.80665", "gravity_mps2: -9.8", ["config/aircraft/ares_c.yaml: gravity_mps2: -9.8"]),
        (
            "  elevator_deg: [-20.0, 20.0]",
            "  elevator_deg: wide",
            ["config/aircraft/ares_c.yaml: limits.elevator_deg: 'wide' is not of type 'array'"],
        ),
    ],
)
def test_bad_aircraft_file_fails_before_any_job(tmp_path: Path, old: str, new: str, words: list[str]) -> None:
    wd = _copy_workflow(tmp_path / "bad", TINY_CONFIG)
    aircraft = wd / "config" / "aircraft" / "ares_c.yaml"
    text = aircraft.read_text()
    assert text.count(old) == 1, old
    aircraft.write_text(text.replace(old, new))
    assert_fails_before_any_job(wd, words)


# ---------------------------------------------------------------------------- recovery


def test_recover_rebuilds_lost_files_alone_and_byte_identical(built: Path) -> None:
    before, times = digests(built), mtimes(built)
    (built / SEARCH_BATCH).unlink()  # an intermediate: Snakemake would not rebuild it
    assert "Nothing to be done" in smk(built, "-n").stdout
    status = perchpipe(built, "status")
    assert status.returncode == 0, status.stderr
    assert f"lost        {SEARCH_BATCH}" in status.stdout
    assert "1 output(s) lost" in status.stdout.strip().splitlines()[-1]
    (built / WING_TIP).unlink()  # a target of rule all
    status = perchpipe(built, "status")
    assert f"missing     {WING_TIP}" in status.stdout and "perchpipe recover" in status.stdout.strip().splitlines()[-1]
    planned = dry_run_jobs(built)  # what a plain run would do: everything downstream of the polar
    assert planned.get("trajectory", 0) > 0 and sum(planned.values()) > 20, planned

    proc = perchpipe(built, "recover", "-j2")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    # upstream first: the search batch waits for the aero tables, which wait for the polar
    assert f"round 1: rebuilding by themselves: 1 output(s): {WING_TIP}\n" in proc.stdout, proc.stdout
    assert f"round 2: rebuilding by themselves: 1 output(s): {SEARCH_BATCH}\n" in proc.stdout
    assert proc.stdout.strip().splitlines()[-1].startswith("verdict: up to date"), proc.stdout
    after = digests(built)
    assert after == before, {k for k in before if after.get(k) != before[k]}
    rebuilt = {k for k, t in mtimes(built).items() if t != times.get(k)}
    assert rebuilt == {WING_TIP, SEARCH_BATCH}
    assert_nothing_to_do(built)


def test_a_killed_run_is_reported_and_recovered(built: Path) -> None:
    before = digests(built)
    target = SEARCH_BATCH
    run = subprocess.Popen(
        [sys.executable, "-m", "snakemake", "-j1", "--forcerun", target, "--", target],
        cwd=built,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        stdin=subprocess.DEVNULL,
        start_new_session=True,
        env=dict(os.environ, MPLBACKEND="Agg"),
    )
    incomplete = built / ".snakemake" / "incomplete"
    deadline = time.time() + 120
    while time.time() < deadline and not (incomplete.is_dir() and any(incomplete.iterdir())):
        time.sleep(0.2)
    time.sleep(1.0)  # the job is running: its output was removed before it started
    os.killpg(run.pid, signal.SIGKILL)
    run.wait()
    assert (built / ".snakemake" / "locks").is_dir() and any((built / ".snakemake" / "locks").iterdir())

    status = perchpipe(built, "status", "--brief")
    assert status.returncode == 0, status.stderr
    assert "incomplete (a killed job's output" in status.stdout and target in status.stdout
    assert "lock (stale: no Snakemake process runs here" in status.stdout
    assert not status.stdout.strip().splitlines()[-1].startswith("verdict: up to date"), status.stdout

    proc = perchpipe(built, "recover", "-j1")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "removed the stale lock" in proc.stdout
    assert proc.stdout.strip().splitlines()[-1].startswith("verdict: up to date"), proc.stdout
    assert digests(built) == before
    assert_nothing_to_do(built)


def test_config_reads_back_unchanged() -> None:
    """The tests above write the tiny config through yaml; it must round-trip (guards the restore)."""
    assert yaml.safe_load(yaml.safe_dump(TINY_CONFIG, sort_keys=False)) == TINY_CONFIG


def test_update_after_a_new_shard_count_reruns_only_the_tables(built: Path) -> None:
    """A plain run after a new shard count reruns everything downstream of the tables, although
    they come back byte-identical; `perchpipe update` goes in rounds and stops there."""
    before, times = digests(built), mtimes(built)
    aero = {**TINY_CONFIG["aero"], "wingbody": {**TINY_CONFIG["aero"]["wingbody"], "shards": 3}}
    try:
        _write_config(built, {**TINY_CONFIG, "aero": aero})
        planned = dry_run_jobs(built)
        assert planned.get("trajectory", 0) > 0, planned  # what a plain run would do
        proc = perchpipe(built, "update", "-j2")
        assert proc.returncode == 0, proc.stdout + proc.stderr
        assert proc.stdout.strip().splitlines()[-1].startswith("verdict: up to date"), proc.stdout
        rebuilt = {k for k, t in mtimes(built).items() if t != times.get(k)}
        assert rebuilt == {f"results/aero/shards/wingbody_{k}-of-3.parquet" for k in (1, 2, 3)} | {
            "results/aero/wingbody.parquet"
        }, rebuilt
        after = digests(built)
        assert all(after[k] == v for k, v in before.items() if "shards" not in k)
        assert_nothing_to_do(built)
    finally:
        _write_config(built, TINY_CONFIG)
        smk(built, "-j2", "results/aero/wingbody.parquet")
        for k in (1, 2, 3):
            (built / f"results/aero/shards/wingbody_{k}-of-3.parquet").unlink(missing_ok=True)
    assert_nothing_to_do(built)
