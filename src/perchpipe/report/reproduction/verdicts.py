"""Tolerance logic and verdicts: how a published value or claim is judged against ours, one :class:`Row` each.

Also the registry of claim evaluators (:func:`evaluator`, filled by the ``evaluators_ch*``
modules on import) and the number formatting shared by every row.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import pandas as pd

if TYPE_CHECKING:
    from perchpipe.report.reproduction.inputs import ReportInputs
    from perchpipe.report.reproduction.references import Claim, Published

REPRODUCED, DIFFERS, NOT_REPRODUCIBLE, NOT_COMPUTED, NOT_CHECKED = (
    "reproduced",
    "differs",
    "not reproducible",
    "not computed",
    "not checked",
)
VERDICTS: tuple[str, ...] = (REPRODUCED, DIFFERS, NOT_REPRODUCIBLE, NOT_COMPUTED, NOT_CHECKED)
#: How a published number is compared with ours (column ``tolerance_kind`` of published.csv).
TOLERANCE_KINDS = ("rel", "abs", "range", "at_least", "covers", "equal_range", "not_given", "condition")
CHECKS = ("artifact", "orderings", "summary", "none")


@dataclass(frozen=True)
class Row:
    """One line of the report: a published value or claim against ours, with its verdict."""

    id: str
    item: str
    source: str
    published: str
    ours: str
    rel_diff: float | None
    tolerance: str
    verdict: str
    reason: str = ""

    def __post_init__(self) -> None:
        if self.verdict not in VERDICTS:
            raise ValueError(f"row {self.id}: unknown verdict {self.verdict!r}")


def is_nan(x: Any) -> bool:
    """Whether ``x`` is a missing number (None, NaN or a pandas NA); False for anything not number-like."""
    try:
        return x is None or (isinstance(x, float) and math.isnan(x)) or bool(pd.isna(x))
    except (TypeError, ValueError):
        return False


def fmt(x: Any, digits: int = 4) -> str:
    """A number with ``digits`` significant digits; "—" for None/NaN."""
    if is_nan(x):
        return "—"
    return f"{float(x):.{digits}g}"


def fmt_pct(x: float | None) -> str:
    """A relative difference as a signed percentage; "—" for None/NaN."""
    return "—" if x is None or is_nan(x) else f"{100.0 * x:+.2f} %"


def with_unit(value: str, unit: str) -> str:
    """``value`` followed by ``unit`` (none for a dimensionless or missing value)."""
    return value if unit in ("", "-") or value == "—" else f"{value} {unit}"


def published_text(p: Published, value: float | None = None) -> str:
    """The published cell of a row: the value (or ``value`` overriding it), a range, "≥ …" or "not given"."""
    v = p.value if value is None else value
    if p.kind in ("not_given",) or v is None:
        return "not given"
    if p.value_max is not None:
        return with_unit(f"{fmt(v)} … {fmt(p.value_max)}", p.unit)
    prefix = "≥ " if p.kind == "at_least" else ""
    return prefix + with_unit(fmt(v), p.unit)


def tolerance_text(p: Published) -> str:
    """The tolerance cell of a row, in words, from the row's tolerance kind."""
    tol = p.tolerance or 0.0
    if p.kind == "rel":
        return f"|rel. diff| ≤ {100 * tol:g} %"
    if p.kind == "abs":
        return "equal" if tol == 0 else f"|diff| ≤ {tol:g} {p.unit}".rstrip()
    if p.kind == "range":
        return f"inside the range ± {tol:g} {p.unit}".rstrip()
    if p.kind == "at_least":
        return "ours ≥ published"
    if p.kind == "covers":
        return "our grid spans the range"
    if p.kind == "equal_range":
        return "equal"
    return "—"


def compare(
    p: Published, ours: float | tuple[float, float], published: float | None = None
) -> tuple[float | None, bool]:
    """Relative difference and whether ``ours`` is within ``p``'s tolerance.

    ``published`` overrides ``p.value`` (for values the artifact carries). The relative
    difference is (ours - published)/|published|; for a range it is measured from the nearer end
    (0 inside), and it is None where it means nothing (a grid that spans a range).
    """
    pub = p.value if published is None else float(published)
    tol = p.tolerance or 0.0
    if p.kind in ("covers", "equal_range"):
        lo, hi = ours  # type: ignore[misc]
        assert pub is not None and p.value_max is not None
        if p.kind == "covers":
            return None, bool(lo <= pub + tol and hi >= p.value_max - tol)
        return None, bool(abs(lo - pub) <= tol and abs(hi - p.value_max) <= tol)
    o = float(ours)  # type: ignore[arg-type]
    if pub is None:
        raise ValueError(f"published value {p.id}: no number to compare with")
    if p.kind == "range":
        assert p.value_max is not None
        if pub <= o <= p.value_max:
            return 0.0, True
        end = pub if o < pub else p.value_max
        return ((o - end) / abs(end) if end else None), abs(o - end) <= tol
    rel = (o - pub) / abs(pub) if pub else None
    if p.kind == "rel":
        assert rel is not None, f"{p.id}: a relative tolerance needs a non-zero published value"
        return rel, abs(rel) <= tol
    if p.kind == "abs":
        return rel, abs(o - pub) <= tol
    if p.kind == "at_least":
        return rel, o >= pub - tol
    raise ValueError(f"published value {p.id}: tolerance_kind {p.kind!r} cannot be compared")


def value_row(
    p: Published,
    ours: float | tuple[float, float],
    ours_text: str,
    *,
    published: float | None = None,
    reason: Callable[[], str] | None = None,
    rid: str | None = None,
    item: str | None = None,
) -> Row:
    """A row comparing ``ours`` with published value ``p``; ``reason()`` is asked only if it differs."""
    rel, ok = compare(p, ours, published)
    return Row(
        rid or p.id,
        item or p.item,
        p.source,
        published_text(p, published),
        ours_text,
        rel,
        tolerance_text(p),
        REPRODUCED if ok else DIFFERS,
        "" if ok else (reason() if reason else ""),
    )


def missing_row(p: Published, why: str, rid: str | None = None, item: str | None = None) -> Row:
    """A "not computed" row for ``p``: the config does not produce what it needs (``why``)."""
    return Row(
        rid or p.id, item or p.item, p.source, published_text(p), "—", None, tolerance_text(p), NOT_COMPUTED, why
    )


@dataclass(frozen=True)
class Outcome:
    """What an evaluator found: ``holds`` (None: the config does not produce what it needs),
    the numbers behind it and, if it does not hold, why."""

    holds: bool | None
    evidence: str
    reason: str = ""


Evaluator = Callable[["ReportInputs", "Claim"], Outcome]
EVALUATORS: dict[str, Evaluator] = {}


def evaluator(cid: str) -> Callable[[Evaluator], Evaluator]:
    """Decorator registering the evaluator of claim ``cid`` in :data:`EVALUATORS`."""

    def register(fn: Evaluator) -> Evaluator:
        EVALUATORS[cid] = fn
        return fn

    return register


def claim_row(claim: Claim, outcome: Outcome) -> Row:
    """The row of a claim from its evaluator's outcome (None: not computed; False: differs, with the reason)."""
    ours = outcome.evidence
    if outcome.holds is None:  # the evidence says what is missing unless a reason is given
        verdict, reason = NOT_COMPUTED, outcome.reason or outcome.evidence
        ours = outcome.evidence if outcome.reason else "—"
    elif outcome.holds:
        verdict, reason = REPRODUCED, ""
    else:
        verdict, reason = DIFFERS, outcome.reason or "the artifacts' numbers do not satisfy the criterion"
    return Row(
        claim.id,
        claim.statement,
        f"{claim.figure}; {claim.source}",
        "claimed",
        ours,
        None,
        claim.criterion,
        verdict,
        reason,
    )


def unchecked_row(claim: Claim) -> Row:
    """The "not checked" row of a claim that only a figure shows."""
    return Row(
        claim.id,
        claim.statement,
        f"{claim.figure}; {claim.source}",
        "claimed",
        "—",
        None,
        claim.criterion,
        NOT_CHECKED,
        f"no artifact column measures it; see {claim.figure}",
    )


def evaluate(inputs: ReportInputs, claim: Claim) -> Row:
    """The row of ``claim``: its evaluator's verdict, or "not checked" when no artifact column measures it."""
    if claim.check == "none":
        return unchecked_row(claim)
    return claim_row(claim, EVALUATORS[claim.id](inputs, claim))


@dataclass
class Section:
    """A chapter of the report: its source artifacts, its rows and any extra markdown."""

    chapter: int
    sources: list[str]
    blocks: list[tuple[str, list[Row] | str]] = field(default_factory=list)

    @property
    def rows(self) -> list[Row]:
        """Every row of the section's tables, in order."""
        return [r for _, b in self.blocks if isinstance(b, list) for r in b]
