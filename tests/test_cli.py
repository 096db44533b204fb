"""Tests of the ``perchpipe`` command line (perchpipe.tools.cli): show, wing, status and its errors.

Most tests call :func:`perchpipe.tools.cli.main` in-process (fast, output through capsys); one runs the
installed script in a subprocess. The lifting-line numbers are checked against closed forms
(Prandtl's elliptic wing in its high-aspect-ratio limit, e = 1) and against the library itself.
"""

from __future__ import annotations

import io
import json
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import perchpipe
from perchpipe.aero import geometry, liftingline
from perchpipe.tools.cli import main, parse_summary
from perchpipe.tools.io import read_parquet, write_parquet

CONFIG_SLICE = {"span_m": 2, "aspect_ratio": 10.0, "alpha_deg": [0, 3, 6], "solver": {"m": 101, "M": 101}}


@pytest.fixture
def artifact(tmp_path: Path) -> Path:
    """A small perchpipe artifact with a long solver record in ``extra``."""
    frame = pd.DataFrame(
        {
            "alpha_deg": [0.0, 3.0, 6.0],
            "span_m": [2.0, 2.0, 2.0],
            "CL": [0.0, 0.2642, 0.5284],
            "label": ["a", "b", "c"],
        }
    )
    path = tmp_path / "table.parquet"
    records = [{"case": i, "status": "Solve_Succeeded", "iterations": 10 + i} for i in range(25)]
    write_parquet(
        frame,
        path,
        artifact="test/wing_table",
        config_slice=CONFIG_SLICE,
        extra={"solver_records": records, "units": "SI"},
    )
    return path


def run_main(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def loads_table(stdout: str) -> pd.DataFrame:
    """The per-alpha table `perchpipe wing` prints (after its two header lines)."""
    lines = stdout.splitlines()
    start = next(i for i, line in enumerate(lines) if line.split()[:2] == ["alpha_deg", "CL"])
    rows = [line for line in lines[start:] if line.strip() and not line.startswith("wrote ")]
    return pd.read_csv(io.StringIO("\n".join(rows)), sep=r"\s+")


def assert_one_line_error(code: int, out: str, err: str) -> None:
    assert code != 0
    assert "Traceback" not in out + err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("perchpipe: error: "), err


# ---------------------------------------------------------------------------- show


def test_show_prints_schema_metadata_and_rows(capsys, artifact: Path) -> None:
    code, out, err = run_main(capsys, "show", str(artifact), "--rows", "2")
    assert code == 0, err
    for column, dtype in (("alpha_deg", "float64"), ("span_m", "float64"), ("CL", "float64")):
        assert any(line.split() == [column, dtype] for line in out.splitlines()), out
    assert "test/wing_table" in out
    assert f"perchpipe version  {perchpipe.__version__}" in out
    # the config slice, in canonical form, as indented YAML
    assert "config slice:" in out
    assert "  span_m: 2.0" in out and "  alpha_deg: [0.0, 3.0, 6.0]" in out and "    m: 101.0" in out
    # a long extra record is cut, with a pointer to --json
    assert "... 22 more of 25" in out and "--json" in out
    assert "first 2 of 3 rows:" in out and "0.2642" in out and "0.5284" not in out


def test_show_json_is_complete(capsys, artifact: Path) -> None:
    code, out, _ = run_main(capsys, "show", str(artifact), "--json", "--rows", "3")
    assert code == 0
    doc = json.loads(out)
    assert [c["name"] for c in doc["columns"]] == ["alpha_deg", "span_m", "CL", "label"]
    assert doc["rows"] == 3 and len(doc["head"]) == 3 and doc["head"][1]["CL"] == 0.2642
    meta = doc["metadata"]
    assert meta["artifact"] == "test/wing_table"
    assert meta["perchpipe_version"] == perchpipe.__version__
    assert meta["config"]["solver"] == {"M": 101.0, "m": 101.0}
    assert len(meta["extra"]["solver_records"]) == 25  # nothing cut in JSON
    assert doc["code_hash"] is None  # not stored, and no Snakemake record in tmp_path


def test_show_code_hash_from_snakemake_record(capsys, artifact: Path) -> None:
    """Without one in the artifact, the code hash comes from Snakemake's job record of the file."""
    import base64

    record = artifact.parent / ".snakemake" / "metadata" / base64.urlsafe_b64encode(artifact.name.encode()).decode()
    record.parent.mkdir(parents=True)
    record.write_text(
        json.dumps(
            {"rule": "wing_study", "params": ["'0123456789abcdef'", "{'m': 101.0}"], "endtime": time.time() + 60}
        )
    )
    code, out, _ = run_main(capsys, "show", str(artifact), "--rows", "0")
    assert code == 0
    assert "0123456789abcdef" in out and "rule wing_study" in out


# ---------------------------------------------------------------------------- wing


def test_wing_elliptic_matches_prandtl(capsys) -> None:
    """CL = 2π α/(1 + 2/AR) and e = 1 for the elliptic wing with thin-airfoil sections.

    The method is a 3/4-chord (Weissinger) lifting line, which lies below Prandtl's classical
    result at moderate aspect ratio (−3.6 % at AR 10, README "Validation") and tends to it as
    AR grows: at AR 400 (m = M = 1441 resolves the chord) the two agree to 1e-3.
    """
    ar = 400.0
    alphas = [2.0, 5.0]
    code, out, err = run_main(
        capsys,
        "wing",
        "--planform",
        "elliptic",
        "--aspect-ratio",
        "400",
        "--alpha-deg",
        *map(str, alphas),
        "-m",
        "1441",
    )
    assert code == 0, err
    assert "warning" not in err  # resolved: no ResolutionWarning
    table = loads_table(out)
    prandtl = 2.0 * np.pi * np.radians(alphas) / (1.0 + 2.0 / ar)
    np.testing.assert_allclose(table["CL"], prandtl, rtol=1e-3)
    np.testing.assert_allclose(table["e"], 1.0, rtol=1e-3)


def test_wing_output_agrees_with_library_and_writes_distributions(capsys, tmp_path: Path) -> None:
    """AR 10: printed loads equal liftingline.solve's; the spanwise file reads back."""
    out_file = tmp_path / "out" / "elliptic.parquet"
    code, out, err = run_main(
        capsys, "wing", "--planform", "elliptic", "--alpha-deg", "0", "3", "--output", str(out_file)
    )
    assert code == 0, err
    table = loads_table(out)
    ref = liftingline.solve(geometry.elliptic(2.0, 10.0), np.radians([0.0, 3.0]))
    np.testing.assert_allclose(table["CL"], ref.CL, rtol=1e-5, atol=1e-12)
    np.testing.assert_allclose(table["CDi"].iloc[1], ref.CDi[1], rtol=1e-5)
    np.testing.assert_allclose(table["e"].iloc[1], 1.0, rtol=2e-3)  # e = 1 within 0.2 % (README)
    assert math.isnan(table["e"].iloc[0])  # no lift, no induced drag: e undefined

    frame, meta = read_parquet(out_file)
    assert {
        "alpha_deg",
        "y_m",
        "chord_m",
        "cl",
        "circulation_m2ps",
        "downwash_deg",
        "alpha_eff_deg",
        "lift_per_span_Npm",
        "drag_per_span_Npm",
    } <= set(frame.columns)
    assert len(frame) == 2 * 101
    assert meta["config"]["planform"] == "elliptic" and meta["config"]["alpha_deg"] == [0.0, 3.0]
    at3 = frame[frame["alpha_deg"] == 3.0]
    np.testing.assert_allclose(at3["cl"], ref.cl[1])
    np.testing.assert_allclose(at3["circulation_m2ps"], ref.gamma[1])  # U = 1 m/s
    assert list(out_file.parent.iterdir()) == [out_file]  # atomic: no temporary file left


def test_wing_yaml_with_cli_override_gull_table_1_1(capsys, tmp_path: Path) -> None:
    """A --yaml file with a flag overriding it; a = 0 reproduces Table 1.1's lift 0.0645 N (1 %)."""
    spec = tmp_path / "wing.yaml"
    spec.write_text("planform: gull\ngull_a: 0.0\nalpha_deg: [1, 2]\nspan_m: 2.0\naspect_ratio: 10\n")
    csv = tmp_path / "dist.csv"
    code, out, err = run_main(capsys, "wing", "--yaml", str(spec), "--alpha-deg", "3", "-o", str(csv))
    assert code == 0, err
    table = loads_table(out)
    assert table["alpha_deg"].tolist() == [3.0]
    assert table["lift_N"].iloc[0] == pytest.approx(0.0645, rel=0.01)
    back = pd.read_csv(csv)
    assert len(back) == 101 and "downwash_deg" in back.columns


def test_wing_polar_file(capsys, tmp_path: Path) -> None:
    """--polar: a linear polar cl = 2π α reproduces the thin-airfoil solution."""
    alpha = np.arange(-10.0, 10.5, 0.5)
    polar = pd.DataFrame(
        {
            "alpha_deg": alpha,
            "flap_deg": 0.0,
            "Re": np.nan,
            "cl": 2 * np.pi * np.radians(alpha),
            "cd": 0.01,
            "cm": 0.0,
            "confidence": np.nan,
        }
    )
    path = tmp_path / "flat.parquet"
    write_parquet(polar, path, artifact="polars/airfoil", config_slice={})
    code, out, err = run_main(
        capsys, "wing", "--planform", "rectangular", "--aspect-ratio", "6", "--alpha-deg", "4", "--polar", str(path)
    )
    assert code == 0, err
    table = loads_table(out)
    ref = liftingline.solve(geometry.rectangular(2.0, 6.0), np.radians(4.0))
    assert table["CDi"].iloc[0] == pytest.approx(ref.CDi, rel=1e-5)  # same circulation
    assert table["CL"].iloc[0] == pytest.approx(ref.CL, rel=1e-3)  # less cd sin(eps) (eq. 30)
    assert table["CD"].iloc[0] > table["CDi"].iloc[0]  # profile drag added
    assert bool(table["converged"].iloc[0])


# ---------------------------------------------------------------------------- status

SNAKEFILE = """\
rule all:
    input: "b.txt", "c.txt"

rule copy_a:
    input: "a.txt"
    output: "b.txt"
    shell: "cp {input} {output}"

rule make_c:
    output: "c.txt"
    shell: "echo c > {output}"
"""


def test_parse_summary() -> None:
    text = (
        "Building DAG of jobs...\noutput_file\tdate\trule\tlog-file(s)\tstatus\tplan\n"
        "b.txt\tMon\tcopy_a\t\tupdated input files\tupdate pending\nc.txt\t-\tmake_c\t\tmissing\tupdate pending\n"
    )
    rows = parse_summary(text)
    assert [(r.output_file, r.rule, r.state) for r in rows] == [
        ("b.txt", "copy_a", "pending"),
        ("c.txt", "make_c", "missing"),
    ]


def test_status_pending_and_up_to_date(capsys, tmp_path: Path) -> None:
    (tmp_path / "Snakefile").write_text(SNAKEFILE)
    (tmp_path / "a.txt").write_text("a\n")
    subprocess.run(
        [sys.executable, "-m", "snakemake", "-c1", "--quiet"],
        cwd=tmp_path,
        check=True,
        capture_output=True,
        stdin=subprocess.DEVNULL,
    )
    code, out, err = run_main(capsys, "status", "--directory", str(tmp_path))
    assert code == 0, err
    assert "up to date  b.txt" in out and "up to date  c.txt" in out
    assert out.strip().splitlines()[-1].startswith("verdict: up to date (2 outputs of 2 rules)")

    (tmp_path / "a.txt").write_text("a, edited\n")
    later = time.time() + 5
    os.utime(tmp_path / "a.txt", (later, later))
    code, out, err = run_main(capsys, "status", "-d", str(tmp_path))
    assert code == 0, err
    assert "rule copy_a (1 output: 1 pending)" in out
    assert "pending     b.txt" in out
    assert "rule make_c (1 output: 1 up to date)" in out
    verdict = out.strip().splitlines()[-1]
    assert verdict.startswith("verdict: 1 of 2 outputs need a run") and "copy_a" in verdict and "make_c" not in verdict


def test_status_without_snakefile(capsys, tmp_path: Path) -> None:
    code, out, err = run_main(capsys, "status", "--directory", str(tmp_path))
    assert_one_line_error(code, out, err)
    assert code == 2 and "no Snakefile" in err


# ---------------------------------------------------------------------------- user mistakes


@pytest.fixture
def mistakes(tmp_path: Path) -> dict[str, list[str]]:
    plain = tmp_path / "plain.parquet"
    pd.DataFrame({"a": [1.0]}).to_parquet(plain)
    text = tmp_path / "text.parquet"
    text.write_text("not parquet\n")
    bad_yaml = tmp_path / "bad.yaml"
    bad_yaml.write_text("planform: elliptic\nspan_m: [1, 2\n")
    unknown_key = tmp_path / "unknown.yaml"
    unknown_key.write_text("planform: elliptic\nwingspan: 2.0\n")
    return {
        "missing file": ["show", str(tmp_path / "nope.parquet")],
        "non-artifact parquet": ["show", str(plain)],
        "text file named .parquet": ["show", str(text)],
        "bad YAML": ["wing", "--yaml", str(bad_yaml)],
        "unknown YAML key": ["wing", "--yaml", str(unknown_key)],
        "unknown planform": ["wing", "--planform", "delta"],
        "option of another planform": ["wing", "--planform", "elliptic", "--taper", "0.5"],
        "bad number": ["wing", "--planform", "elliptic", "--span-m", "two"],
        "non-polar --polar": ["wing", "--planform", "elliptic", "--polar", str(plain)],
    }


@pytest.mark.parametrize(
    "case",
    [
        "missing file",
        "non-artifact parquet",
        "text file named .parquet",
        "bad YAML",
        "unknown YAML key",
        "unknown planform",
        "option of another planform",
        "bad number",
        "non-polar --polar",
    ],
)
def test_user_mistakes_give_one_line(capsys, mistakes: dict[str, list[str]], case: str) -> None:
    code, out, err = run_main(capsys, *mistakes[case])
    assert_one_line_error(code, out, err)
    assert code == 2


def test_version_and_help(capsys) -> None:
    code, out, _ = run_main(capsys, "--version")
    assert code == 0 and out.strip() == f"perchpipe {perchpipe.__version__}"
    for command in ("show", "wing", "status"):
        code, out, _ = run_main(capsys, command, "-h")
        assert code == 0 and out.startswith(f"usage: perchpipe {command}")


def test_installed_script(artifact: Path, tmp_path: Path) -> None:
    """The console script runs: show succeeds, a mistake gives one line and status 2."""
    script = shutil.which("perchpipe")
    command = [script] if script else [sys.executable, "-m", "perchpipe.tools.cli"]
    ok = subprocess.run([*command, "show", str(artifact)], capture_output=True, text=True, stdin=subprocess.DEVNULL)
    assert ok.returncode == 0, ok.stderr
    assert "test/wing_table" in ok.stdout and "alpha_deg" in ok.stdout
    bad = subprocess.run(
        [*command, "show", str(tmp_path / "missing.parquet")], capture_output=True, text=True, stdin=subprocess.DEVNULL
    )
    assert bad.returncode == 2 and bad.stdout == ""
    assert bad.stderr.strip().startswith("perchpipe: error:") and len(bad.stderr.strip().splitlines()) == 1


# ---------------------------------------------------------------------------- status: what a kill leaves; recover

CHAIN = """\
rule all:
    input: "d.txt"

rule copy_a:
    input: "a.txt"
    output: "b.txt"
    shell: "cp {input} {output}"

rule make_d:
    input: "b.txt"
    output: "d.txt"
    shell: "cat {input} > {output}; echo d >> {output}"
"""


def _snakemake(directory: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "snakemake", *args],
        cwd=directory,
        capture_output=True,
        text=True,
        stdin=subprocess.DEVNULL,
    )


@pytest.fixture
def chain(tmp_path: Path) -> Path:
    """a.txt -> b.txt (an intermediate: not a target of rule all) -> d.txt, built."""
    (tmp_path / "Snakefile").write_text(CHAIN)
    (tmp_path / "a.txt").write_text("a\n")
    assert _snakemake(tmp_path, "-c1").returncode == 0
    return tmp_path


def test_status_reports_an_intermediate_missing_from_the_plan(capsys, chain: Path) -> None:
    """Snakemake does not rebuild a lost intermediate whose consumer is up to date, and its
    --summary plan says "no update": status used to call that "up to date"."""
    (chain / "b.txt").unlink()
    assert "Nothing to be done" in _snakemake(chain, "-n").stdout  # Snakemake's own view
    code, out, err = run_main(capsys, "status", "-d", str(chain))
    assert code == 0, err
    assert "lost        b.txt" in out and "the plan does not rebuild it" in out
    verdict = out.strip().splitlines()[-1]
    assert not verdict.startswith("verdict: up to date"), verdict
    assert "1 output(s) lost" in verdict and "perchpipe recover" in verdict


def test_status_reports_incomplete_outputs_stale_locks_and_leftovers(capsys, chain: Path) -> None:
    import base64

    smk = chain / ".snakemake"
    (smk / "incomplete").mkdir(exist_ok=True)
    (smk / "incomplete" / base64.urlsafe_b64encode(b"d.txt").decode()).write_text("{}")
    (smk / "locks").mkdir(exist_ok=True)
    (smk / "locks" / "0.output.lock").write_text("d.txt\n")
    (chain / "results").mkdir()
    (chain / "results" / ".x.parquet.k2j4.tmp.parquet").write_bytes(b"half")
    (chain / "results" / "old_case.parquet").write_bytes(b"stale")
    code, out, err = run_main(capsys, "status", "--brief", "-d", str(chain))
    assert code == 0, err
    assert "incomplete (a killed job's output" in out and "\n  d.txt\n" in out
    assert "lock (stale: no Snakemake process runs here" in out and ".snakemake/locks/0.output.lock" in out
    assert "results/.x.parquet.k2j4.tmp.parquet" in out
    assert "files under results/ that no rule of the plan makes" in out and "results/old_case.parquet" in out
    verdict = out.strip().splitlines()[-1]
    assert "1 incomplete" in verdict and "a stale lock" in verdict and "1 temporary file(s)" in verdict


def test_status_and_recover_see_a_live_run(capsys, chain: Path) -> None:
    (chain / ".snakemake" / "locks").mkdir(exist_ok=True)
    (chain / ".snakemake" / "locks" / "0.input.lock").write_text("a.txt\n")
    live = subprocess.Popen(["bash", "-c", "exec -a snakemake-live sleep 60"], cwd=chain)
    try:
        time.sleep(0.3)
        code, out, _ = run_main(capsys, "status", "--brief", "-d", str(chain))
        assert code == 0 and f"held by a live Snakemake process here (pid {live.pid})" in out
        assert out.strip().splitlines()[-1].startswith("verdict: a Snakemake run is live here")
        code, out, err = run_main(capsys, "recover", "-d", str(chain))
        assert_one_line_error(code, out, err)
        assert code == 2 and "is live" in err and "nothing was changed" in err
        assert (chain / ".snakemake" / "locks" / "0.input.lock").exists()
    finally:
        live.kill()
        live.wait()


def test_recover_rebuilds_only_what_was_lost(capsys, chain: Path) -> None:
    (chain / "b.txt").unlink()
    (chain / ".snakemake" / "locks").mkdir(exist_ok=True)
    (chain / ".snakemake" / "locks" / "0.input.lock").write_text("a.txt\n")
    d_before = (chain / "d.txt").stat().st_mtime_ns
    code, out, err = run_main(capsys, "recover", "-d", str(chain), "-j", "1")
    assert code == 0, err
    assert "removed the stale lock" in out and "round 1: rebuilding by themselves: 1 output(s): b.txt\n" in out
    assert (chain / "b.txt").read_text() == "a\n"
    assert (chain / "d.txt").stat().st_mtime_ns == d_before  # the consumer did not rerun
    assert out.strip().splitlines()[-1].startswith("verdict: up to date")
    assert "Nothing to be done" in _snakemake(chain, "-n").stdout
    code, out, _ = run_main(capsys, "recover", "-d", str(chain))
    assert code == 0 and "nothing lost" in out


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["--alpha-deg", "95"], ["--alpha-deg", "from -20 to 20", "'95'"]),
        (["--gull-a", "5"], ["--gull-a", "from -0.5 to 0.5"]),
        (["-m", "100000"], ["-m/--stations", "from 3 to 2001"]),
        (["-M", "9000"], ["-M/--trapezoid-points", "from 3 to 4001"]),
        (["--twist-deg", "45"], ["--twist-deg", "from -20 to 20"]),
    ],
)
def test_wing_numbers_have_ranges(capsys, argv: list[str], words: list[str]) -> None:
    code, out, err = run_main(capsys, "wing", "--planform", "gull", *argv)
    assert_one_line_error(code, out, err)
    assert code == 2
    for word in words:
        assert word in err


def test_wing_yaml_ranges_and_duplicate_keys(capsys, tmp_path: Path) -> None:
    wide = tmp_path / "wide.yaml"
    wide.write_text("planform: gull\ngull_a: 5\n")
    code, out, err = run_main(capsys, "wing", "--yaml", str(wide))
    assert_one_line_error(code, out, err)
    assert "key 'gull_a'" in err and "from -0.5 to 0.5" in err
    twice = tmp_path / "twice.yaml"
    twice.write_text("planform: gull\ngull_a: 0.1\ngull_a: 0.2\n")
    code, out, err = run_main(capsys, "wing", "--yaml", str(twice))
    assert_one_line_error(code, out, err)
    assert f"{twice}:3: duplicate key 'gull_a' (first defined on line 2)" in err


def test_check_names_the_line_of_a_broken_configfile(capsys, tmp_path: Path) -> None:
    (tmp_path / "Snakefile").write_text(CHAIN)
    extra = tmp_path / "extra.yaml"
    extra.write_text("seed: 1\nseed: 2\n")
    code, out, err = run_main(capsys, "check", "-d", str(tmp_path), "--configfile", str(extra))
    assert_one_line_error(code, out, err)
    assert f"{extra}:2: duplicate key 'seed'" in err


PARAM_CHAIN = CHAIN.replace(
    '''    output: "b.txt"
    shell: "cp {input} {output}"''',
    '''    output: "b.txt"
    params: note=config.get("note", "first")
    shell: "cp {input} {output}"''',
)


def test_update_does_not_rerun_what_comes_back_identical(capsys, tmp_path: Path) -> None:
    """A changed param whose output is byte-identical: a plain run reruns the consumer too,
    `perchpipe update` reruns only the job whose params changed."""
    (tmp_path / "Snakefile").write_text(PARAM_CHAIN)
    (tmp_path / "a.txt").write_text("a\n")
    assert _snakemake(tmp_path, "-c1").returncode == 0
    d_before = (tmp_path / "d.txt").stat().st_mtime_ns
    plain = _snakemake(tmp_path, "-n", "--config", "note=second").stdout
    assert "rule make_d:" in plain  # planned as "updated by another job"
    code, out, err = run_main(capsys, "update", "-d", str(tmp_path), "-j", "1", "--", "--config", "note=second")
    assert code == 0, err
    assert "round 1: jobs out of date by themselves (2 planned): 1 output(s): b.txt" in out
    assert "round 2" not in out
    assert (tmp_path / "d.txt").stat().st_mtime_ns == d_before
    assert "Nothing to be done" in _snakemake(tmp_path, "-n", "--config", "note=second").stdout
    code, out, err = run_main(capsys, "update", "-d", str(tmp_path), "--", "-R", "make_d")
    assert_one_line_error(code, out, err)


def test_check_names_a_missing_configfile(capsys, tmp_path: Path) -> None:
    (tmp_path / "Snakefile").write_text(CHAIN)
    code, out, err = run_main(capsys, "check", "-d", str(tmp_path), "--configfile", str(tmp_path / "nope.yaml"))
    assert_one_line_error(code, out, err)
    assert "--configfile" in err and "nope.yaml: no such file" in err
