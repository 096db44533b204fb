"""Stage ``figures_search``: the spread figure of one trajectory case's local optima (issue 19).

:func:`run` reads a case's search table (``results/trajectories/search/{case}.parquet``, one row
per solve of its global search, the search's record in the metadata), draws it with
:func:`perchpipe.report.figures.search.search_spread_figure` and writes the PNG.
"""

from __future__ import annotations

import logging
from pathlib import Path

from perchpipe.report.figures.search import search_spread_figure
from perchpipe.report.figures.style import save_figure
from perchpipe.tools.io import configure_job_log, read_parquet

__all__ = ["SEARCH_ARTIFACT", "SEARCH_COLUMNS", "run"]

_log = logging.getLogger(__name__)

#: Artifact kind of a case's search table (a sub-kind is accepted too).
SEARCH_ARTIFACT = "trajectories/search"
#: The columns the figure reads.
SEARCH_COLUMNS = ("start", "source", "stage", "success", "undershoot")


def run(*, table: str, output: str, case: str | None = None, log: str | None = None) -> None:
    """Rule ``figures_search``: the figure of the search table ``table`` written to ``output``
    (``case``: the title's case name, by default the table's file name)."""
    configure_job_log(log)
    frame, meta = read_parquet(table, expected=SEARCH_ARTIFACT)
    missing = [c for c in SEARCH_COLUMNS if c not in frame]
    if missing:
        raise ValueError(f"{table}: the search table lacks the columns {missing}")
    search = (meta.get("extra") or {}).get("search") or {}
    name = case or Path(table).stem
    _log.info(
        "search of %s: %d solves, best found by %s of %s starts",
        name,
        len(frame),
        search.get("best_found_by"),
        search.get("starts"),
    )
    save_figure(search_spread_figure(frame, name, search), output)
