"""Shared styling of every figure (matplotlib without a screen, grid, resolution) and the PNG writer."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from perchpipe.tools.io import atomic_path  # noqa: E402

__all__ = ["plt", "save_figure"]

plt.rcParams.update({"figure.dpi": 120, "savefig.dpi": 150, "axes.grid": True, "grid.alpha": 0.3})


def save_figure(fig: plt.Figure, output: str | Path) -> None:
    """Write ``fig`` as a PNG to ``output`` atomically (no partial file on failure) and close it."""
    with atomic_path(output) as tmp:
        fig.savefig(tmp, format="png", bbox_inches="tight")
    plt.close(fig)
