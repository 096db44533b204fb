"""Figure of the calibration stage: each target published, uncalibrated and calibrated (issue 18).

One panel per number target (the published value with its range or ±sigma band, the uncalibrated
and the calibrated aircraft's metric) and a last panel listing the qualitative targets' verdicts
before and after. Draws frames only (``results/calibration/targets.parquet``).
"""

from __future__ import annotations

import math
import re

import numpy as np
import pandas as pd

from perchpipe.report.figures.style import plt

__all__ = ["calibration_figure"]


def calibration_figure(targets: pd.DataFrame) -> plt.Figure:
    """The targets frame of the calibration stage as one figure (see the module doc)."""
    numbers = targets[targets["kind"] == "number"]
    others = targets[targets["kind"] != "number"]
    n = len(numbers) + 1
    cols = min(n, 4)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, 2.9 * rows), squeeze=False)
    flat = list(axes.ravel())
    for ax, t in zip(flat, numbers.itertuples()):
        lo, hi = (
            (t.published_min, t.published_max)
            if np.isfinite(t.published_min) and np.isfinite(t.published_max)
            else (t.published - t.sigma, t.published + t.sigma)
        )
        ax.axhspan(lo, hi, color="0.85", label="published range" if np.isfinite(t.published_min) else "published ± σ")
        ax.axhline(t.published, color="k", lw=1.5, label="published")
        ax.plot([0], [t.uncalibrated], "s", color="tab:red", ms=8, label="uncalibrated")
        ax.plot([1], [t.calibrated], "o", color="tab:blue", ms=8, label="calibrated")
        ax.set_xticks([0, 1], ["uncal.", "cal."])
        ax.set_xlim(-0.6, 1.6)
        ax.set_title(re.sub(r"^fig_(\d+)_(\d+)\.", r"Fig. \1.\2: ", t.id).replace("_", " "), fontsize=8)
        ax.set_ylabel(t.unit, fontsize=8)
        ax.tick_params(labelsize=7)
    flat[0].legend(fontsize=6, loc="best")
    text_ax = flat[len(numbers)]
    text_ax.axis("off")
    lines = ["qualitative targets: uncalibrated → calibrated"]
    lines += [f"{t.id}: {t.uncalibrated_verdict} → {t.calibrated_verdict}" for t in others.itertuples()]
    text_ax.text(0.0, 1.0, "\n".join(lines), va="top", ha="left", fontsize=6.5, family="monospace")
    for ax in flat[len(numbers) + 1 :]:
        ax.axis("off")
    fig.suptitle("Calibration: Chapter 2 targets, published / uncalibrated / calibrated", fontsize=10)
    fig.tight_layout()
    return fig
