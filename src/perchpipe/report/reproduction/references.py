"""The dissertation's published values and qualitative claims, each with its source (Table/Fig. number).

They are read from the shipped reference tables ``resources/dissertation/published.csv`` and
``claims.csv`` (see :mod:`perchpipe.report.reproduction` for their columns) and validated on
load: a tolerance kind or check that is unknown, or a claim decided by an evaluator that does not
exist, names its file and line.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import pandas as pd

from perchpipe.report.reproduction.verdicts import CHECKS, EVALUATORS, TOLERANCE_KINDS

__all__ = ["Claim", "Published", "Reference"]

PUBLISHED_COLUMNS = (
    "id",
    "chapter",
    "item",
    "published",
    "published_max",
    "unit",
    "tolerance_kind",
    "tolerance",
    "source",
)
CLAIM_COLUMNS = ("id", "chapter", "figure", "statement", "source", "check", "threshold", "criterion")


@dataclass(frozen=True)
class Published:
    """One row of published.csv."""

    id: str
    chapter: int
    item: str
    value: float | None
    value_max: float | None
    unit: str
    kind: str
    tolerance: float | None
    source: str


@dataclass(frozen=True)
class Claim:
    """One row of claims.csv."""

    id: str
    chapter: int
    figure: str
    statement: str
    source: str
    check: str
    threshold: float | None
    criterion: str


def _optional_float(text: str, where: str) -> float | None:
    """A number from a CSV cell (None for an empty cell); ``where`` names the file and line on error."""
    text = text.strip()
    if not text:
        return None
    try:
        return float(text)
    except ValueError:
        raise ValueError(f"{where}: not a number: {text!r}") from None


def _read_csv(path: str, columns: Sequence[str]) -> pd.DataFrame:
    """A reference table as text columns, checked for its ``columns`` and unique ids."""
    frame = pd.read_csv(path, dtype=str, keep_default_na=False)
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise ValueError(f"{path}: missing column(s) {', '.join(missing)}")
    duplicated = frame["id"][frame["id"].duplicated()].tolist()
    if duplicated:
        raise ValueError(f"{path}: duplicate id(s) {', '.join(duplicated)}")
    return frame


class Reference:
    """The shipped reference tables (published numbers and claims), validated on load."""

    def __init__(self, published_csv: str, claims_csv: str) -> None:
        self.published_csv, self.claims_csv = published_csv, claims_csv
        self.published: dict[str, Published] = {}
        for i, r in _read_csv(published_csv, PUBLISHED_COLUMNS).iterrows():
            where = f"{published_csv}:{int(i) + 2}"
            if r["tolerance_kind"] not in TOLERANCE_KINDS:
                raise ValueError(
                    f"{where}: tolerance_kind {r['tolerance_kind']!r} is not one of {', '.join(TOLERANCE_KINDS)}"
                )
            self.published[r["id"]] = Published(
                r["id"],
                int(r["chapter"]),
                r["item"],
                _optional_float(r["published"], where),
                _optional_float(r["published_max"], where),
                r["unit"],
                r["tolerance_kind"],
                _optional_float(r["tolerance"], where),
                r["source"],
            )
        self.claims: dict[str, Claim] = {}
        for i, r in _read_csv(claims_csv, CLAIM_COLUMNS).iterrows():
            where = f"{claims_csv}:{int(i) + 2}"
            if r["check"] not in CHECKS:
                raise ValueError(f"{where}: check {r['check']!r} is not one of {', '.join(CHECKS)}")
            if r["check"] in ("artifact", "summary") and r["id"] not in EVALUATORS:
                raise ValueError(f"{where}: no evaluator for claim {r['id']!r} (check = {r['check']})")
            self.claims[r["id"]] = Claim(
                r["id"],
                int(r["chapter"]),
                r["figure"],
                r["statement"],
                r["source"],
                r["check"],
                _optional_float(r["threshold"], where),
                r["criterion"],
            )

    def value(self, rid: str) -> Published:
        """The published value of row ``rid`` (a KeyError naming the file when absent)."""
        try:
            return self.published[rid]
        except KeyError:
            raise KeyError(f"{self.published_csv}: no row with id {rid!r}") from None

    def claims_of(self, chapter: int, prefix: str = "") -> list[Claim]:
        """The claims of ``chapter`` whose id starts with ``prefix``, in file order."""
        return [c for c in self.claims.values() if c.chapter == chapter and c.id.startswith(prefix)]
