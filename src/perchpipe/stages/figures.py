"""Stage of the ``figures_*`` rules: read the artifacts, draw one figure, write its PNG.

The figures themselves live in :mod:`perchpipe.report.figures` (one module per chapter) and only
draw frames; this module is the one that reads Parquet artifacts for them. One entry point per
rule family: :func:`render_wing_figure`, :func:`render_polar_figure`, :func:`render_aero_figure`,
:func:`render_stability_figure`, :func:`render_trim_or_simulation_figure`,
:func:`render_calibration_figure` and :func:`trajectory_figure`; each takes the job's ``log``
file, which receives perchpipe's log records.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from perchpipe.report.figures.calibration import calibration_figure
from perchpipe.report.figures.ch1 import WING_FIGURES
from perchpipe.report.figures.ch2_aero import AERO_FIGURES, section_lift_figure
from perchpipe.report.figures.ch2_flight import (
    SIMULATION_FIGURES,
    TRIM_FIGURES,
    eigenvalues_alpha_figure,
    eigenvalues_maneuvers_figure,
)
from perchpipe.report.figures.ch3 import TRAJECTORY_RENDERERS, TrajectoryCase, select_cases
from perchpipe.report.figures.names import TRAJECTORY_FIGURES
from perchpipe.report.figures.style import save_figure
from perchpipe.tools.io import configure_job_log, read_parquet

__all__ = [
    "AERO_FIGURES",
    "SIMULATION_FIGURES",
    "TRAJECTORY_FIGURES",
    "TRIM_FIGURES",
    "WING_FIGURES",
    "TrajectoryArtifacts",
    "render_aero_figure",
    "render_calibration_figure",
    "render_polar_figure",
    "render_simulation_figure",
    "render_stability_figure",
    "render_trim_figure",
    "render_trim_or_simulation_figure",
    "render_wing_figure",
    "trajectory_figure",
]

_log = logging.getLogger(__name__)


def render_wing_figure(*, name: str, inputs: Mapping[str, str], output: str, log: str | None = None) -> None:
    """Render wing-study figure ``name`` (Figs 1.3-1.9, Table 1.1) from the artifacts ``inputs`` ({product: path})."""
    configure_job_log(log)
    if name not in WING_FIGURES:
        raise ValueError(f"unknown wing-study figure {name!r}; expected one of {sorted(WING_FIGURES)}")
    frames = {product: read_parquet(path, expected=f"wing_study/{product}")[0] for product, path in inputs.items()}
    save_figure(WING_FIGURES[name](frames), output)


def render_polar_figure(*, inputs: Mapping[str, str], output: str, log: str | None = None) -> None:
    """Render Fig. 2.3 from the polar artifacts in ``inputs`` ({airfoil key: path}).

    Legend labels are ``"<key>: <airfoil name>"`` from each artifact's metadata.
    """
    configure_job_log(log)
    frames = {}
    for key, path in inputs.items():
        df, meta = read_parquet(path, expected="polars")
        name = (meta.get("extra") or {}).get("name")
        frames[f"{key}: {name}" if name and name != key else key] = df
    save_figure(section_lift_figure(frames), output)


def render_aero_figure(
    *, name: str, inputs: Mapping[str, str], aircraft: Mapping[str, Any], output: str, log: str | None = None
) -> None:
    """Render Fig. 2.2, 2.7 or 2.8 (``name``) from the aero artifacts (``inputs``) and the aircraft definition."""
    configure_job_log(log)
    if name not in AERO_FIGURES:
        raise ValueError(f"unknown aero figure {name!r}; expected one of {sorted(AERO_FIGURES)}")
    frames = {k: read_parquet(p, expected=f"aero/{k}")[0] for k, p in inputs.items()}
    save_figure(AERO_FIGURES[name](frames, aircraft), output)


def render_calibration_figure(*, targets: str, output: str, log: str | None = None) -> None:
    """The calibration's targets published / uncalibrated / calibrated (rule ``figures_calibration``, issue 18)."""
    configure_job_log(log)
    save_figure(calibration_figure(read_parquet(targets, expected="calibration/targets")[0]), output)


def render_stability_figure(
    *, name: str, inputs: Mapping[str, str], output: str, flaperon_deg: float = 5.0, log: str | None = None
) -> None:
    """Render Fig. 2.10 or 2.13 (``name``) from the stability artifacts (``inputs``: eigenvalues, plants)."""
    configure_job_log(log)
    frames = {k: read_parquet(p, expected=f"stability/{k}")[0] for k, p in inputs.items()}
    if name == "fig_2_10_eigenvalues_alpha":
        fig = eigenvalues_alpha_figure(frames["eigenvalues"], flaperon_deg)
    elif name == "fig_2_13_eigenvalues_maneuvers":
        fig = eigenvalues_maneuvers_figure(frames["eigenvalues"], frames["plants"])
    else:
        raise ValueError(
            f"unknown stability figure {name!r}; expected fig_2_10_eigenvalues_alpha or fig_2_13_eigenvalues_maneuvers"
        )
    save_figure(fig, output)


def render_trim_figure(*, name: str, inputs: Mapping[str, str], output: str) -> None:
    """Render trim figure ``name`` (Figs 2.9, 2.11, 2.12) from ``inputs`` ({"sweep"|"maneuvers": path})."""
    if name not in TRIM_FIGURES:
        raise ValueError(f"unknown trim figure {name!r}; expected one of {sorted(TRIM_FIGURES)}")
    save_figure(TRIM_FIGURES[name]({k: read_parquet(p, expected=f"trim/{k}") for k, p in inputs.items()}), output)


def render_simulation_figure(*, name: str, inputs: Mapping[str, str], output: str) -> None:
    """Render simulation figure ``name`` (Figs 2.14-2.16) from ``inputs`` ({case: path})."""
    if name not in SIMULATION_FIGURES:
        raise ValueError(f"unknown simulation figure {name!r}; expected one of {sorted(SIMULATION_FIGURES)}")
    frames = {k: read_parquet(p, expected="simulation") for k, p in inputs.items()}
    save_figure(SIMULATION_FIGURES[name](frames), output)


def render_trim_or_simulation_figure(
    *, name: str, inputs: Mapping[str, str], output: str, log: str | None = None
) -> None:
    """Entry point of rules figures_trim and figures_simulate: a trim figure by name, else a simulation figure."""
    configure_job_log(log)
    render = render_trim_figure if name in TRIM_FIGURES else render_simulation_figure
    render(name=name, inputs=inputs, output=output)


# --- Chapter 3 -----------------------------------------------------------------------------


def _baseline(summary_meta: Mapping[str, Any], paths: Mapping[str, Path]) -> dict[str, float]:
    """The sweeps' baseline (config ``trajectories.baseline``) from the summary's or a case's metadata."""
    metas = [summary_meta]
    if paths:
        metas.append(read_parquet(next(iter(paths.values())), expected="trajectories/case")[1])
    for meta in metas:
        base = (meta.get("config") or {}).get("trajectories", {}).get("baseline")
        if base:
            return {k: float(base[k]) for k in ("thrust_to_weight", "alpha_max_deg", "final_speed")}
    raise ValueError("trajectory figures: no config trajectories.baseline in the metadata of the summary or the cases")


class TrajectoryArtifacts:
    """The study's summary and case files (a :class:`perchpipe.report.figures.ch3.TrajectoryData`).

    ``cases`` are the paths of the case files; a file's stem is the case name of its summary row.
    A case's frame is read once, when a figure needs it.
    """

    def __init__(self, summary: str | Path, cases: Sequence[str | Path]) -> None:
        frame, meta = read_parquet(summary, expected="trajectories/summary")
        self.paths: dict[str, Path] = {Path(p).stem: Path(p) for p in cases}
        self.baseline = _baseline(meta, self.paths)
        frame = frame.copy()
        frame["success"] = frame["success"].astype("boolean").fillna(False).astype(bool)
        frame["status"] = frame["status"].fillna("unknown").astype(str)
        self.summary = frame
        self._frames: dict[str, pd.DataFrame] = {}

    def frame(self, name: str) -> pd.DataFrame:
        """Time histories of case ``name``."""
        if name not in self._frames:
            self._frames[name] = read_parquet(self.paths[name], expected="trajectories/case")[0]
        return self._frames[name]

    def case_extra(self, name: str) -> Mapping[str, Any]:
        """The ``extra`` metadata of case ``name``'s file (e.g. Fig. 3.8's ``start_speed_family``)."""
        return read_parquet(self.paths[name], expected="trajectories/case")[1].get("extra", {})

    def select(self, kinds: str | Sequence[str], sweep: str) -> list[TrajectoryCase]:
        """Cases of ``kinds`` in ``sweep``, in legend order (:func:`~perchpipe.report.figures.ch3.select_cases`).

        A selected case without a case file is left out with a warning.
        """
        sub = select_cases(self.summary, self.baseline, kinds, sweep)
        missing = ~sub["name"].isin(list(self.paths))
        if missing.any():
            _log.warning("trajectory figures: no case file for %s; not drawn", ", ".join(sub["name"][missing]))
        return [(row, self.frame(row["name"])) for _, row in sub[~missing].iterrows()]


def trajectory_figure(fig: str, *, summary: str, cases: list[str], output: str, log: str | None = None) -> None:
    """Render Chapter 3 figure ``fig`` (Figs 3.3, 3.8-3.23, one of :data:`TRAJECTORY_FIGURES`) to ``output``.

    ``summary`` is results/trajectories/summary.parquet, ``cases`` the case files
    (results/trajectories/{name}.parquet). A figure whose sweep has no case in the config is
    drawn empty with a note; unsolved cases are drawn grey and dashed.
    """
    configure_job_log(log)
    if fig not in TRAJECTORY_RENDERERS:
        raise ValueError(f"unknown trajectory figure {fig!r}; expected one of {TRAJECTORY_FIGURES}")
    save_figure(TRAJECTORY_RENDERERS[fig](TrajectoryArtifacts(summary, cases)), output)
