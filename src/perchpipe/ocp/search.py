"""Global search for one optimal-control problem: a seeded low-discrepancy design of starts,
coarse solves, the best few refined on the fine mesh, then monotonic basin hopping.

The problem is an :class:`Adapter` (point mass: :mod:`perchpipe.ocp.point_mass_search`; aircraft:
:mod:`perchpipe.ocp.aircraft_search`): it turns a design point u ∈ [0, 1]^d into an initial guess,
solves a guess on the coarse or the fine mesh, and perturbs a solution into a new guess. The search
is split so that Snakemake can spread it: :func:`design` and :func:`run_batch` solve one batch of
the design (a job each), :func:`basin_hop` continues from the best of the batches (the gather job).

Monotonic basin hopping (MBH) as pygmo's ``mbh`` uses it for space-trajectory design: perturb the
incumbent, re-solve locally, keep the result only if it is better; stop after ``patience``
consecutive hops without improvement or ``hops`` in all. Every solve is a row of the local-optimum
table (:data:`TABLE_COLUMNS`); wall times are kept apart (:attr:`Solve.wall_time_s`), since the
table is an artifact and must not change from run to run.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray
from scipy.stats import qmc

FloatArray = NDArray[np.float64]

#: columns of a local-optimum table, in order (then u_0 .. u_{d-1}, the design coordinates)
TABLE_COLUMNS = (
    "start",
    "source",
    "batch",
    "stage",
    "parent",
    "success",
    "status",
    "undershoot",
    "dive_altitude",
    "objective",
    "start_speed",
    "climb_time",
    "iterations",
    "active_bounds",
)


@dataclass(frozen=True)
class SearchSettings:
    """How one case is searched (``trajectories.search`` of the config, per case class).

    ``starts`` design points (scrambled Sobol, ``seed``) over ``batches`` jobs; each batch refines its
    ``refine`` best coarse optima on the fine mesh; the gather then hops from the best: at most
    ``hops`` perturbations of relative size ``hop_scale``, stopping after ``patience`` in a row that
    did not improve the objective by more than ``tolerance`` (l). A start "reaches the best" when its
    fine optimum is within ``tolerance`` of the case's optimum."""

    starts: int
    batches: int
    refine: int
    hops: int
    patience: int
    hop_scale: float
    tolerance: float
    seed: int

    def __post_init__(self) -> None:
        if self.starts < 1 or self.batches < 1 or self.refine < 1:
            raise ValueError("search: starts, batches and refine must be >= 1")
        if self.batches > self.starts:
            raise ValueError(f"search: {self.batches} batches for {self.starts} starts")
        if self.hops < 0 or self.patience < 1 or self.hop_scale <= 0 or self.tolerance <= 0:
            raise ValueError("search: hops >= 0, patience >= 1, hop_scale > 0 and tolerance > 0 required")

    def stopping_rule(self) -> str:
        """The stopping rule, in words (recorded with every case)."""
        return (
            f"{self.starts} design starts (scrambled Sobol, seed {self.seed}) on the coarse mesh, the "
            f"{self.refine} best of each of {self.batches} batches refined on the fine mesh; then monotonic "
            f"basin hopping from the best until {self.patience} hops in a row improve the objective by no more "
            f"than {self.tolerance:g} l, or {self.hops} hops are spent"
        )


@dataclass(frozen=True, eq=False)
class Solve:
    """One local solve: its outcome, the solution (adapter-specific, for refinement and hops) and
    the bounds active at it (names)."""

    success: bool
    status: str
    undershoot: float
    dive_altitude: float
    objective: float
    start_speed: float
    climb_time: float
    iterations: int
    wall_time_s: float
    solution: Any = field(repr=False)
    active_bounds: tuple[str, ...] = ()

    def better_than(self, other: Solve | None, tolerance: float = 0.0) -> bool:
        """Success first, then a lower objective by more than ``tolerance``."""
        if other is None:
            return True
        if self.success != other.success:
            return self.success
        return self.objective < other.objective - tolerance


class Adapter(Protocol):
    """A problem as the search sees it."""

    #: names of the design coordinates (its dimension is their number)
    dimensions: tuple[str, ...]

    def guess(self, u: FloatArray) -> Any:
        """An initial guess from design point ``u`` ∈ [0, 1]^d."""

    def solve(self, guess: Any, stage: str) -> Solve:
        """A local solve from ``guess`` on the ``"coarse"`` or ``"fine"`` mesh."""

    def perturb(self, solve: Solve, rng: np.random.Generator, scale: float) -> Any:
        """A guess near ``solve``'s solution (a basin hop of relative size ``scale``)."""


def design(settings: SearchSettings, dimension: int) -> FloatArray:
    """The case's design points: ``settings.starts`` points of a scrambled Sobol sequence in
    [0, 1]^dimension (seeded: the same points on every run and machine)."""
    sampler = qmc.Sobol(dimension, scramble=True, seed=settings.seed)
    m = int(np.ceil(np.log2(max(settings.starts, 2))))
    return sampler.random_base2(m)[: settings.starts]


def batch_indices(settings: SearchSettings, batch: int) -> list[int]:
    """The design starts of batch ``batch`` (every ``batches``-th, so each batch spans the design)."""
    if not 0 <= batch < settings.batches:
        raise ValueError(f"batch {batch} is not in 0..{settings.batches - 1}")
    return list(range(batch, settings.starts, settings.batches))


def row(solve: Solve, *, start: int, source: str, batch: int, stage: str, parent: int, u: Sequence[float]) -> dict:
    """A local-optimum table row (:data:`TABLE_COLUMNS` and u_i) of ``solve``."""
    out = {
        "start": int(start),
        "source": source,
        "batch": int(batch),
        "stage": stage,
        "parent": int(parent),
        "success": bool(solve.success),
        "status": str(solve.status),
        "undershoot": float(solve.undershoot),
        "dive_altitude": float(solve.dive_altitude),
        "objective": float(solve.objective),
        "start_speed": float(solve.start_speed),
        "climb_time": float(solve.climb_time),
        "iterations": int(solve.iterations),
        "active_bounds": ",".join(solve.active_bounds),
    }
    out.update({f"u_{i}": float(v) for i, v in enumerate(u)})
    return out


@dataclass(frozen=True)
class BatchResult:
    """A batch's rows (table and times, in the same order) and its best fine solve."""

    rows: list[dict[str, Any]]
    times_s: list[float]
    best: Solve | None


def run_batch(
    adapter: Adapter,
    settings: SearchSettings,
    batch: int,
    log: Callable[[str], None] = lambda _: None,
) -> BatchResult:
    """Solve batch ``batch`` of the design on the coarse mesh, then refine its ``refine`` best coarse
    optima (converged ones first) on the fine mesh; returns its rows and its best fine solve."""
    points = design(settings, len(adapter.dimensions))
    rows, times, coarse = [], [], []
    nan_u = [float("nan")] * len(adapter.dimensions)
    for i in batch_indices(settings, batch):
        s = adapter.solve(adapter.guess(points[i]), "coarse")
        rows.append(row(s, start=i, source="design", batch=batch, stage="coarse", parent=-1, u=points[i]))
        times.append(s.wall_time_s)
        coarse.append((i, s))
        log(f"start {i} coarse: {s.status}, undershoot {s.undershoot:.4f}, objective {s.objective:.4f}")
    # converged coarse optima first (by objective); a batch with none refines its capped ones, so
    # a case always ends with a fine solve, failed or not, and says so
    ranked = sorted(coarse, key=lambda c: (not c[1].success, c[1].objective))
    best: Solve | None = None
    for i, s in ranked[: settings.refine]:
        f = adapter.solve(s.solution, "fine")
        rows.append(row(f, start=i, source="design", batch=batch, stage="fine", parent=i, u=nan_u))
        times.append(f.wall_time_s)
        log(f"start {i} fine: {f.status}, undershoot {f.undershoot:.4f}, objective {f.objective:.4f}")
        if f.better_than(best):
            best = f
    return BatchResult(rows, times, best)


def basin_hop(
    adapter: Adapter,
    settings: SearchSettings,
    incumbent: Solve,
    first_index: int,
    parent: int,
    log: Callable[[str], None] = lambda _: None,
) -> tuple[Solve, list[dict[str, Any]], list[float], int]:
    """Monotonic basin hopping from ``incumbent`` (a fine solve; ``parent`` its start index): hops
    numbered from ``first_index``, each a fine solve from :meth:`Adapter.perturb`, kept if better by
    more than ``settings.tolerance``. Returns the final incumbent, the hops' rows and times, and how
    many hops improved it. Seeded (``settings.seed``): the same hops on every run."""
    rng = np.random.default_rng([settings.seed, 1])
    rows, times, improved, idle = [], [], 0, 0
    nan_u = [float("nan")] * len(adapter.dimensions)
    for k in range(settings.hops):
        if idle >= settings.patience:
            break
        s = adapter.solve(adapter.perturb(incumbent, rng, settings.hop_scale), "fine")
        rows.append(row(s, start=first_index + k, source="hop", batch=-1, stage="fine", parent=parent, u=nan_u))
        times.append(s.wall_time_s)
        if s.success and s.better_than(incumbent, settings.tolerance):
            log(f"hop {k}: {s.objective:.5f} < {incumbent.objective:.5f}, kept")
            incumbent, parent, idle = s, first_index + k, 0
            improved += 1
        else:
            log(f"hop {k}: {s.status}, objective {s.objective:.5f}, not better")
            idle += 1
    return incumbent, rows, times, improved


def restart(
    adapter: Adapter,
    incumbent: Solve,
    guesses: Sequence[Any],
    first_index: int,
    parent: int,
    tolerance: float,
    source: str,
) -> tuple[Solve, list[dict[str, Any]], list[float]]:
    """Fine solves from ``guesses`` (rows numbered from ``first_index``, ``source``, ``parent``), each
    kept if it converged and beats the incumbent by more than ``tolerance``: a case's finishing
    restarts (the dive restarts of both classes). Returns the best, the rows and their times."""
    rows, times = [], []
    nan_u = [float("nan")] * len(adapter.dimensions)
    for k, guess in enumerate(guesses):
        s = adapter.solve(guess, "fine")
        rows.append(row(s, start=first_index + k, source=source, batch=-1, stage="fine", parent=parent, u=nan_u))
        times.append(s.wall_time_s)
        if s.success and s.better_than(incumbent, tolerance):
            incumbent = s
    return incumbent, rows, times


def mark_best(rows: list[dict[str, Any]], best_objective: float, tolerance: float) -> list[dict[str, Any]]:
    """``reaches_best`` on every row: a successful fine solve within ``tolerance`` of the optimum."""
    return [
        {
            **r,
            "reaches_best": bool(
                r["stage"] == "fine" and r["success"] and r["objective"] <= best_objective + tolerance
            ),
        }
        for r in rows
    ]


def summary(rows: Sequence[dict[str, Any]], settings: SearchSettings, hops_improved: int) -> dict[str, Any]:
    """The search record of a case: starts, solved, how many starts reached the best, the hops."""
    design_fine = [r for r in rows if r["source"] == "design" and r["stage"] == "fine"]
    coarse = [r for r in rows if r["stage"] == "coarse"]
    hops = [r for r in rows if r["source"] == "hop"]
    best = [r for r in rows if r.get("reaches_best")]
    best_row = min(
        (r for r in rows if r["stage"] == "fine" and r["success"]), key=lambda r: r["objective"], default=None
    )
    return {
        "starts": settings.starts,
        "solved": sum(bool(r["success"]) for r in coarse),
        "refined": len(design_fine),
        "best_found_by": len({r["start"] for r in best if r["source"] == "design"}),
        "hops": len(hops),
        "hops_improved": int(hops_improved),
        "hops_reaching_best": sum(bool(r.get("reaches_best")) for r in hops),
        "tolerance": settings.tolerance,
        "stopping_rule": settings.stopping_rule(),
        "best_source": None if best_row is None else best_row["source"],
        "best_start": None if best_row is None else int(best_row["start"]),
    }
