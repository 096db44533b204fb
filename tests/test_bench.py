"""bench/ stays runnable: its modules import, and the study comparison judges what it should."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[1]


def _load(name: str):
    spec = importlib.util.spec_from_file_location(f"bench_{name}", ROOT / "bench" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_bench_run_imports_and_lists_its_benchmarks() -> None:
    """In a subprocess: bench/run.py pins the BLAS and OpenMP threads to one in os.environ, and in
    this process that would change the thread count of every later IPOPT solve (and with it which
    local optimum a multimodal NLP finds: docs/decisions.md)."""
    code = (
        "import importlib.util, sys; spec = importlib.util.spec_from_file_location('bench_run', sys.argv[1]); "
        "m = importlib.util.module_from_spec(spec); spec.loader.exec_module(m); "
        "print(' '.join(n for n in dir(m) if n.startswith('bench_')))"
    )
    out = subprocess.run([sys.executable, "-c", code, str(ROOT / "bench" / "run.py")], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split(), "bench/run.py defines no bench_* function"


def _tree(root: Path, cl: float, undershoot: float) -> Path:
    (root / "trim").mkdir(parents=True)
    (root / "trajectories").mkdir()
    pd.DataFrame({"alpha_deg": [0.0, 5.0], "CL": [0.1, cl], "status": ["trimmed", "trimmed"]}).to_parquet(
        root / "trim" / "sweep.parquet"
    )
    summary = {"name": ["a", "b"], "kind": ["point_mass", "morphing"], "undershoot": [1.0, undershoot]}
    pd.DataFrame({**summary, "dive_altitude": [0.0, 0.0]}).to_parquet(root / "trajectories" / "summary.parquet")
    return root


@pytest.mark.parametrize(
    ("cl", "undershoot", "ok"),
    [
        (0.6, 1.2, True),  # identical
        (float("nan"), 1.2, False),  # a value became NaN
        (0.6 * (1 + 1e-12), 1.2, True),  # Ch. 2 round-off below 1e-9
        (0.6 * (1 + 1e-6), 1.2, False),  # Ch. 2 moved
        (0.6, 1.2 + 5e-4, True),  # undershoot worse, but within 1e-3 l
        (0.6, 1.2 + 5e-3, False),  # undershoot worse beyond 1e-3 l
        (0.6, 0.9, True),  # undershoot better
    ],
)
def test_compare_results_verdicts(tmp_path: Path, cl: float, undershoot: float, ok: bool) -> None:
    compare = _load("compare_results")
    base = _tree(tmp_path / "base", 0.6, 1.2)
    new = _tree(tmp_path / "new", cl, undershoot)
    assert (compare.main([str(base), str(new)]) == 0) is ok
