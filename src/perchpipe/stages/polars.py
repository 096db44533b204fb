"""Stage ``airfoil_polars``: one airfoil's section polar, from NeuralFoil or a user polar file.

:func:`run` turns the job's config slice (``{"airfoil": <airfoils.<key>>, "polar_grid": ...}``,
the grid only for ``source: neuralfoil``) into :class:`NeuralFoilSource` or
:class:`FileSource` once, builds the :class:`perchpipe.aero.polars.PolarTable` and writes
``results/polars/{airfoil}.parquet`` in long form (:data:`perchpipe.aero.polars.COLUMNS`), with the
source's settings and a summary (cl_max, its alpha, lift slope, zero-lift angle) in the metadata.
"""

from __future__ import annotations

import dataclasses
import hashlib
import logging
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from perchpipe.aero.neuralfoil import neuralfoil_polar, package_version
from perchpipe.aero.polar_files import read_polar_file
from perchpipe.aero.polars import PolarTable, alpha_grid
from perchpipe.tools.io import configure_job_log, write_parquet

__all__ = ["FileSource", "NeuralFoilSource", "PolarGrid", "build_table", "polar_source", "run", "summary"]

#: Schema version of the polar artifact.
SCHEMA_VERSION = 1


@dataclasses.dataclass(frozen=True)
class PolarGrid:
    """``polar_grid``: the NeuralFoil grid (alpha as start/stop/step, deg) and its settings."""

    alpha_deg: Mapping[str, float]
    flap_deg: tuple[float, ...]
    reynolds: tuple[float, ...]
    model_size: str
    n_crit: float

    @classmethod
    def from_config(cls, grid: Mapping[str, Any]) -> PolarGrid:
        return cls(
            alpha_deg={k: float(grid["alpha_deg"][k]) for k in ("start", "stop", "step")},
            flap_deg=tuple(float(v) for v in grid["flap_deg"]),
            reynolds=tuple(float(v) for v in grid["reynolds"]),
            model_size=str(grid["model_size"]),
            n_crit=float(grid["n_crit"]),
        )


@dataclasses.dataclass(frozen=True)
class NeuralFoilSource:
    """An ``airfoils.<key>`` entry with ``source: neuralfoil``: coordinates by name or .dat path, flap hinge."""

    airfoil_name: str
    hinge_x_over_c: float
    grid: PolarGrid


@dataclasses.dataclass(frozen=True)
class FileSource:
    """An ``airfoils.<key>`` entry with ``source: file``: the polar file, its Re if it states none, a label."""

    path: Path
    reynolds: float | None = None
    airfoil_name: str | None = None


def polar_source(cfg: Mapping[str, Any]) -> NeuralFoilSource | FileSource:
    """The typed source of a job's config slice ``{"airfoil": entry[, "polar_grid": grid]}``."""
    entry = cfg["airfoil"]
    source = entry["source"]
    if source == "neuralfoil":
        grid = cfg.get("polar_grid")  # only a NeuralFoil job's slice carries the grid
        if grid is None:
            raise ValueError("a neuralfoil polar needs the polar_grid config")
        return NeuralFoilSource(str(entry["name"]), float(entry["hinge_x_over_c"]), PolarGrid.from_config(grid))
    if source == "file":
        reynolds = entry.get("reynolds")  # optional, no default: a CSV without Re stays Re-independent
        name = entry.get("name")  # optional label
        return FileSource(
            Path(str(entry["path"])),
            None if reynolds is None else float(reynolds),
            None if name is None else str(name),
        )
    raise ValueError(f"unknown polar source {source!r}; expected 'neuralfoil' or 'file'")


def build_table(source: NeuralFoilSource | FileSource) -> tuple[PolarTable, dict[str, Any]]:
    """The polar of one source and the settings recorded with it: ``(table, settings)``."""
    if isinstance(source, NeuralFoilSource):
        grid = source.grid
        table = neuralfoil_polar(
            source.airfoil_name,
            alpha_deg=alpha_grid(grid.alpha_deg),
            flap_deg=grid.flap_deg,
            reynolds=grid.reynolds,
            hinge_x_over_c=source.hinge_x_over_c,
            model_size=grid.model_size,
            n_crit=grid.n_crit,
        )
        settings = {
            "source": "neuralfoil",
            "airfoil_name": source.airfoil_name,
            "hinge_x_over_c": source.hinge_x_over_c,
            "model_size": grid.model_size,
            "n_crit": grid.n_crit,
            "neuralfoil_version": package_version("neuralfoil"),
            "aerosandbox_version": package_version("aerosandbox"),
            "flap_convention": "positive trailing edge down; asb.Airfoil.add_control_surface",
            "description": table.source,
        }
        return table, settings
    path = source.path
    table = read_polar_file(path, reynolds=source.reynolds)
    settings = {
        "source": "file",
        "path": str(path),
        "sha256": hashlib.sha256(path.read_bytes()).hexdigest(),
        "description": table.source,
    }
    if source.airfoil_name is not None:
        settings["airfoil_name"] = source.airfoil_name
    return table, settings


def summary(table: PolarTable) -> pd.DataFrame:
    """cl_max, its alpha, lift slope and zero-lift angle at each Re, flap nearest 0°."""
    flap = float(table.flap_deg[np.argmin(np.abs(table.flap_deg))])
    rows = []
    lo, hi = max(-2.0, table.alpha_deg[0]), min(6.0, table.alpha_deg[-1])
    for r in table.reynolds:
        clmax, a_clmax = table.cl_max(flap, r)
        slope, a0 = table.linear_fit((lo, hi), flap, r) if lo < hi else (math.nan, math.nan)
        rows.append(
            {
                "flap_deg": flap,
                "Re": r,
                "cl_max": clmax,
                "alpha_cl_max_deg": a_clmax,
                "lift_slope_per_rad": slope,
                "alpha_zero_lift_deg": a0,
            }
        )
    return pd.DataFrame(rows)


def run(*, airfoil: str, cfg: Mapping[str, Any], output: str, log: str | None = None) -> PolarTable:
    """Rule ``airfoil_polars``: build the polar of ``airfoil`` from its config slice, write ``output``.

    Writes the long form with the source and its settings in the metadata ``extra`` and logs a
    summary (cl_max, its alpha, lift slope, alpha_0L).
    """
    configure_job_log(log)
    logger = logging.getLogger("perchpipe.aero.polars")
    try:
        table, settings = build_table(polar_source(cfg))
    except Exception as exc:  # the reason belongs in the job's log too, not only on stderr
        logger.error("airfoil %s: %s", airfoil, exc)
        raise
    df = table.to_frame()
    summ = summary(table)
    nf_, nr_, na_ = table.shape
    extra: dict[str, Any] = {
        **settings,
        "airfoil": airfoil,
        "name": table.name,
        "grid": {"n_flap": nf_, "n_Re": nr_, "n_alpha": na_},
        "units": "alpha_deg, flap_deg in degrees (flap positive trailing edge down); Re on the chord; "
        "cl, cd, cm about the quarter chord, cm positive nose up; confidence 0..1 (NaN: not estimated)",
        "alpha_extrapolation": "none: PolarTable.curves clamps alpha to the table's range",
        "summary": [
            {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in row.items()}
            for row in summ.to_dict(orient="records")
        ],
    }
    write_parquet(df, output, artifact="polars/airfoil", config_slice=cfg, schema_version=SCHEMA_VERSION, extra=extra)
    logger.info("airfoil %s: %s", airfoil, table.source)
    logger.info("grid: %d flap x %d Re x %d alpha (%g..%g deg)", nf_, nr_, na_, table.alpha_deg[0], table.alpha_deg[-1])
    with pd.option_context("display.width", 140, "display.max_columns", 20):
        logger.info(
            "summary at flap %g deg:\n%s", summ["flap_deg"].iloc[0], summ.to_string(index=False, float_format="%.4g")
        )
    if table.confidence is not None:
        conf = table.confidence
        logger.info(
            "NeuralFoil analysis_confidence: min %.3g, median %.3g; %.1f %% of points below 0.5",
            conf.min(),
            np.median(conf),
            100.0 * np.mean(conf < 0.5),
        )
    if nf_ == 1:
        logger.warning(
            "the polar has one flap deflection (%g deg): flap deflections will not change it", table.flap_deg[0]
        )
    logger.info("wrote %s: %d rows", output, len(df))
    return table
