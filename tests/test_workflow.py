"""End-to-end test of the Snakemake workflow on a tiny config.

The workflow (Snakefile, workflow/, config/, profiles/ and src/) is copied into a scratch
directory and run through the snakemake CLI of this interpreter. Checked:

* every output is made and reads back with perchpipe.tools.io.read_parquet, carrying its config slice;
* a second run does nothing;
* a change of one config value reruns exactly the jobs that use it (and their dependents);
* touching the sources reruns nothing, a real edit reruns the stages that run that module;
* a config value of the wrong type or out of range fails before any job runs, naming the key.

What would run is read from ``snakemake --summary`` (a tab-separated table whose ``plan`` column
says "update pending" for every output Snakemake would remake) and from the dry-run's message
"Nothing to be done".
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
import yaml

from perchpipe.tools.io import canonical, read_parquet

pytestmark = pytest.mark.e2e

REPO = Path(__file__).resolve().parents[1]
COPIED = ("Snakefile", "workflow", "config", "profiles", "src", "resources")

TINY_CONFIG = {
    "seed": 20260101,
    "wing_study": {
        "span_m": 2.0,
        "aspect_ratio": 10.0,
        "alpha_deg": 3.0,
        "rho_kgpm3": 1.225,
        "speed_mps": 1.0,
        "m": 21,
        "M": 21,
        "table_a": [0.0, 0.1],
        "sweep_a": {"start": 0.0, "stop": 0.2, "num": 3},
        "distribution_a": [0.0, 0.1],
        "twist_max_deg": 5.0,
    },
    "airfoils": {
        "center_body": {"source": "neuralfoil", "name": "mh45", "hinge_x_over_c": 0.75},
        "wing_root": {"source": "neuralfoil", "name": "sd7062", "hinge_x_over_c": 0.75},
        "wing_tip": {"source": "neuralfoil", "name": "sd7037", "hinge_x_over_c": 0.75},
        "tail": {"source": "neuralfoil", "name": "naca0009", "hinge_x_over_c": 0.25},
    },
    "polar_grid": {
        "alpha_deg": {"start": -10.0, "stop": 20.0, "step": 2.0},
        "flap_deg": [-10.0, 0.0, 10.0],
        "reynolds": [1.0e5, 4.0e5],
        "model_size": "large",
        "n_crit": 9.0,
    },
    "aircraft": "config/aircraft/ares_c.yaml",
    "aero": {
        "m": 31,
        "section_alpha_deg": {"start": -10.0, "stop": 20.0, "step": 0.5},
        "wingbody": {
            "alpha_deg": {"start": -5.0, "stop": 15.0, "step": 5.0},
            "incidence_deg": {"start": -10.0, "stop": 0.0, "step": 5.0},
            "flaperon_deg": {"start": -10.0, "stop": 10.0, "step": 10.0},
            "boom_deg": {"start": -15.0, "stop": 45.0, "step": 30.0},
            "shards": 2,
        },
        "tail": {
            "alpha_deg": {"start": -10.0, "stop": 10.0, "step": 5.0},
            "elevator_deg": {"start": -10.0, "stop": 10.0, "step": 10.0},
            "shards": 2,
        },
    },
    "trim": {
        "sweep": {"alpha_deg": {"start": -2.0, "stop": 10.0, "step": 2.0}, "flaperon_deg": [0.0, 5.0]},
        "maneuver_steps": 6,
    },
    # the calibration fits two parameters with a small budget (issue 18): its plumbing, cheaply
    "calibration": {
        "parameters": [
            {"key": "parasite_drag_coefficient", "lower": 0.01, "upper": 0.06},
            {"key": "mass.static_margin", "lower": 0.03, "upper": 0.15},
        ],
        "max_nfev": 2,
        "starts": 1,  # and a second start, in a forked worker
    },
    "simulation": {
        "t_start_s": 2.0,
        "t_end_s": 6.0,
        "t_final_s": 8.0,
        "rtol": 1.0e-6,
        "atol": 1.0e-6,
        "output_step_s": 0.1,
    },
    # one point mass and conventional cases on coarse meshes (a failed solve is a result too): two
    # c.g. positions at T/W 0.1, T/W 0.25; each case's global search in two batches
    "trajectories": {
        "baseline": {"thrust_to_weight": 0.1, "alpha_max_deg": 60.0, "final_speed": 0.3},
        "point_mass": {"alpha_max_deg": [60.0], "thrust_to_weight": [0.1], "final_speed": [0.3]},
        "aircraft": {"configurations": ["conventional"], "cg": ["neutral", "stable"], "thrust_to_weight": [0.25]},
        "n_intervals": {"point_mass": 20, "climb": 12, "dive": 8},
        "coarse_intervals": {"point_mass": 12, "climb": 8, "dive": 8},
        "search": {
            "point_mass": {"starts": 4, "batches": 2, "refine": 1, "hops": 1, "patience": 1},
            "aircraft": {"starts": 2, "batches": 2, "refine": 1, "hops": 1, "patience": 1},
        },
        # the shooting cross-check on the point mass only, one start, no annealing
        "crosscheck": {"starts": 1, "annealing_maxiter": 0, "aircraft_cases": []},
    },
}

# The config keys each wing-study product depends on (restated here on purpose, as the contract).
BASE_KEYS = ("span_m", "aspect_ratio", "alpha_deg", "rho_kgpm3", "speed_mps", "m", "M")
PRODUCT_KEYS = {
    "table_1_1": BASE_KEYS + ("table_a",),
    "distributions": BASE_KEYS + ("distribution_a",),
    "cp_shift": BASE_KEYS + ("sweep_a", "twist_max_deg"),
    "sweep": BASE_KEYS + ("sweep_a",),
    "planforms": ("span_m", "aspect_ratio", "distribution_a"),
}
FIGURES = (
    "fig_1_3_planforms_constant_span",
    "fig_1_4_circulation",
    "fig_1_5_downwash",
    "fig_1_6_lift",
    "fig_1_7_drag",
    "fig_1_8_planforms_constant_arc",
    "fig_1_9_cp_cg",
    "fig_1_table_1_1",
)
PARQUETS = {p: f"results/wing_study/{p}.parquet" for p in PRODUCT_KEYS}
PNGS = {f: f"results/figures/{f}.png" for f in FIGURES}
POLARS = {a: f"results/polars/{a}.parquet" for a in TINY_CONFIG["airfoils"]}
POLAR_FIG = "results/figures/fig_2_3_section_lift.png"
WING_OUTPUTS = set(PARQUETS.values()) | set(PNGS.values())
AERO_SHARDS = {c: {f"results/aero/shards/{c}_{k}-of-2.parquet" for k in (1, 2)} for c in ("wingbody", "tail")}
AERO_TABLES = {c: f"results/aero/{c}.parquet" for c in ("wingbody", "tail")}
AERO_FIGS = {
    "wingbody": "results/figures/fig_2_8_wingbody_loads.png",
    "tail": "results/figures/fig_2_7_tail_loads.png",
    "aircraft": "results/figures/fig_2_2_aircraft.png",
}
AERO_WB = AERO_SHARDS["wingbody"] | {AERO_TABLES["wingbody"], AERO_FIGS["wingbody"]}
AERO_TAIL = AERO_SHARDS["tail"] | {AERO_TABLES["tail"], AERO_FIGS["tail"]}
AERO_OUTPUTS = AERO_WB | AERO_TAIL | {AERO_FIGS["aircraft"]}
# Everything downstream of the aero tables (trim, stability, simulation and their figures).
CH2_FIGS = {
    f"results/figures/{f}.png"
    for f in (
        "fig_2_9_trim_sweep",
        "fig_2_11_maneuver_schedules",
        "fig_2_12_maneuver_trim",
        "fig_2_10_eigenvalues_alpha",
        "fig_2_13_eigenvalues_maneuvers",
        "fig_2_14_position",
        "fig_2_15_velocity",
        "fig_2_16_alpha",
        "calibration",
    )
}
DOWNSTREAM = {
    "results/calibration/parameters.parquet",
    "results/calibration/targets.parquet",
    "results/trim/sweep.parquet",
    "results/trim/maneuvers.parquet",
    "results/stability/eigenvalues.parquet",
    "results/stability/plants.parquet",
    "results/simulation/perch_initiation.parquet",
    "results/simulation/pitch_up.parquet",
} | CH2_FIGS
# every case is searched on its own: two batches (rule trajectory_search), then the gather
TRAJECTORY_CASES = (
    "point_mass_T0p1_a60_vf0p3",
    "conventional_T0p1_a60_vf0p3_neutral",
    "conventional_T0p1_a60_vf0p3_stable",
    "conventional_T0p25_a60_vf0p3_neutral",
)
SEARCH_BATCHES = {f"results/trajectories/search/{c}/batch{b}.parquet" for c in TRAJECTORY_CASES for b in (0, 1)}
DOWNSTREAM |= {f"results/trajectories/{c}.parquet" for c in TRAJECTORY_CASES} | {
    "results/trajectories/summary.parquet",
    "results/trajectories/orderings.parquet",
}
DOWNSTREAM |= {f"results/trajectories/search/{c}.parquet" for c in TRAJECTORY_CASES} | SEARCH_BATCHES
# each trajectory job's computer times: a second output that no rule's artifact depends on
DOWNSTREAM |= {f"results/timings/trajectories/{c}.json" for c in TRAJECTORY_CASES}
DOWNSTREAM |= {f"results/timings/trajectories/search/{c}/batch{b}.json" for c in TRAJECTORY_CASES for b in (0, 1)}
SEARCH_FIGS = {f"results/figures/search/{c}.png" for c in TRAJECTORY_CASES}
DOWNSTREAM |= SEARCH_FIGS
DOWNSTREAM |= {
    f"results/trajectories/crosscheck/{TRAJECTORY_CASES[0]}.parquet",
    f"results/timings/crosscheck/{TRAJECTORY_CASES[0]}.json",
    "results/trajectories/crosscheck/summary.parquet",
}
TRAJECTORY_FIGS = {
    f"results/figures/{f}.png" for f in __import__("perchpipe.report.figures.names", fromlist=["_"]).TRAJECTORY_FIGURES
}
DOWNSTREAM |= TRAJECTORY_FIGS
# Figs 3.5-3.7 are drawn from the calibrated aircraft's loads and the stall settings
STALL_OUTPUTS = {"results/stall/curves.parquet"} | {
    f"results/figures/{f}.png" for f in __import__("perchpipe.report.figures.names", fromlist=["_"]).STALL_FIGURES
}
DOWNSTREAM |= STALL_OUTPUTS
# the reproduction report reads every stage's artifacts (not the figures)
REPRODUCTION = "results/reproduction.md"
DOWNSTREAM |= {REPRODUCTION}
ALL_OUTPUTS = WING_OUTPUTS | set(POLARS.values()) | {POLAR_FIG} | AERO_OUTPUTS | DOWNSTREAM

NOTHING_TO_DO = "Nothing to be done"
TIMEOUT_S = 900


# ---------------------------------------------------------------------------- helpers


def _copy_workflow(dest: Path, config: dict) -> Path:
    dest.mkdir(parents=True, exist_ok=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info", ".snakemake", "results")
    for name in COPIED:
        src = REPO / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=ignore)
        else:
            shutil.copy2(src, dest / name)
    _write_config(dest, config)
    return dest


def _write_config(workdir: Path, config: dict) -> None:
    (workdir / "config" / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))


def smk(workdir: Path, *args: str, check: bool = True) -> subprocess.CompletedProcess[str]:
    """Run this interpreter's snakemake CLI in `workdir` (its profiles/default applies)."""
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.run(
        [sys.executable, "-m", "snakemake", *args],
        cwd=workdir,
        env=env,
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
        stdin=subprocess.DEVNULL,
    )
    if check and proc.returncode != 0:
        pytest.fail(
            f"snakemake {' '.join(args)} exited {proc.returncode}\n"
            f"--- stdout ---\n{proc.stdout}\n--- stderr ---\n{proc.stderr}"
        )
    return proc


def pending(workdir: Path) -> set[str]:
    """Outputs Snakemake would (re)make now, from the `plan` column of `snakemake --summary`."""
    proc = smk(workdir, "--summary")
    rows = [line.split("\t") for line in proc.stdout.splitlines() if "\t" in line]
    assert rows and rows[0][0] == "output_file" and rows[0][-1] == "plan", proc.stdout
    return {row[0] for row in rows[1:] if row[-1].strip() == "update pending"}


def assert_nothing_to_do(workdir: Path) -> None:
    proc = smk(workdir, "--dry-run")
    out = proc.stdout + proc.stderr
    assert NOTHING_TO_DO in out, out
    assert pending(workdir) == set()


def dry_run_jobs(workdir: Path) -> dict[str, int]:
    """Job counts per rule from the dry-run's 'Job stats' table."""
    out = smk(workdir, "--dry-run", "--quiet", "rules").stdout
    counts: dict[str, int] = {}
    in_table = False
    for line in out.splitlines():
        fields = line.split()
        if fields[:2] == ["job", "count"]:
            in_table = True
            continue
        if in_table:
            if not fields:
                break
            if len(fields) == 2 and fields[1].isdigit() and fields[0] != "total":
                counts[fields[0]] = int(fields[1])
    return counts


def assert_fails_before_any_job(workdir: Path, words: list[str]) -> None:
    """`snakemake -j2` in `workdir` exits non-zero, its output holds every one of `words`, and no
    job ran (no results/ directory)."""
    proc = smk(workdir, "-j2", check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0, out
    for word in words:
        assert word in out, out
    assert not (workdir / "results").exists(), "a job ran despite the invalid input"


def _touch_later(paths: list[Path], seconds: float = 5.0) -> None:
    t = time.time() + seconds
    for path in paths:
        os.utime(path, (t, t))


@pytest.fixture(scope="session")  # session: tests/test_reproduction.py reuses the same build
def workdir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A copy of the workflow on the tiny config, built once (`snakemake -j2`)."""
    wd = _copy_workflow(tmp_path_factory.mktemp("e2e"), TINY_CONFIG)
    smk(wd, "-j2")
    return wd


@pytest.fixture()
def built(workdir: Path) -> Path:
    """The workflow copy, brought up to date on the tiny config (a no-op when it already is)."""
    _write_config(workdir, TINY_CONFIG)
    smk(workdir, "-j2")
    return workdir


# ---------------------------------------------------------------------------- tests


def test_outputs_exist_and_carry_their_config_slice(built: Path) -> None:
    for product, rel in PARQUETS.items():
        path = built / rel
        assert path.is_file(), rel
        df, meta = read_parquet(path)
        assert len(df) > 0, rel
        expected = canonical({k: TINY_CONFIG["wing_study"][k] for k in PRODUCT_KEYS[product]})
        assert meta["config"] == expected, rel
        assert meta["artifact"] and meta["perchpipe_version"]
    for rel in PNGS.values():
        path = built / rel
        assert path.is_file(), rel
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", rel
    for name in [*PARQUETS, *PNGS]:
        stage = "wing_study" if name in PARQUETS else "figures"
        assert (built / "results" / "logs" / stage / f"{name}.log").is_file(), name
    for airfoil, rel in POLARS.items():
        df, meta = read_parquet(built / rel)
        assert len(df) == 3 * 2 * 16, rel  # flaps x Re x alpha of the tiny grid
        expected = canonical({"airfoil": TINY_CONFIG["airfoils"][airfoil], "polar_grid": TINY_CONFIG["polar_grid"]})
        assert meta["config"] == expected, rel
        assert (built / "results" / "logs" / "airfoil_polars" / f"{airfoil}.log").is_file()
    assert (built / POLAR_FIG).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (built / "results" / "logs" / "figures" / "fig_2_3_section_lift.log").is_file()
    # no temporary files of the atomic writes are left behind
    leftovers = [p.name for p in (built / "results").rglob(".*") if p.is_file()]
    assert leftovers == []


def test_each_case_gathers_its_search_and_records_how_its_optimum_was_found(built: Path) -> None:
    """Every case's local-optimum table holds its batches' rows and the hops; the record says how
    many starts reached the best and which bounds are active, and the optimum is the table's best."""
    for name in TRAJECTORY_CASES:
        table, meta = read_parquet(built / f"results/trajectories/search/{name}.parquet")
        record = read_parquet(built / f"results/trajectories/{name}.parquet")[1]["extra"]["record"]
        batches = pd.concat(
            [read_parquet(built / f"results/trajectories/search/{name}/batch{b}.parquet")[0] for b in (0, 1)]
        )
        assert set(batches["start"]) <= set(table["start"]), name
        assert sorted(table.loc[table["stage"] == "coarse", "start"]) == list(range(record["search"]["starts"])), name
        assert record["search"] == meta["extra"]["search"], name
        fine = table[(table["stage"] == "fine") & table["success"]]
        if len(fine):
            found_later = record["search"]["best_source"] in ("hop", "dive_restart")
            assert record["search"]["best_found_by"] >= 1 or found_later, name
            assert table["reaches_best"].any(), name
        assert set(record["artificial_bounds_active"]) <= set(record["active_bounds"]), name
        assert record["on_artificial_bound"] == bool(record["artificial_bounds_active"]), name


def test_second_run_does_nothing(built: Path) -> None:
    assert_nothing_to_do(built)
    proc = smk(built, "-j2")
    assert NOTHING_TO_DO in proc.stdout + proc.stderr


def test_config_change_reruns_only_dependents(built: Path) -> None:
    changed = {**TINY_CONFIG, "wing_study": {**TINY_CONFIG["wing_study"], "twist_max_deg": 4.0}}
    _write_config(built, changed)
    assert pending(built) == {PARQUETS["cp_shift"], PNGS["fig_1_9_cp_cg"], REPRODUCTION}
    assert dry_run_jobs(built) == {"wing_study": 1, "figures_wing_study": 1, "reproduction": 1, "all": 1}

    before = {rel: (built / rel).stat().st_mtime_ns for rel in ALL_OUTPUTS}
    smk(built, "-j2")
    after = {rel: (built / rel).stat().st_mtime_ns for rel in ALL_OUTPUTS}
    remade = {rel for rel in ALL_OUTPUTS if after[rel] != before[rel]}
    assert remade == {PARQUETS["cp_shift"], PNGS["fig_1_9_cp_cg"], REPRODUCTION}
    assert read_parquet(built / PARQUETS["cp_shift"])[1]["config"]["twist_max_deg"] == 4.0
    assert_nothing_to_do(built)

    # writing a number differently (4 instead of 4.0) is not a change: canonical form
    respelled = {**TINY_CONFIG, "wing_study": {**TINY_CONFIG["wing_study"], "twist_max_deg": 4}}
    _write_config(built, respelled)
    assert pending(built) == set()


def test_touch_reruns_nothing(built: Path) -> None:
    sources = sorted((built / "src" / "perchpipe").rglob("*.py"))
    assert any(p.name == "liftingline.py" for p in sources)
    scripts = sorted((built / "workflow").rglob("*.py")) + sorted((built / "workflow").rglob("*.smk"))
    _touch_later(sources + scripts + [built / "Snakefile", built / "config" / "config.yaml"])
    assert_nothing_to_do(built)


def test_code_edit_reruns_the_stages_that_run_it(built: Path) -> None:
    plots = built / "src" / "perchpipe" / "report" / "figures" / "style.py"  # every figure rule imports it
    original = plots.read_bytes()
    try:
        plots.write_bytes(original + b"\n# an edit\n")
        figures = set(PNGS.values()) | {POLAR_FIG} | set(AERO_FIGS.values()) | CH2_FIGS | TRAJECTORY_FIGS | SEARCH_FIGS
        assert pending(built) == figures | STALL_OUTPUTS  # stall_figures: one job writes its curves and figures
    finally:
        plots.write_bytes(original)
    assert pending(built) == set()

    lifting = built / "src" / "perchpipe" / "aero" / "liftingline.py"
    original = lifting.read_bytes()
    try:
        lifting.write_bytes(original + b"\n# an edit\n")
        # every wing figure is drawn from a wing-study product; the database uses the solver too
        assert pending(built) == WING_OUTPUTS | AERO_WB | AERO_TAIL | DOWNSTREAM
    finally:
        lifting.write_bytes(original)
    assert pending(built) == set()

    polars = built / "src" / "perchpipe" / "aero" / "polars.py"
    original = polars.read_bytes()
    try:
        polars.write_bytes(original + b"\n# an edit\n")
        assert pending(built) == set(POLARS.values()) | {POLAR_FIG} | AERO_WB | AERO_TAIL | DOWNSTREAM
    finally:
        polars.write_bytes(original)
    assert pending(built) == set()


def test_tail_airfoil_edit_reruns_only_its_polar(built: Path) -> None:
    airfoils = {**TINY_CONFIG["airfoils"], "tail": {**TINY_CONFIG["airfoils"]["tail"], "hinge_x_over_c": 0.3}}
    _write_config(built, {**TINY_CONFIG, "airfoils": airfoils})
    assert pending(built) == {POLARS["tail"], POLAR_FIG} | AERO_TAIL | DOWNSTREAM
    assert dry_run_jobs(built) == {
        "airfoil_polars": 1,
        "figures_polars": 1,
        "aero_table_shard": 2,
        "aero_table_gather": 1,
        "figures_aero": 1,
        "calibration": 1,
        "figures_calibration": 1,
        "trim_sweep": 1,
        "figures_trim": 3,
        "stability": 1,
        "figures_stability": 2,
        "simulate": 2,
        "figures_simulate": 3,
        "trajectory_search": len(SEARCH_BATCHES),
        "trajectory": len(TRAJECTORY_CASES),
        "figures_search": len(TRAJECTORY_CASES),
        "trajectory_crosscheck": 1,
        "crosscheck_summary": 1,
        "trajectory_summary": 1,
        "figures_trajectory": len(TRAJECTORY_FIGS),
        "stall_figures": 1,
        "reproduction": 1,
        "all": 1,
    }

    before = {rel: (built / rel).stat().st_mtime_ns for rel in ALL_OUTPUTS}
    smk(built, "-j2")
    after = {rel: (built / rel).stat().st_mtime_ns for rel in ALL_OUTPUTS}
    assert {rel for rel in ALL_OUTPUTS if after[rel] != before[rel]} == {
        POLARS["tail"],
        POLAR_FIG,
    } | AERO_TAIL | DOWNSTREAM
    assert read_parquet(built / POLARS["tail"])[1]["config"]["airfoil"]["hinge_x_over_c"] == 0.3
    assert_nothing_to_do(built)


def test_tail_table_setting_reruns_only_tail_jobs(built: Path) -> None:
    """Editing the tail grid reruns the tail shards, their gather and Fig. 2.7: nothing else."""
    _write_config(built, TINY_CONFIG)
    smk(built, "-j2")
    aero = {
        **TINY_CONFIG["aero"],
        "tail": {**TINY_CONFIG["aero"]["tail"], "elevator_deg": {"start": -10.0, "stop": 10.0, "step": 5.0}},
    }
    _write_config(built, {**TINY_CONFIG, "aero": aero})
    assert pending(built) == AERO_TAIL | DOWNSTREAM
    smk(built, "-j2")
    table, meta = read_parquet(built / AERO_TABLES["tail"])
    assert sorted(table["elevator_deg"].unique()) == [-10.0, -5.0, 0.0, 5.0, 10.0]
    assert meta["config"]["aero"]["tail"]["elevator_deg"]["step"] == 5.0
    assert "shards" not in meta["config"]["aero"]["tail"]  # the split changes no number
    wb, _ = read_parquet(built / AERO_TABLES["wingbody"])
    assert len(wb) == 5 * 3 * 3 * 3 and wb["converged"].mean() > 0.9
    # a different shard count rebuilds the split but gives the same table
    more = {**aero, "tail": {**aero["tail"], "shards": 3}}
    _write_config(built, {**TINY_CONFIG, "aero": more})
    smk(built, "-j2")
    again, _ = read_parquet(built / AERO_TABLES["tail"])
    pd.testing.assert_frame_equal(table, again)
    _write_config(built, TINY_CONFIG)
    smk(built, "-j2")
    assert_nothing_to_do(built)


def test_trim_and_simulation_settings_rerun_only_their_stages(built: Path) -> None:
    _write_config(built, TINY_CONFIG)
    smk(built, "-j2")
    trim_cfg = {**TINY_CONFIG["trim"], "maneuver_steps": 7}
    _write_config(built, {**TINY_CONFIG, "trim": trim_cfg})
    assert pending(built) == DOWNSTREAM  # no polar, aero or wing-study job
    sim = {**TINY_CONFIG["simulation"], "t_final_s": 9.0}
    _write_config(built, {**TINY_CONFIG, "simulation": sim})
    # the calibration flies the maneuvers too (its targets include their alpha), so the calibrated
    # aircraft, and every stage that uses it, depends on the simulation settings (issue 18)
    assert pending(built) == DOWNSTREAM
    # with the calibration's section changed, the same (it decides the aircraft), and nothing upstream
    _write_config(built, {**TINY_CONFIG, "calibration": {**TINY_CONFIG["calibration"], "max_nfev": 3}})
    assert pending(built) == DOWNSTREAM
    _write_config(built, TINY_CONFIG)
    assert_nothing_to_do(built)


@pytest.mark.parametrize(
    ("key", "value", "words"),
    [
        ("m", "abc", ["['wing_study']['m']", "is not of type 'integer'"]),
        ("span_m", -1, ["['wing_study']['span_m']", "exclusiveMinimum"]),
        ("spam_m", 2.0, ["spam_m", "Additional properties"]),
    ],
)
def test_bad_config_fails_before_any_job(tmp_path: Path, key: str, value: object, words: list[str]) -> None:
    bad = {**TINY_CONFIG, "wing_study": {**TINY_CONFIG["wing_study"], key: value}}
    assert_fails_before_any_job(_copy_workflow(tmp_path / "bad", bad), words)


def test_sweep_stop_below_start_fails_before_any_job(tmp_path: Path) -> None:
    bad_sweep = {"start": 0.2, "stop": 0.1, "num": 3}
    bad = {**TINY_CONFIG, "wing_study": {**TINY_CONFIG["wing_study"], "sweep_a": bad_sweep}}
    assert_fails_before_any_job(_copy_workflow(tmp_path / "bad", bad), ["sweep_a"])


# ---------------------------------------------------------------------------- issue 16.4: byte-stable artifacts
# A job rerun on the same inputs writes the same bytes (computer times go to the logs and to
# results/timings/, which no rule reads), so a recovered or forced job replans nothing downstream.

TIMINGS = "results/timings/"


def _artifact_bytes(workdir: Path) -> dict[str, bytes]:
    """Every file under results/ that a rule reads or the study reports (not the logs or timings)."""
    return {
        p.relative_to(workdir).as_posix(): p.read_bytes()
        for p in sorted((workdir / "results").rglob("*"))
        if p.is_file() and not p.relative_to(workdir).as_posix().startswith(("results/logs/", TIMINGS))
    }


def test_a_forced_rerun_writes_the_same_bytes_and_replans_nothing(built: Path) -> None:
    import json

    forced = [
        f"results/trajectories/{TRAJECTORY_CASES[0]}.parquet",
        f"results/trajectories/search/{TRAJECTORY_CASES[1]}/batch0.parquet",
        AERO_TABLES["tail"],
    ]
    before = _artifact_bytes(built)
    mtimes = {rel: (built / rel).stat().st_mtime_ns for rel in forced}
    smk(built, *forced, "-j2", "--forcerun", *forced)
    assert all((built / rel).stat().st_mtime_ns != mtimes[rel] for rel in forced)  # they were rewritten...
    after = _artifact_bytes(built)
    assert sorted(after) == sorted(before)
    assert [rel for rel in before if after[rel] != before[rel]] == []  # ...with the same bytes
    assert_nothing_to_do(built)  # so nothing downstream of them is replanned
    # the computer times of the two trajectory jobs: in their timing files
    for rel in forced[:2]:
        timing = built / rel.replace("results/trajectories/", TIMINGS + "trajectories/").replace(".parquet", ".json")
        record = json.loads(timing.read_text())
        assert record["case"] in rel and all(r["wall_time_s"] > 0 for r in record["rows"])


def test_a_new_shard_count_gives_the_same_table_bytes(built: Path) -> None:
    before = _artifact_bytes(built)
    aero = {
        **TINY_CONFIG["aero"],
        "wingbody": {**TINY_CONFIG["aero"]["wingbody"], "shards": 3},
        "tail": {**TINY_CONFIG["aero"]["tail"], "shards": 1},
    }
    _write_config(built, {**TINY_CONFIG, "aero": aero})
    smk(built, *AERO_TABLES.values(), "-j2")
    after = _artifact_bytes(built)
    for rel in AERO_TABLES.values():
        assert after[rel] == before[rel], rel
    assert_nothing_to_do(built)  # the gathered tables are the same: nothing downstream is replanned
    _write_config(built, TINY_CONFIG)
    smk(built, *AERO_TABLES.values(), "-j2")
    assert_nothing_to_do(built)
