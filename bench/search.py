"""Benchmark of the trajectory study's global search (issue 19): ``python bench/search.py``.

Reads every case's table of local optima (``results/trajectories/search/<case>.parquet``) and its
per-solve computer times (``results/timings/trajectories/search/<case>.json``) and prints, per
case class (point_mass, conventional, morphing), medians over the class's cases of

* starts per second: the search's starts (the design's K and the hops) over the sum of all its
  solve times (coarse, fine and hops: the search's computer time on one core, whatever the jobs'
  overlap);
* the fraction of starts that reach the best: the design's starts whose fine solve is within the
  search tolerance of the case's optimum (``reaches_best``), over K (the search record's
  ``best_found_by`` / ``starts``, recounted from the table);
* the time to the best: the solve times summed in table order up to and including the first solve
  that reached the best; and its ratio to the whole search's solve time (the baseline, the same run:
  how much of the budget the search needed).

``--study`` times ``snakemake -j2 --forceall`` of the whole default study in a clean copy of the
working tree (no results/, .snakemake/, .venv/ or .git/) and prints the minutes (target <= 15) and
where they went, per rule (``bench/study_log.py``, which also reads any other run's log).
``--morphing-solve`` times one morphing joint solve against a point-mass climb collocation timed in
the same process (target <= 20 s). Not a test: nothing here asserts a speed.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
CLASSES = ("point_mass", "conventional", "morphing")
#: Targets of issue 19 (minutes for the study, seconds for one morphing solve).
STUDY_TARGET_MIN, MORPHING_TARGET_S = 15.0, 20.0
#: The environment as this process found it, before the script pins the BLAS threads: the study
#: runs in it, because the thread count can change which local optimum an NLP finds.
ENVIRONMENT = dict(os.environ)


@dataclass(frozen=True)
class CaseSearch:
    """One case's search: its table of local optima, the search record and each row's solve time (s)."""

    name: str
    kind: str
    table: Any  # pandas.DataFrame, one row per solve
    search: Mapping[str, Any]
    wall_time_s: list[float]  # aligned with the table's rows; NaN where the timings file has none


def case_class(name: str) -> str:
    """The class of case ``name`` (perchpipe.stages.trajectory.cases names start with the kind)."""
    for kind in CLASSES:
        if name.startswith(kind + "_"):
            return kind
    return "other"


def row_times(table: Any, timings: Mapping[str, Any] | None) -> list[float]:
    """The solve time of each row of ``table`` (s) from a timings file's ``rows``, matched on
    (start, stage) and, for repeats of a pair, in order of occurrence; NaN where none matches."""
    times: dict[tuple[int, str, int], float] = {}
    seen: dict[tuple[int, str], int] = {}
    for r in (timings or {}).get("rows", []):
        key = (int(r["start"]), str(r["stage"]))
        times[(*key, seen.get(key, 0))] = float(r["wall_time_s"])
        seen[key] = seen.get(key, 0) + 1
    out, seen = [], {}
    for start, stage in zip(table["start"], table["stage"]):
        key = (int(start), str(stage))
        out.append(times.get((*key, seen.get(key, 0)), float("nan")))
        seen[key] = seen.get(key, 0) + 1
    return out


def case_timings(results: Path, name: str) -> dict[str, Any] | None:
    """The per-solve times of case ``name``: ``results/timings/trajectories/search/<case>.json``;
    failing that, the gather job's ``results/timings/trajectories/<case>.json`` when it lists ``rows``;
    failing that, the rows of the batch jobs' ``search/<case>/batch<b>.json`` (the hops untimed)."""
    timings = results / "timings" / "trajectories"
    for path in (timings / "search" / f"{name}.json", timings / f"{name}.json"):
        if path.is_file():
            data = json.loads(path.read_text())
            if "rows" in data:
                return data
    batches = sorted(
        (timings / "search" / name).glob("batch*.json"), key=lambda p: int(p.stem.removeprefix("batch") or 0)
    )
    if batches:
        return {"case": name, "rows": [r for p in batches for r in json.loads(p.read_text()).get("rows", [])]}
    return None


def load_cases(results: Path) -> list[CaseSearch]:
    """Every case's search under ``results`` (sorted by name), with its timings where they exist."""
    sys.path.insert(0, str(ROOT / "src"))
    from perchpipe.tools.io import read_parquet

    cases = []
    for path in sorted((results / "trajectories" / "search").glob("*.parquet")):
        table, meta = read_parquet(path)
        times = case_timings(results, path.stem)
        search = (meta.get("extra") or {}).get("search") or {}
        cases.append(CaseSearch(path.stem, case_class(path.stem), table, search, row_times(table, times)))
    return cases


def case_stats(case: CaseSearch) -> dict[str, float]:
    """Design starts, hops, solve time (s), starts per second, fraction of the design's starts
    reaching the best, time to the best (s) and its share of the search's solve time, for one case
    (NaN where undefined)."""
    import numpy as np

    t = np.asarray(case.wall_time_s, dtype=float)
    table = case.table
    design = (table["source"] == "design").to_numpy()
    starts = int(case.search.get("starts") or table.loc[design, "start"].nunique())
    hops = int((~design).sum())
    total = float(np.nansum(t)) if np.isfinite(t).any() else float("nan")
    flags = [bool(v) if v is not None and v == v else False for v in table["reaches_best"]]
    reached = np.array(flags, dtype=bool) & (table["stage"] == "fine").to_numpy()
    fraction = table.loc[reached & design, "start"].nunique() / starts if starts else float("nan")
    if reached.any() and np.isfinite(t).any():
        first = int(np.flatnonzero(reached)[0])
        to_best = float(np.nansum(t[: first + 1]))
    else:
        to_best = float("nan")
    return {
        "starts": float(starts),
        "hops": float(hops),
        "solve_time_s": total,
        "starts_per_s": (starts + hops) / total if total > 0 else float("nan"),
        "reach_fraction": float(fraction),
        "time_to_best_s": to_best,
        "time_to_best_share": to_best / total if total > 0 else float("nan"),
    }


def _median(values: Sequence[float]) -> float:
    finite = [v for v in values if v == v]  # NaN != NaN
    return statistics.median(finite) if finite else float("nan")


def class_medians(cases: Sequence[CaseSearch]) -> dict[str, dict[str, float]]:
    """Per case class, the medians over its cases of :func:`case_stats` (and ``cases``, their number)."""
    out: dict[str, dict[str, float]] = {}
    for kind in (*CLASSES, "other"):
        stats = [case_stats(c) for c in cases if c.kind == kind]
        if stats:
            out[kind] = {"cases": float(len(stats))} | {k: _median([s[k] for s in stats]) for k in stats[0]}
    return out


def bench_search(results: Path) -> dict[str, dict[str, float]]:
    """Print the per-class table of the search benchmark (see the module doc) and return it."""
    print(f"== global search per case ({results}) ==")
    cases = load_cases(results)
    if not cases:
        print("no search tables: run `snakemake -j2` first (results/trajectories/search/*.parquet)")
        return {}
    untimed = [c.name for c in cases if not any(t == t for t in c.wall_time_s)]
    medians = class_medians(cases)
    print(
        f"{'class':13s} {'cases':>5s} {'starts':>6s} {'hops':>5s} {'starts/s':>9s} {'reach best':>10s} "
        f"{'to best (s)':>11s} {'search (s)':>10s} {'to best/search':>14s}"
    )
    for kind, m in medians.items():
        print(
            f"{kind:13s} {int(m['cases']):5d} {m['starts']:6.0f} {m['hops']:5.0f} {m['starts_per_s']:9.3f} "
            f"{m['reach_fraction']:10.1%} "
            f"{m['time_to_best_s']:11.1f} {m['solve_time_s']:10.1f} {m['time_to_best_share']:14.2f}"
        )
    print("(medians over the class's cases; times are summed solve times on one core)")
    if untimed:
        print(f"no timings file for: {', '.join(untimed)}")
    return medians


#: Top-level entries of the working tree a clean copy leaves out: what a run or the machine creates.
_NOT_COPIED = {".git", ".venv", "results", ".snakemake", ".pytest_cache", ".ruff_cache", "report.html"}


def _copy_tree(dest: Path) -> None:
    """The working tree into ``dest`` without :data:`_NOT_COPIED` (at the top) and caches (anywhere)."""

    def ignore(directory: str, names: list[str]) -> set[str]:
        top = _NOT_COPIED if Path(directory) == ROOT else set()
        return {n for n in names if n in top or n == "__pycache__" or n.endswith(".egg-info")}

    shutil.copytree(ROOT, dest, ignore=ignore, symlinks=True)


def bench_study(keep: bool = False) -> float:
    """``snakemake -j2 --forceall`` of the default study in a clean copy: wall time in minutes (the
    copy's results are removed afterwards unless ``keep``; the log is kept beside them)."""
    snakemake = ROOT / ".venv" / "bin" / "snakemake"
    exe = str(snakemake) if snakemake.exists() else shutil.which("snakemake")
    if exe is None:
        raise SystemExit("study benchmark: no snakemake (make venv)")
    work = Path(tempfile.mkdtemp(prefix="perchpipe-study-"))
    _copy_tree(work / "repo")
    log = work / "snakemake.log"
    print(f"\n== the default study, snakemake -j2 --forceall, in {work / 'repo'} (log {log}) ==")
    start = time.perf_counter()
    with log.open("w") as out:
        rc = subprocess.run(
            [exe, "-j2", "--forceall"], cwd=work / "repo", env=ENVIRONMENT, stdout=out, stderr=subprocess.STDOUT
        ).returncode
    minutes = (time.perf_counter() - start) / 60.0
    print(f"whole study: {minutes:6.1f} min with -j2 (target <= {STUDY_TARGET_MIN:g} min); snakemake exit status {rc}")
    if rc != 0:
        print(f"the run failed: see {log}")
    sys.path.insert(0, str(ROOT / "bench"))
    import study_log  # bench/study_log.py: where the time went, per rule

    print(study_log.report(study_log.parse(log.read_text().splitlines())))
    if not keep and rc == 0:
        shutil.rmtree(work / "repo")
    return minutes


def morphing_joint_solve(results: Path = ROOT / "results") -> Callable[[], Any]:
    """One morphing joint solve (dive and climb, the fine mesh) of the default study's baseline case
    as its basin hopping does it: a hop from the best of the case's first search batch
    (``results/trajectories/search/<case>/batch0.parquet``), with the inputs the study's jobs read.
    Raises NotImplementedError (reported, not timed) when those artifacts are missing."""
    sys.path.insert(0, str(ROOT / "src"))
    import numpy as np
    import yaml
    from snakemake.utils import validate

    from perchpipe.stages.trajectory import cases as tr_cases
    from perchpipe.stages.trajectory import run as tr_run
    from perchpipe.stages.trajectory import wiring
    from perchpipe.tools.io import read_parquet

    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    validate(cfg, str(ROOT / "workflow" / "schemas" / "config.schema.yaml"))
    t = cfg["trajectories"]
    base = t["baseline"]
    n = tr_cases._num
    name = f"morphing_T{n(base['thrust_to_weight'])}_a{n(base['alpha_max_deg'])}_vf{n(base['final_speed'])}_neutral"
    case = tr_cases.cases(t)[name]
    batch = results.parent / wiring.batch_output(name, 0)
    if not batch.exists():
        raise NotImplementedError(f"{batch} is missing: run the study first")
    aircraft = yaml.safe_load((ROOT / cfg["aircraft"]).read_text())
    paths = {k: str(results.parent / v) for k, v in wiring.COMMON_INPUTS.items()}
    inputs = tr_run._inputs(
        vars(case), tr_cases.case_settings(t, case), aircraft, paths["wingbody"], paths["tail"], paths["trim_sweep"],
        paths["calibration"],
    )  # fmt: skip
    setup = tr_run._setup(inputs, __import__("logging").getLogger(__name__))
    best = setup.decode(read_parquet(batch)[1]["extra"]["best"])
    guess = setup.adapter.perturb(best, np.random.default_rng(0), setup.search.hop_scale)
    setup.adapter.nlp("fine")  # built once, as in the study: the timing is the solve
    return lambda: setup.adapter.solve(guess, "fine")


def _point_mass_baseline() -> Callable[[], Any]:
    """The baseline timed in the same process: the point-mass glider climb collocation of
    bench/run.py's trajectory benchmark (classic plate, V0 2, V_f 0.1, 60 intervals)."""
    sys.path.insert(0, str(ROOT / "src"))
    from perchpipe.flight.point_mass import point_mass_aero
    from perchpipe.ocp import point_mass
    from perchpipe.ocp.settings import SolverSettings, TranscriptionSettings

    problem = point_mass.ClimbProblem(V0=2.0, Vf=0.1, aero=point_mass_aero("classic"))
    return lambda: point_mass.climb_collocation(problem, TranscriptionSettings(n_climb=60), SolverSettings())


def median_time(func: Callable[[], Any], repeat: int = 3) -> float:
    """Median wall time of ``repeat`` calls of ``func``, seconds."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        func()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def bench_morphing_solve(repeat: int = 3, results: Path = ROOT / "results") -> float:
    """One morphing joint solve's median wall time (s), with its ratio to the point-mass baseline."""
    print("\n== one morphing joint solve (one core) ==")
    try:
        solve = morphing_joint_solve(results)
    except NotImplementedError as exc:
        print(f"not timed: {exc}")
        return float("nan")
    t_morph = median_time(solve, repeat)
    t_pm = median_time(_point_mass_baseline(), repeat)
    print(
        f"morphing joint solve {t_morph:6.1f} s (target <= {MORPHING_TARGET_S:g} s); point-mass climb collocation "
        f"{t_pm:6.2f} s (baseline, same process): ratio {t_morph / t_pm:5.1f}x"
    )
    return t_morph


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: the per-class search table, and the optional study and morphing timings."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--results", type=Path, default=ROOT / "results", help="results directory (default: ./results)")
    parser.add_argument("--study", action="store_true", help="time snakemake -j2 --forceall in a clean copy")
    parser.add_argument("--keep", action="store_true", help="with --study: keep the copy's results")
    parser.add_argument("--morphing-solve", action="store_true", help="time one morphing joint solve")
    args = parser.parse_args(argv)
    bench_search(args.results)
    if args.study:
        bench_study(keep=args.keep)
    if args.morphing_solve:
        bench_morphing_solve(results=args.results)
    return 0


if __name__ == "__main__":
    # one core means one BLAS thread too (bench/run.py): set before numpy is imported, and only when
    # run as a script, so that a test importing this module keeps its own thread count
    for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(_var, "1")
    sys.exit(main())
