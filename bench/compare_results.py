"""Compare two results/ trees of the study: did a code change move any number?

    python bench/compare_results.py BASELINE_RESULTS NEW_RESULTS [--rtol 1e-9] [--undershoot-tol 1e-3]

Chapter 1-2 artifacts (wing study, polars, aero tables, trim, stability, simulation) must agree
column by column to ``--rtol`` relative (scaled by each column's largest magnitude, so a value
that crosses zero is not judged on its own round-off). Each trajectory case's undershoot (from
``trajectories/summary.parquet``) must be equal or lower within ``--undershoot-tol`` (l). Prints
one line per artifact and per case, and exits 1 if anything moved the wrong way.

An aircraft case's optimiser minimises undershoot + dive_weight x dive altitude (the joint NLP), so
a lower undershoot bought with a deeper dive can be a poorer optimum of its own problem: each
aircraft line also shows that cost and says ``cost worse`` when it rose beyond the tolerance.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq

CHAPTER_1_2 = ("wing_study", "polars", "aero", "trim", "stability", "simulation")


def compare_frames(a: pd.DataFrame, b: pd.DataFrame, rtol: float, atol: float = 1e-12) -> list[str]:
    """Differences between two frames: missing columns, shape, and numeric columns beyond rtol.

    A column agrees when every |difference| <= rtol x (its largest magnitude) + atol, so a column
    of round-off zeros (a trim residual of 1e-17, a speed derivative of 1e-15) is judged absolutely.
    """
    problems = []
    if list(a.columns) != list(b.columns):
        problems.append(f"columns differ: {sorted(set(a.columns) ^ set(b.columns))}")
    if len(a) != len(b):
        return problems + [f"rows {len(a)} -> {len(b)}"]
    for col in a.columns.intersection(b.columns):
        x, y = a[col], b[col]
        if pd.api.types.is_numeric_dtype(x) and pd.api.types.is_numeric_dtype(y):
            xv, yv = x.to_numpy(float), y.to_numpy(float)
            both_nan = np.isnan(xv) & np.isnan(yv)
            scale = np.nanmax(np.abs(xv), initial=0.0)
            one_nan = np.isnan(xv) ^ np.isnan(yv)
            diff = np.where(both_nan, 0.0, np.where(one_nan, np.inf, np.abs(xv - yv)))
            excess = float(np.nanmax(diff - (rtol * scale + atol), initial=-1.0))
            worst = float(np.nanmax(diff, initial=0.0)) / max(scale, 1e-300)
            if not np.isfinite(excess) or excess > 0.0:
                problems.append(f"{col}: max relative difference {worst:.3g}")
        elif not x.astype(str).equals(y.astype(str)):
            problems.append(f"{col}: values differ")
    return problems


def compare_chapter_1_2(base: Path, new: Path, rtol: float) -> bool:
    ok = True
    for stage in CHAPTER_1_2:
        for path in sorted((base / stage).glob("*.parquet")):
            other = new / stage / path.name
            if not other.is_file():
                print(f"MISSING {stage}/{path.name}")
                ok = False
                continue
            problems = compare_frames(pd.read_parquet(path), pd.read_parquet(other), rtol)
            print(
                f"{'moved  ' if problems else 'same   '} {stage}/{path.name}" + "".join(f"\n    {p}" for p in problems)
            )
            ok &= not problems
    return ok


def _joint_cost(summary: pd.DataFrame, dive_weight: float) -> pd.Series:
    """undershoot + dive_weight x dive altitude for the aircraft cases (NaN for the point mass)."""
    aircraft = summary["kind"] != "point_mass"
    return (summary["undershoot"] + dive_weight * summary["dive_altitude"]).where(aircraft)


def compare_undershoots(base: Path, new: Path, tolerance: float) -> bool:
    frames = []
    for root in (base, new):
        table = pq.read_table(root / "trajectories" / "summary.parquet")
        meta = json.loads((table.schema.metadata or {}).get(b"perchpipe", b"{}"))
        weight = meta.get("config", {}).get("trajectories", {}).get("dive_weight")
        frame = table.to_pandas().set_index("name")
        frame["cost"] = _joint_cost(frame, float(weight) if weight is not None else 0.0)
        frames.append(frame)
    a, b = frames
    ok = True
    for name in a.index:
        if name not in b.index:
            print(f"MISSING case {name}")
            ok = False
            continue
        change = float(b.undershoot[name] - a.undershoot[name])
        verdict = "worse  " if change > tolerance else ("better " if change < -tolerance else "same   ")
        line = f"{verdict} {name}: {a.undershoot[name]:.6f} -> {b.undershoot[name]:.6f} l ({change:+.2e})"
        if pd.notna(a.cost[name]):
            cost_change = float(b.cost[name] - a.cost[name])
            flag = "; cost worse" if cost_change > tolerance else ""
            line += f"; cost {a.cost[name]:.6f} -> {b.cost[name]:.6f} ({cost_change:+.2e}){flag}"
        print(line)
        ok &= change <= tolerance
    return ok


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("baseline", type=Path)
    parser.add_argument("new", type=Path)
    parser.add_argument("--rtol", type=float, default=1e-9)
    parser.add_argument("--undershoot-tol", type=float, default=1e-3)
    args = parser.parse_args(argv)
    ok = compare_chapter_1_2(args.baseline, args.new, args.rtol)
    ok &= compare_undershoots(args.baseline, args.new, args.undershoot_tol)
    print("no number moved the wrong way" if ok else "SOME NUMBERS MOVED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
