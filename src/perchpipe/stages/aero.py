"""Stage of the aero rules: one shard of a component's table per job, then the gathered table.

The only part of the aerodynamic database that reads or writes files (Parquet artifacts
via :mod:`perchpipe.tools.io`); the rows' physics is :mod:`perchpipe.aero.tables`.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from perchpipe.aero.database import COMPONENTS, TAIL_AXES, WINGBODY_AXES, AeroDatabase
from perchpipe.aero.polars import PolarTable
from perchpipe.aero.tables import compute_tail, compute_wingbody, grid_values, setup, tail_cases, wingbody_cases
from perchpipe.aircraft import airframe as ac_mod
from perchpipe.tools.io import configure_job_log, read_parquet, write_parquet

log = logging.getLogger("perchpipe.stages.aero")


def parse_scatteritem(item: str) -> tuple[int, int]:
    """``"2-of-4"`` -> (1, 4): zero-based shard index and shard count."""
    try:
        index, count = item.split("-of-")
        i, n = int(index), int(count)
    except ValueError as exc:
        raise ValueError(f"scatter item {item!r} is not of the form 'K-of-N'") from exc
    if not 1 <= i <= n:
        raise ValueError(f"scatter item {item!r}: K must be in 1..N")
    return i - 1, n


def shard_slice(total: int, index: int, count: int) -> slice:
    """Contiguous, balanced slice of ``range(total)`` for shard ``index`` of ``count``."""
    bounds = np.linspace(0, total, count + 1).round().astype(int)
    return slice(int(bounds[index]), int(bounds[index + 1]))


def _load_polars(paths: Mapping[str, str]) -> dict[str, PolarTable]:
    return {name: PolarTable.from_frame(read_parquet(path, expected="polars")[0], name) for name, path in paths.items()}


def run_shard(
    *,
    component: str,
    scatteritem: str,
    cfg: Mapping[str, Any],
    geometry: Mapping[str, Any],
    polars: Mapping[str, str],
    output: str,
    log_path: str | None = None,
) -> pd.DataFrame:
    """Compute one shard of ``component`` ("wingbody" or "tail") and write it atomically.

    ``geometry`` holds the aircraft's ``wing`` (wing-body only) and ``tail`` sections;
    ``polars`` maps airfoil keys to polar artifacts.
    """
    if component not in COMPONENTS:
        raise ValueError(f"unknown aero component {component!r}; expected one of {COMPONENTS}")
    index, count = parse_scatteritem(scatteritem)
    configure_job_log(log_path)
    wing = ac_mod.wing_from_mapping(geometry["wing"]) if component == "wingbody" else None
    tail = ac_mod.tail_from_mapping(geometry["tail"])
    s = setup(component, wing, tail, _load_polars(polars), cfg)
    total = len(wingbody_cases(cfg)[0]) if component == "wingbody" else len(tail_cases(cfg)[0])
    rows = shard_slice(total, index, count)
    frame = (compute_wingbody if component == "wingbody" else compute_tail)(s, cfg, rows)
    bad = int((~frame["converged"]).sum())
    log.info("%s shard %d/%d: %d cases, %d not converged", component, index + 1, count, rows.stop - rows.start, bad)
    write_parquet(
        frame,
        output,
        artifact=f"aero/{component}_shard",
        config_slice={"aero": cfg, "geometry": geometry},
        extra={"shard": index, "shards": count},
    )
    return frame


def gather(
    *, component: str, inputs: Sequence[str], cfg: Mapping[str, Any], geometry: Mapping[str, Any], output: str
) -> pd.DataFrame:
    """Concatenate shards, check the grid is complete and unique, and write the table."""
    frames = [read_parquet(p, expected=f"aero/{component}_shard")[0] for p in inputs]
    table = pd.concat(frames, ignore_index=True)
    axes = list(WINGBODY_AXES if component == "wingbody" else TAIL_AXES)
    table = table.sort_values(axes, kind="stable").reset_index(drop=True)
    if component == "wingbody":
        grids = [grid_values(cfg["wingbody"][k]) for k in ("alpha_deg", "incidence_deg", "flaperon_deg", "boom_deg")]
    else:
        grids = [grid_values(cfg["tail"][k]) for k in ("alpha_deg", "elevator_deg")]
    expected = np.stack(np.meshgrid(*grids, indexing="ij"), axis=-1).reshape(-1, len(axes))
    got = table[axes].to_numpy(dtype=float)
    if got.shape != expected.shape or not np.allclose(got, expected, rtol=0, atol=1e-9):
        raise ValueError(
            f"{component}: gathered {len(table)} rows from {len(inputs)} shards, expected the complete grid of "
            f"{len(expected)} rows without duplicates (a shard is missing, stale or repeated)"
        )
    not_converged = int((~table["converged"]).sum())
    extra = {
        "axes": axes,
        "rows": len(table),
        "not_converged": not_converged,
        "coefficients": (
            "wing-body: S, mac, C_M about the nose (*_body: the centre body's share, the stations "
            "that do not rotate with i_w); tail: true tail area, C_M about its quarter chord"
        ),
    }
    write_parquet(
        table, output, artifact=f"aero/{component}", config_slice={"aero": cfg, "geometry": geometry}, extra=extra
    )
    return table


def read_database(wingbody_path: str, tail_path: str) -> AeroDatabase:
    """The aero database from the two gathered tables (each checked to be the artifact it should be)."""
    wb, wb_meta = read_parquet(wingbody_path, expected="aero/wingbody")
    tl, tl_meta = read_parquet(tail_path, expected="aero/tail")
    return AeroDatabase(wb, tl, {"wingbody": wb_meta, "tail": tl_meta})
