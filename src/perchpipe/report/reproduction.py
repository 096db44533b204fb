"""The reproduction report: the dissertation's tables and claims against this run's artifacts.

:func:`build` writes ``results/reproduction.md`` from the Parquet artifacts of the pipeline and
two shipped reference tables, and from nothing else: every number of ours is read from an
artifact, every published number from an artifact that carries it (Table 1.1, the c.p. shift) or
from ``resources/dissertation/published.csv``. No result is typed into this module.

Reference tables (input data, not results; each row cites the dissertation's table, figure or
text and the line of the OCR text ``../shared/seed/000_4dc25ea616b7d136.txt``):

* ``published.csv``: ``id, chapter, item, published, published_max, unit, tolerance_kind,
  tolerance, source``, one row per published number and the tolerance it is judged with;
  ``tolerance_kind`` is one of :data:`TOLERANCE_KINDS`.
* ``claims.csv``: ``id, chapter, figure, statement, source, check, threshold, criterion``, one
  row per qualitative claim; ``check`` says what decides it: ``artifact`` (a function of this
  module, keyed by the id), ``orderings`` (the row ``claim`` of
  ``results/trajectories/orderings.parquet``), ``summary`` (a function of this module on
  ``results/trajectories/summary.parquet``) or ``none`` (no artifact column measures it).

Verdicts (:data:`VERDICTS`):

* ``reproduced``: within the row's stated tolerance, or the claim holds on the artifacts;
* ``differs``: outside it, or the claim does not hold; the row gives the reason (short fixed
  analysis text keyed by row id, its numbers formatted from the artifacts);
* ``not reproducible``: the dissertation gives no clear number to compare with;
* ``not computed``: the config does not produce what the row needs (a maneuver that is not in
  ``trim.maneuvers``, a sweep without the needed values, trajectory cases that are not
  configured);
* ``not checked``: a claim that only a figure shows and no artifact column measures.

Missing inputs are tolerated only where the config can switch a stage off (the simulation of a
maneuver absent from ``trim.maneuvers``: its input key is then absent); any other missing input
key or file stops the build with an error naming it.
"""

from __future__ import annotations

import hashlib
import logging
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from perchpipe import __version__
from perchpipe.tools.io import atomic_path, canonical_json, configure_job_log, read_parquet

__all__ = [
    "ARTIFACTS",
    "MANEUVERS",
    "OUTPUT",
    "REFERENCES",
    "VERDICTS",
    "Inputs",
    "Reference",
    "Row",
    "build",
    "render",
    "run",
    "standard_inputs",
]

log = logging.getLogger(__name__)

#: Input key -> path (relative to the workflow root) of every artifact the report reads.
ARTIFACTS: dict[str, str] = {
    "table_1_1": "results/wing_study/table_1_1.parquet",
    "wing_sweep": "results/wing_study/sweep.parquet",
    "distributions": "results/wing_study/distributions.parquet",
    "cp_shift": "results/wing_study/cp_shift.parquet",
    "wingbody": "results/aero/wingbody.parquet",
    "tail": "results/aero/tail.parquet",
    "trim_sweep": "results/trim/sweep.parquet",
    "trim_maneuvers": "results/trim/maneuvers.parquet",
    "eigenvalues": "results/stability/eigenvalues.parquet",
    "plants": "results/stability/plants.parquet",
    "summary": "results/trajectories/summary.parquet",
    "orderings": "results/trajectories/orderings.parquet",
}
#: Input key -> artifact kind its file must carry (``results/<kind>.parquet``; ``simulation_*``: simulation).
ARTIFACT_KINDS: dict[str, str] = {
    key: path.removeprefix("results/").removesuffix(".parquet") for key, path in ARTIFACTS.items()
}
#: Input key -> path of the shipped reference tables.
REFERENCES: dict[str, str] = {
    "published": "resources/dissertation/published.csv",
    "claims": "resources/dissertation/claims.csv",
}
#: Prefix of the (optional) simulation inputs: ``simulation_<maneuver>``.
SIMULATION_PREFIX = "simulation_"
#: The dissertation's two maneuvers (Figs 2.11-2.16), by their names in ``trim.maneuvers``.
MANEUVERS: tuple[str, str] = ("perch_initiation", "pitch_up")
#: Where the workflow writes the report.
OUTPUT = "results/reproduction.md"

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

_PUBLISHED_COLUMNS = (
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
_CLAIM_COLUMNS = ("id", "chapter", "figure", "statement", "source", "check", "threshold", "criterion")
_CHAPTER_TITLES = {
    1: "Chapter 1: gull-wing lifting-line study",
    2: "Chapter 2: ARES-C aerodynamics, trim, stability and maneuvers",
    3: "Chapter 3: perching trajectory optimisation",
}


def standard_inputs(maneuvers: Iterable[str] = MANEUVERS, root: str | Path = "") -> dict[str, str]:
    """The input mapping of :func:`build` for a workflow rooted at ``root``.

    ``maneuvers`` are the maneuvers the config simulates (``trim.maneuvers``); only the
    dissertation's (:data:`MANEUVERS`) are read, the others are not part of the report.
    """
    base = Path(root)
    inputs = {key: str(base / path) for key, path in {**ARTIFACTS, **REFERENCES}.items()}
    for name in maneuvers:
        if name in MANEUVERS:
            inputs[f"{SIMULATION_PREFIX}{name}"] = str(base / f"results/simulation/{name}.parquet")
    return inputs


# --------------------------------------------------------------------------------------------
# inputs
# --------------------------------------------------------------------------------------------


def config_hash(config: Any) -> str:
    """Short content hash (12 hex digits of a sha256) of a canonical config slice."""
    return hashlib.sha256(canonical_json(config).encode("utf-8")).hexdigest()[:12]


@dataclass(frozen=True)
class Artifact:
    """One Parquet artifact: its frame and its provenance record."""

    key: str
    path: str
    frame: pd.DataFrame
    meta: Mapping[str, Any]

    @property
    def config(self) -> Mapping[str, Any]:
        return self.meta["config"]

    @property
    def extra(self) -> Mapping[str, Any]:
        return self.meta["extra"]


class Inputs:
    """The report's inputs: every key of :data:`ARTIFACTS` and :data:`REFERENCES`, plus
    ``simulation_<maneuver>`` for each dissertation maneuver the config simulates.

    Missing required keys, unknown keys and files that do not exist raise at construction,
    naming them; artifacts are read on first use and cached.
    """

    def __init__(self, inputs: Mapping[str, str]) -> None:
        paths = {str(k): str(v) for k, v in inputs.items()}
        missing = [k for k in (*ARTIFACTS, *REFERENCES) if k not in paths]
        if missing:
            raise ValueError(
                f"reproduction: missing input(s) {', '.join(missing)} (only the simulation of a "
                "maneuver the config does not define may be absent)"
            )
        allowed = {*ARTIFACTS, *REFERENCES, *(f"{SIMULATION_PREFIX}{m}" for m in MANEUVERS)}
        unknown = sorted(set(paths) - allowed)
        if unknown:
            raise ValueError(
                f"reproduction: unknown input(s) {', '.join(unknown)}; expected {', '.join(sorted(allowed))}"
            )
        absent = [f"{k} = {p}" for k, p in paths.items() if not Path(p).is_file()]
        if absent:
            raise FileNotFoundError(f"reproduction: input file(s) not found: {'; '.join(absent)}")
        self.paths = paths
        self.reference = Reference(paths["published"], paths["claims"])
        self._cache: dict[str, Artifact] = {}

    def artifact(self, key: str) -> Artifact:
        """The artifact of input ``key`` (read once)."""
        if key not in self._cache:
            frame, meta = read_parquet(self.paths[key], expected=ARTIFACT_KINDS.get(key, "simulation"))
            self._cache[key] = Artifact(key, self.paths[key], frame, meta)
        return self._cache[key]

    def simulation(self, maneuver: str) -> Artifact | None:
        """The simulation of ``maneuver``, or None when the config does not simulate it."""
        key = f"{SIMULATION_PREFIX}{maneuver}"
        return self.artifact(key) if key in self.paths else None

    def provenance(self, key: str) -> list[str]:
        """Markdown table cells describing input ``key``: path, artifact, version, schema, hash."""
        path = self.paths[key]
        if key in REFERENCES:
            digest = hashlib.sha256(Path(path).read_bytes()).hexdigest()[:12]
            return [key, f"`{path}`", "reference table (input data)", "—", "—", f"sha256 {digest}"]
        art = self.artifact(key)
        return [
            key,
            f"`{path}`",
            str(art.meta["artifact"]),
            str(art.meta["perchpipe_version"]),
            str(art.meta["schema_version"]),
            config_hash(art.config),
        ]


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
    text = text.strip()
    if not text:
        return None
    try:
        return float(text)
    except ValueError:
        raise ValueError(f"{where}: not a number: {text!r}") from None


def _read_csv(path: str, columns: Sequence[str]) -> pd.DataFrame:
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
        for i, r in _read_csv(published_csv, _PUBLISHED_COLUMNS).iterrows():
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
        for i, r in _read_csv(claims_csv, _CLAIM_COLUMNS).iterrows():
            where = f"{claims_csv}:{int(i) + 2}"
            if r["check"] not in CHECKS:
                raise ValueError(f"{where}: check {r['check']!r} is not one of {', '.join(CHECKS)}")
            if r["check"] in ("artifact", "summary") and r["id"] not in _EVALUATORS:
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
        try:
            return self.published[rid]
        except KeyError:
            raise KeyError(f"{self.published_csv}: no row with id {rid!r}") from None

    def claims_of(self, chapter: int, prefix: str = "") -> list[Claim]:
        return [c for c in self.claims.values() if c.chapter == chapter and c.id.startswith(prefix)]


# --------------------------------------------------------------------------------------------
# rows and comparisons
# --------------------------------------------------------------------------------------------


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


def _isnan(x: Any) -> bool:
    try:
        return x is None or (isinstance(x, float) and math.isnan(x)) or bool(pd.isna(x))
    except (TypeError, ValueError):
        return False


def _g(x: Any, digits: int = 4) -> str:
    """A number with ``digits`` significant digits; "—" for None/NaN."""
    if _isnan(x):
        return "—"
    return f"{float(x):.{digits}g}"


def _pct(x: float | None) -> str:
    return "—" if x is None or _isnan(x) else f"{100.0 * x:+.2f} %"


def _unit(value: str, unit: str) -> str:
    return value if unit in ("", "-") or value == "—" else f"{value} {unit}"


def _published_text(p: Published, value: float | None = None) -> str:
    v = p.value if value is None else value
    if p.kind in ("not_given",) or v is None:
        return "not given"
    if p.value_max is not None:
        return _unit(f"{_g(v)} … {_g(p.value_max)}", p.unit)
    prefix = "≥ " if p.kind == "at_least" else ""
    return prefix + _unit(_g(v), p.unit)


def _tolerance_text(p: Published) -> str:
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


def _compare(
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


def _value_row(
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
    rel, ok = _compare(p, ours, published)
    return Row(
        rid or p.id,
        item or p.item,
        p.source,
        _published_text(p, published),
        ours_text,
        rel,
        _tolerance_text(p),
        REPRODUCED if ok else DIFFERS,
        "" if ok else (reason() if reason else ""),
    )


def _missing_row(p: Published, why: str, rid: str | None = None, item: str | None = None) -> Row:
    return Row(
        rid or p.id, item or p.item, p.source, _published_text(p), "—", None, _tolerance_text(p), NOT_COMPUTED, why
    )


# --------------------------------------------------------------------------------------------
# qualitative claims: evaluators keyed by claim id
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Outcome:
    """What an evaluator found: ``holds`` (None: the config does not produce what it needs),
    the numbers behind it and, if it does not hold, why."""

    holds: bool | None
    evidence: str
    reason: str = ""


Evaluator = Callable[[Inputs, "Claim"], Outcome]
_EVALUATORS: dict[str, Evaluator] = {}


def _evaluator(cid: str) -> Callable[[Evaluator], Evaluator]:
    def register(fn: Evaluator) -> Evaluator:
        _EVALUATORS[cid] = fn
        return fn

    return register


def _claim_row(claim: Claim, outcome: Outcome) -> Row:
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


def _unchecked_row(claim: Claim) -> Row:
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


def _evaluate(inputs: Inputs, claim: Claim) -> Row:
    if claim.check == "none":
        return _unchecked_row(claim)
    return _claim_row(claim, _EVALUATORS[claim.id](inputs, claim))


# ---- Chapter 1 helpers


def _family(frame: pd.DataFrame, family: str) -> pd.DataFrame:
    return frame[frame["family"] == family].sort_values("a")


def _ends(df: pd.DataFrame) -> tuple[pd.Series, pd.Series] | None:
    """Rows at a = 0 and at the largest a > 0 of a wing-study frame (None if either is missing)."""
    zero = df[np.isclose(df["a"].astype(float), 0.0)]
    positive = df[df["a"].astype(float) > 0]
    if zero.empty or positive.empty:
        return None
    return zero.iloc[0], positive.loc[positive["a"].astype(float).idxmax()]


_NEEDS_SWEEP = "needs a = 0 and some a > 0 in config wing_study.sweep_a"
_NEEDS_DIST = "needs a = 0 and some a > 0 in config wing_study.distribution_a"


def _spanwise(inputs: Inputs, family: str = "constant_span") -> dict[float, pd.DataFrame]:
    d = inputs.artifact("distributions").frame
    return {float(a): g.sort_values("y_m") for a, g in _family(d, family).groupby("a")}


def _at_eta(g: pd.DataFrame, eta: float, column: str) -> float:
    y0 = float(g["y_m"].abs().max())
    right = g[g["y_m"] >= 0]
    i = int(np.argmin(np.abs(right["y_m"].to_numpy() / y0 - eta)))
    return float(right[column].iloc[i])


def _dist_ends(inputs: Inputs) -> tuple[float, pd.DataFrame, pd.DataFrame] | None:
    by_a = _spanwise(inputs)
    if 0.0 not in by_a or max(by_a) <= 0:
        return None
    amax = max(by_a)
    return amax, by_a[0.0], by_a[amax]


def _root_chord(inputs: Inputs) -> float:
    """Root chord c0 of the elliptic wings from the artifact's m.a.c. (c̄ = 8 c0/(3π))."""
    mac = float(inputs.artifact("wing_sweep").frame["mac_m"].iloc[0])
    return 3.0 * math.pi * mac / 8.0


@_evaluator("fig_1_4.circulation_centre")
def _circulation_centre(inputs: Inputs, claim: Claim) -> Outcome:
    ends = _dist_ends(inputs)
    if ends is None:
        return Outcome(None, _NEEDS_DIST)
    amax, g0, g1 = ends
    c0, c1 = _at_eta(g0, 0.0, "circulation_m2ps"), _at_eta(g1, 0.0, "circulation_m2ps")
    ratio = c1 / c0
    share0 = c0 / float(g0["circulation_m2ps"].mean())
    share1 = c1 / float(g1["circulation_m2ps"].mean())
    evidence = f"Γ(y = 0): a = 0 {_g(c0)}, a = {amax:g} {_g(c1)} m²/s (ratio {ratio:.4f})"
    reason = (
        f"the root circulation falls by {1 - ratio:.1%}; relative to the mean circulation it rises by "
        f"{share1 / share0 - 1:+.1%}, so the loading does move inboard, but the validated kernel lowers the "
        "total (spec equations.md §1.10)"
    )
    return Outcome(ratio > (claim.threshold or 1.0), evidence, reason)


@_evaluator("fig_1_4.circulation_tips")
def _circulation_tips(inputs: Inputs, claim: Claim) -> Outcome:
    ends = _dist_ends(inputs)
    if ends is None:
        return Outcome(None, _NEEDS_DIST)
    amax, g0, g1 = ends
    c0, c1 = _at_eta(g0, 0.9, "circulation_m2ps"), _at_eta(g1, 0.9, "circulation_m2ps")
    return Outcome(
        c1 / c0 < (claim.threshold or 1.0),
        f"Γ(|y| = 0.9 y0): a = 0 {_g(c0)}, a = {amax:g} {_g(c1)} m²/s (ratio {c1 / c0:.4f})",
    )


@_evaluator("fig_1_5.downwash_uniform")
def _downwash_uniform(inputs: Inputs, claim: Claim) -> Outcome:
    by_a = _spanwise(inputs)
    if 0.0 not in by_a:
        return Outcome(None, "needs a = 0 in config wing_study.distribution_a")
    g = by_a[0.0]
    inner = g[g["y_m"].abs() <= 0.9 * g["y_m"].abs().max()]["downwash_deg"].astype(float)
    cv = float(inner.std() / inner.mean())
    return Outcome(
        cv < (claim.threshold or 0.0),
        f"a = 0: downwash {_g(inner.min())} … {_g(inner.max())}° over |y| ≤ 0.9 y0 (coefficient of variation {cv:.4f})",
    )


@_evaluator("fig_1_5.downwash_shift")
def _downwash_shift(inputs: Inputs, claim: Claim) -> Outcome:
    ends = _dist_ends(inputs)
    if ends is None:
        return Outcome(None, _NEEDS_DIST)
    amax, g0, g1 = ends
    r0, r1 = _at_eta(g0, 0.0, "downwash_deg"), _at_eta(g1, 0.0, "downwash_deg")
    t0, t1 = _at_eta(g0, 0.9, "downwash_deg"), _at_eta(g1, 0.9, "downwash_deg")
    return Outcome(
        r1 > r0 and t1 < t0, f"ε(0): {_g(r0)} → {_g(r1)}°; ε(0.9 y0): {_g(t0)} → {_g(t1)}° (a = 0 → {amax:g})"
    )


@_evaluator("fig_1_6.lift_elliptic")
def _lift_elliptic(inputs: Inputs, claim: Claim) -> Outcome:
    by_a = _spanwise(inputs)
    if 0.0 not in by_a:
        return Outcome(None, "needs a = 0 in config wing_study.distribution_a")
    g = by_a[0.0]
    y0 = float(g["y_m"].abs().max())
    eta = g["y_m"].to_numpy() / y0
    inner = np.abs(eta) <= 0.9
    lift = g["lift_per_span_Npm"].to_numpy()
    shape = lift / _at_eta(g, 0.0, "lift_per_span_Npm")
    dev = float(np.max(np.abs(shape[inner] - np.sqrt(1 - eta[inner] ** 2))))
    return Outcome(dev < (claim.threshold or 0.0), f"a = 0: largest deviation from the ellipse {dev:.4f} of l(0)")


@_evaluator("fig_1_6.lift_centre_forward")
def _lift_centre_forward(inputs: Inputs, claim: Claim) -> Outcome:
    ends = _ends(_family(inputs.artifact("wing_sweep").frame, "constant_span"))
    if ends is None:
        return Outcome(None, _NEEDS_SWEEP)
    r0, r1 = ends
    x0, x1 = float(r0["x_cp_m"]), float(r1["x_cp_m"])
    reason = (
        f"with the validated kernel the aft-swept tips carry relatively more load, so the untwisted c.p. moves "
        f"aft by {x1 - x0:.4f} m ({(x1 - x0) / _root_chord(inputs):.1%} of c0); only twist moves it forward "
        "(Fig. 1.9; spec equations.md §1.10)"
    )
    return Outcome(x1 < x0, f"x_cp: a = 0 {_g(x0)} m, a = {float(r1['a']):g} {_g(x1)} m", reason)


def _sweep_change(inputs: Inputs, family: str, column: str) -> tuple[float, float, float] | None:
    ends = _ends(_family(inputs.artifact("wing_sweep").frame, family))
    if ends is None:
        return None
    r0, r1 = ends
    return float(r1["a"]), float(r0[column]), float(r1[column])


@_evaluator("table_1_1.ld_falls_arc")
def _ld_falls_arc(inputs: Inputs, claim: Claim) -> Outcome:
    ch = _sweep_change(inputs, "constant_arc_length", "lift_to_drag")
    if ch is None:
        return Outcome(None, _NEEDS_SWEEP)
    a, v0, v1 = ch
    return Outcome(v1 < v0, f"L/D at constant arc length: a = 0 {_g(v0)}, a = {a:g} {_g(v1)}")


@_evaluator("table_1_1.arc_costs_more")
def _arc_costs_more(inputs: Inputs, claim: Claim) -> Outcome:
    arc = _sweep_change(inputs, "constant_arc_length", "lift_to_drag")
    span = _sweep_change(inputs, "constant_span", "lift_to_drag")
    if arc is None or span is None:
        return Outcome(None, _NEEDS_SWEEP)
    d_arc, d_span = arc[2] - arc[1], span[2] - span[1]
    return Outcome(
        d_arc < d_span,
        f"L/D change from a = 0 to a = {arc[0]:g}: constant arc length {d_arc:+.4g}, constant span {d_span:+.4g}",
    )


@_evaluator("table_1_1.drag_peak_constant_span")
def _drag_peak(inputs: Inputs, claim: Claim) -> Outcome:
    df = _family(inputs.artifact("wing_sweep").frame, "constant_span")
    if len(df) < 3:
        return Outcome(None, "needs at least three values in config wing_study.sweep_a")
    drag = df["drag_N"].astype(float).to_numpy()
    a = df["a"].astype(float).to_numpy()
    k = int(np.argmax(drag))
    rise0, rise1 = drag[k] / drag[0] - 1, drag[k] / drag[-1] - 1
    thr = claim.threshold or 0.0
    holds = 0 < k < len(drag) - 1 and rise0 > thr and rise1 > thr
    evidence = (
        f"largest drag {_g(drag[k])} N at a = {a[k]:g}; D(a = {a[0]:g}) = {_g(drag[0])} N, "
        f"D(a = {a[-1]:g}) = {_g(drag[-1])} N"
    )
    if 0 < k < len(drag) - 1:
        reason = (
            f"our drag peaks at a = {a[k]:g}, only {rise0:.2%} above a = {a[0]:g}, and falls "
            f"{1 - drag[-1] / drag[k]:.1%} by a = {a[-1]:g}"
        )
    else:
        reason = f"our drag is largest at the end a = {a[k]:g} of the range"
    pub = _family(inputs.artifact("table_1_1").frame, "constant_span")
    if "published_drag_N" in pub and pub["published_drag_N"].notna().sum() >= 2:
        pub = pub[pub["published_drag_N"].notna()]
        j = int(np.argmax(pub["published_drag_N"].to_numpy()))
        p0 = float(pub["published_drag_N"].iloc[0])
        reason += (
            f"; the published table peaks at a = {float(pub['a'].iloc[j]):g}, "
            f"{float(pub['published_drag_N'].iloc[j]) / p0 - 1:.1%} above a = {float(pub['a'].iloc[0]):g}"
        )
    return Outcome(holds, evidence, reason + " (spec equations.md §1.10)")


@_evaluator("conclusion.lift_falls")
def _lift_falls(inputs: Inputs, claim: Claim) -> Outcome:
    ch = _sweep_change(inputs, "constant_span", "lift_N")
    if ch is None:
        return Outcome(None, _NEEDS_SWEEP)
    a, v0, v1 = ch
    return Outcome(v1 < v0, f"lift at constant span: a = 0 {_g(v0)} N, a = {a:g} {_g(v1)} N")


@_evaluator("conclusion.ld_falls_span")
def _ld_falls_span(inputs: Inputs, claim: Claim) -> Outcome:
    ld = _sweep_change(inputs, "constant_span", "lift_to_drag")
    lift = _sweep_change(inputs, "constant_span", "lift_N")
    drag = _sweep_change(inputs, "constant_span", "drag_N")
    if ld is None or lift is None or drag is None:
        return Outcome(None, _NEEDS_SWEEP)
    a, v0, v1 = ld
    reason = (
        f"at constant span our drag falls faster than the lift ({drag[2] / drag[1] - 1:+.1%} against "
        f"{lift[2] / lift[1] - 1:+.1%} from a = 0 to {a:g}), so L/D rises; the published a > 0 rows have both "
        "rising (spec equations.md §1.10)"
    )
    return Outcome(v1 < v0, f"L/D at constant span: a = 0 {_g(v0)}, a = {a:g} {_g(v1)}", reason)


@_evaluator("fig_1_9.cg_fixed")
def _cg_fixed(inputs: Inputs, claim: Claim) -> Outcome:
    cp = inputs.artifact("cp_shift").frame
    x = np.concatenate([cp["x_cg_m"].to_numpy(float), cp["x_cg_twisted_m"].to_numpy(float)])
    spread = float(x.max() - x.min())
    return Outcome(
        spread < (claim.threshold or 0.0),
        f"x_cg = {_g(float(np.mean(x)), 6)} m, spread {spread:.2e} m over a = {cp['a'].min():g} … {cp['a'].max():g}",
    )


@_evaluator("fig_1_9.twist_moves_cp_forward")
def _twist_cp_forward(inputs: Inputs, claim: Claim) -> Outcome:
    cp = inputs.artifact("cp_shift").frame
    pos = cp[cp["a"].astype(float) > 0]
    if pos.empty:
        return Outcome(None, "needs some a > 0 in config wing_study.sweep_a")
    forward = bool((pos["x_cp_twisted_m"] < pos["x_cp_untwisted_m"]).all())
    dcg = float((cp["x_cg_twisted_m"] - cp["x_cg_m"]).abs().max())
    last = pos.loc[pos["a"].astype(float).idxmax()]
    return Outcome(
        forward and dcg < (claim.threshold or 0.0),
        f"a = {float(last['a']):g}: x_cp {_g(float(last['x_cp_untwisted_m']))} → "
        f"{_g(float(last['x_cp_twisted_m']))} m with twist; largest c.g. change {dcg:.2e} m",
    )


# ---- Chapter 2 helpers


def _trimmed(frame: pd.DataFrame) -> pd.DataFrame:
    return frame[frame["status"] == "trimmed"]


def _schedule(inputs: Inputs, maneuver: str) -> pd.DataFrame | None:
    m = inputs.artifact("trim_maneuvers").frame
    g = m[m["maneuver"] == maneuver].sort_values("s")
    return g if len(g) >= 2 else None


def _both_schedules(inputs: Inputs) -> tuple[pd.DataFrame, pd.DataFrame] | str:
    out = {name: _schedule(inputs, name) for name in MANEUVERS}
    missing = [n for n, g in out.items() if g is None]
    if missing:
        return f"config trim.maneuvers has no {', '.join(missing)}"
    return out[MANEUVERS[0]], out[MANEUVERS[1]]  # type: ignore[return-value]


@_evaluator("fig_2_9.speed_falls")
def _speed_falls(inputs: Inputs, claim: Claim) -> Outcome:
    sw = _trimmed(inputs.artifact("trim_sweep").frame)
    parts, holds = [], True
    for flap, g in sw.groupby("flaperon_deg"):
        g = g.sort_values("alpha_deg")
        v = g["V_mps"].to_numpy(float)
        holds &= bool(np.all(np.diff(v) <= 0))
        parts.append(f"δa = {flap:g}°: {_g(v[0], 3)} → {_g(v[-1], 3)} m/s")
    if not parts:
        return Outcome(None, "no trimmed point in the sweep")
    return Outcome(holds, "; ".join(parts))


@_evaluator("fig_2_9.more_elevator")
def _more_elevator(inputs: Inputs, claim: Claim) -> Outcome:
    sw = _trimmed(inputs.artifact("trim_sweep").frame)
    parts, holds = [], True
    for flap, g in sw.groupby("flaperon_deg"):
        g = g.sort_values("alpha_deg")
        lo, hi = g.iloc[0], g.iloc[-1]
        holds &= abs(float(hi["elevator_deg"])) > abs(float(lo["elevator_deg"]))
        parts.append(
            f"δa = {flap:g}°: δe {float(lo['elevator_deg']):+.2f}° at α = {float(lo['alpha_deg']):g}°, "
            f"{float(hi['elevator_deg']):+.2f}° at α = {float(hi['alpha_deg']):g}°"
        )
    if not parts:
        return Outcome(None, "no trimmed point in the sweep")
    return Outcome(holds, "; ".join(parts))


def _fig_2_10_flaperon(inputs: Inputs) -> float:
    return float(inputs.reference.value("fig_2_10.flaperon_deg").value or 0.0)


def _fig_2_10_points(inputs: Inputs) -> dict[float, pd.DataFrame] | None:
    """Eigenvalues of the trimmed sweep points at Fig. 2.10's flaperon setting, by trim α."""
    ev = inputs.artifact("eigenvalues").frame
    flap = _fig_2_10_flaperon(inputs)
    s = ev[(ev["source"] == "sweep") & np.isclose(ev["flaperon_deg"].astype(float), flap) & (ev["status"] == "trimmed")]
    s = s[s["mode"].notna()]
    if s.empty:
        return None
    return {float(a): g for a, g in s.groupby("alpha_deg")}


def _complex(g: pd.DataFrame, mode: str) -> bool:
    return bool(((g["mode"] == mode) & (g["imag_radps"].astype(float).abs() > 0)).any())


def _oscillatory(pts: Mapping[float, pd.DataFrame]) -> str:
    """Where the short period of the Fig. 2.10 sweep is oscillatory, in words."""
    osc = sorted(a for a, g in pts.items() if _complex(g, "short_period"))
    if not osc:
        return "the short period has two real roots at every trimmed α"
    if len(osc) == len(pts):
        return "the short period is oscillatory at every trimmed α"
    where = f"α ≤ {osc[-1]:g}°" if osc == sorted(pts)[: len(osc)] else f"α = {', '.join(f'{a:g}' for a in osc)}°"
    return f"the short period is oscillatory only at {where} and splits into two real roots elsewhere"


def _no_fig_2_10(inputs: Inputs) -> str:
    return f"config trim.sweep.flaperon_deg has no trimmed {_fig_2_10_flaperon(inputs):g}° setting (Fig. 2.10's)"


@_evaluator("fig_2_10.two_complex_pairs")
def _two_complex_pairs(inputs: Inputs, claim: Claim) -> Outcome:
    pts = _fig_2_10_points(inputs)
    if pts is None:
        return Outcome(None, _no_fig_2_10(inputs))
    both = [a for a, g in pts.items() if _complex(g, "short_period") and _complex(g, "phugoid")]
    frac = len(both) / len(pts)
    alphas = sorted(pts)
    evidence = (
        f"{len(both)} of {len(pts)} trimmed points (α = {alphas[0]:g} … {alphas[-1]:g}°, δa = "
        f"{_fig_2_10_flaperon(inputs):g}°) have both pairs ({frac:.0%})"
    )
    reason = _oscillatory(pts) + " (README, stability)"
    return Outcome(frac > (claim.threshold or 0.0), evidence, reason)


@_evaluator("fig_2_10.sp_less_stable_high_alpha")
def _sp_less_stable(inputs: Inputs, claim: Claim) -> Outcome:
    pts = _fig_2_10_points(inputs)
    if pts is None:
        return Outcome(None, _no_fig_2_10(inputs))

    def least(g: pd.DataFrame) -> float:
        return float(g[g["family"] == "short_period"]["real_per_s"].astype(float).max())

    lo, hi = min(pts), max(pts)
    r_lo, r_hi = least(pts[lo]), least(pts[hi])
    return Outcome(
        r_hi > r_lo, f"least-stable short-period root {_g(r_lo)} /s at α = {lo:g}°, {_g(r_hi)} /s at α = {hi:g}°"
    )


@_evaluator("fig_2_10.negative_alpha_no_oscillation")
def _negative_alpha(inputs: Inputs, claim: Claim) -> Outcome:
    pts = _fig_2_10_points(inputs)
    if pts is None:
        return Outcome(None, _no_fig_2_10(inputs))
    neg = {a: g for a, g in pts.items() if a < 0}
    if not neg:
        return Outcome(None, "the Fig. 2.10 sweep has no trimmed α < 0 (config trim.sweep.alpha_deg)")
    osc = sorted(a for a, g in neg.items() if _complex(g, "short_period"))
    real = sorted(a for a, g in neg.items() if g["mode"].isin(["real_fast", "real_slow"]).any())
    evidence = f"complex short-period pair at {len(osc)} of {len(neg)} trimmed α < 0; real roots at {len(real)} of them"
    reason = _oscillatory(pts) + "; the dissertation has it oscillatory at positive α (README, stability)"
    return Outcome(not osc, evidence, reason)


@_evaluator("fig_2_12.both_reduce_speed_thrust")
def _reduce_speed_thrust(inputs: Inputs, claim: Claim) -> Outcome:
    both = _both_schedules(inputs)
    if isinstance(both, str):
        return Outcome(None, both)
    parts, holds = [], True
    for name, g in zip(MANEUVERS, both):
        t = _trimmed(g)
        v0, v1 = float(t["V_mps"].iloc[0]), float(t["V_mps"].iloc[-1])
        T0, T1 = float(t["thrust_N"].iloc[0]), float(t["thrust_N"].iloc[-1])
        holds &= v1 < v0 and T1 < T0
        parts.append(f"{name}: V {_g(v0, 3)} → {_g(v1, 3)} m/s, T {_g(T0, 3)} → {_g(T1, 3)} N")
    return Outcome(holds, "; ".join(parts))


@_evaluator("fig_2_12.pitch_up_slower")
def _pitch_up_slower(inputs: Inputs, claim: Claim) -> Outcome:
    both = _both_schedules(inputs)
    if isinstance(both, str):
        return Outcome(None, both)
    perch, pitch = (float(_trimmed(g)["V_mps"].iloc[-1]) for g in both)
    return Outcome(pitch < perch, f"trim V at s = 1: perch initiation {_g(perch, 3)} m/s, pitch-up {_g(pitch, 3)} m/s")


@_evaluator("fig_2_12.pitch_up_more_elevator")
def _pitch_up_more_elevator(inputs: Inputs, claim: Claim) -> Outcome:
    both = _both_schedules(inputs)
    if isinstance(both, str):
        return Outcome(None, both)
    perch, pitch = (
        abs(float(_trimmed(g)["elevator_deg"].iloc[-1]) - float(_trimmed(g)["elevator_deg"].iloc[0])) for g in both
    )
    ratio = pitch / perch if perch > 0 else math.inf
    return Outcome(
        ratio > (claim.threshold or 0.0),
        f"trim δe change: perch initiation {perch:.2f}°, pitch-up {pitch:.2f}° (ratio {_g(ratio, 3)})",
    )


def _plant_ends(inputs: Inputs, maneuver: str) -> tuple[pd.Series, pd.Series] | None:
    pl = inputs.artifact("plants").frame
    g = _trimmed(pl[pl["maneuver"] == maneuver]).sort_values("s")
    return (g.iloc[0], g.iloc[-1]) if len(g) >= 2 else None


@_evaluator("fig_2_13.sp_frequency_falls")
def _sp_frequency_falls(inputs: Inputs, claim: Claim) -> Outcome:
    ends = {m: _plant_ends(inputs, m) for m in MANEUVERS}
    missing = [m for m, e in ends.items() if e is None]
    if missing:
        return Outcome(None, f"config trim.maneuvers has no {', '.join(missing)}")
    parts, holds = [], True
    for m, (r0, r1) in ends.items():  # type: ignore[misc]
        w0, w1 = float(r0["sp_wn_radps"]), float(r1["sp_wn_radps"])
        holds &= w1 < w0
        parts.append(f"{m}: ω_n {_g(w0, 3)} → {_g(w1, 3)} rad/s")
    return Outcome(holds, "; ".join(parts))


@_evaluator("fig_2_13.perch_sp_damping_falls")
def _perch_damping(inputs: Inputs, claim: Claim) -> Outcome:
    ends = _plant_ends(inputs, MANEUVERS[0])
    if ends is None:
        return Outcome(None, f"config trim.maneuvers has no {MANEUVERS[0]}")
    r0, r1 = ends
    z0, z1 = float(r0["sp_zeta"]), float(r1["sp_zeta"])
    l0, l1 = float(r0["tail_arm_m"]), float(r1["tail_arm_m"])
    b0, b1 = float(r0["boom_deg"]), float(r1["boom_deg"])
    reason = (
        f"with our boom-down-positive convention the configured schedule θ_b = {b0:g}° → {b1:g}° lengthens the "
        f"tail arm ({l0:.3f} → {l1:.3f} m) instead of shortening it, so the damping rises (README, trim and "
        "stability)"
    )
    return Outcome(z1 < z0, f"short-period ζ {z0:.3f} → {z1:.3f}; tail arm {l0:.3f} → {l1:.3f} m", reason)


def _gamma_swing(art: Artifact) -> tuple[float, float]:
    """Peak-to-peak flight-path angle after the command ends, and that time."""
    t_end = float(art.config["simulation"]["t_end_s"])
    after = art.frame[art.frame["t_s"] >= t_end]["gamma_deg"].astype(float)
    return float(after.max() - after.min()) if len(after) else math.nan, t_end


def _simulations(inputs: Inputs) -> tuple[Artifact, Artifact] | str:
    sims = {m: inputs.simulation(m) for m in MANEUVERS}
    missing = [m for m, a in sims.items() if a is None]
    if missing:
        return f"config trim.maneuvers has no {', '.join(missing)} (not simulated)"
    return sims[MANEUVERS[0]], sims[MANEUVERS[1]]  # type: ignore[return-value]


@_evaluator("fig_2_14.stable_responses")
def _stable_responses(inputs: Inputs, claim: Claim) -> Outcome:
    sims = _simulations(inputs)
    if isinstance(sims, str):
        return Outcome(None, sims)
    parts, holds = [], True
    for m, art in zip(MANEUVERS, sims):
        e = art.extra
        holds &= bool(e.get("success")) and e.get("status") == "completed"
        parts.append(f"{m}: {e.get('status')} to {_g(e.get('t_reached_s'), 3)} s")
    return Outcome(holds, "; ".join(parts), "a run did not complete: " + "; ".join(parts))


@_evaluator("fig_2_15.pitch_up_slower_sim")
def _pitch_up_slower_sim(inputs: Inputs, claim: Claim) -> Outcome:
    sims = _simulations(inputs)
    if isinstance(sims, str):
        return Outcome(None, sims)
    perch, pitch = (float(a.extra["final_V_mps"]) for a in sims)
    return Outcome(pitch < perch, f"final V: perch initiation {_g(perch, 3)} m/s, pitch-up {_g(pitch, 3)} m/s")


@_evaluator("fig_2_16.pitch_up_more_damped")
def _pitch_up_damped(inputs: Inputs, claim: Claim) -> Outcome:
    sims = _simulations(inputs)
    if isinstance(sims, str):
        return Outcome(None, sims)
    (perch, t_end), (pitch, _) = (_gamma_swing(a) for a in sims)
    evidence = f"γ peak to peak after t = {t_end:g} s: perch initiation {perch:.2f}°, pitch-up {pitch:.2f}°"
    reason = (
        f"our pitch-up keeps a lightly damped phugoid (γ swings {pitch:.1f}° peak to peak after the command, "
        f"against {perch:.1f}° for the perch initiation; README, maneuver simulation)"
    )
    return Outcome(pitch < perch, evidence, reason)


# ---- Chapter 3 helpers (trajectory summary)


def _at(df: pd.DataFrame, **values: float) -> pd.DataFrame:
    mask = np.ones(len(df), dtype=bool)
    for key, v in values.items():
        mask &= np.isclose(df[key].astype(float).to_numpy(), v)
    return df[mask]


_SUMMARY_READ = (
    "name",
    "kind",
    "cg",
    "thrust_to_weight",
    "alpha_max_deg",
    "final_speed",
    "undershoot",
    "climb_time",
    "dive_altitude",
    "success",
    "climb_only_undershoot",
)


def _solved(inputs: Inputs) -> tuple[pd.DataFrame, dict[str, float]]:
    art = inputs.artifact("summary")
    df = art.frame
    if df.empty:  # no case configured: an empty frame with the columns the checks read
        df = pd.DataFrame(columns=list(_SUMMARY_READ))
    else:
        df = df[df["success"].astype(bool) & df["undershoot"].notna()]
    base = art.config["trajectories"]["baseline"]
    return df, {k: float(base[k]) for k in ("thrust_to_weight", "alpha_max_deg", "final_speed")}


def _neutral(df: pd.DataFrame, kind: str, base: Mapping[str, float]) -> pd.DataFrame:
    sel = df[(df["kind"] == kind) & ((df["kind"] == "point_mass") | (df["cg"] == "neutral"))]
    return _at(sel, alpha_max_deg=base["alpha_max_deg"], final_speed=base["final_speed"])


def _pairs(a: pd.DataFrame, b: pd.DataFrame) -> list[tuple[float, float, float]]:
    """(T/W, undershoot of a, undershoot of b) at every T/W both frames have."""
    out = []
    for T in sorted(set(a["thrust_to_weight"].astype(float)) & set(b["thrust_to_weight"].astype(float))):
        out.append(
            (
                T,
                float(_at(a, thrust_to_weight=T)["undershoot"].iloc[0]),
                float(_at(b, thrust_to_weight=T)["undershoot"].iloc[0]),
            )
        )
    return out


@_evaluator("summary.lower_alpha_max_longer")
def _lower_alpha_longer(inputs: Inputs, claim: Claim) -> Outcome:
    df, base = _solved(inputs)
    pm = _at(
        df[df["kind"] == "point_mass"], thrust_to_weight=base["thrust_to_weight"], final_speed=base["final_speed"]
    ).sort_values("alpha_max_deg")
    if len(pm) < 2:
        return Outcome(None, "needs two solved point-mass α_max cases (config trajectories.point_mass.alpha_max_deg)")
    t = pm["climb_time"].to_numpy(float)
    evidence = (
        f"α_max {', '.join(f'{a:g}' for a in pm['alpha_max_deg'])}: climb time {', '.join(_g(x) for x in t)} √(l/g)"
    )
    return Outcome(bool(np.all(np.diff(t) <= (claim.threshold or 0.0))), evidence)


@_evaluator("summary.extents_order_one")
def _extents(inputs: Inputs, claim: Claim) -> Outcome:
    df, _ = _solved(inputs)
    if df.empty:
        return Outcome(None, "no solved trajectory case (config trajectories)")
    j = df["undershoot"].astype(float)
    k = claim.threshold or 10.0
    return Outcome(
        bool(((j > 1 / k) & (j < k)).all()), f"undershoot of {len(j)} solved cases: {_g(j.min())} … {_g(j.max())} l"
    )


@_evaluator("summary.conventional_larger_than_point_mass")
def _conventional_larger(inputs: Inputs, claim: Claim) -> Outcome:
    df, base = _solved(inputs)
    if df.empty:
        return Outcome(None, "no solved trajectory case (config trajectories)")
    pairs = _pairs(_neutral(df, "conventional", base), _neutral(df, "point_mass", base))
    if not pairs:
        return Outcome(None, "no T/W with both a solved conventional (neutral c.g.) and a point-mass case")
    return Outcome(
        all(c > p for _, c, p in pairs),
        "; ".join(f"T/W {T:g}: conventional {_g(c)}, point mass {_g(p)} l" for T, c, p in pairs),
    )


@_evaluator("summary.morphing_tighter")
def _morphing_tighter(inputs: Inputs, claim: Claim) -> Outcome:
    df, base = _solved(inputs)
    if df.empty:
        return Outcome(None, "no solved trajectory case (config trajectories)")
    pairs = _pairs(_neutral(df, "morphing", base), _neutral(df, "conventional", base))
    if not pairs:
        return Outcome(None, "no T/W with both a solved morphing and a conventional case (neutral c.g.)")
    return Outcome(
        all(m < c for _, m, c in pairs),
        "; ".join(f"T/W {T:g}: morphing {_g(m)}, conventional {_g(c)} l" for T, m, c in pairs),
    )


def _ordering_reason(inputs: Inputs, cid: str) -> str:
    """Why an orderings claim fails (README, Chapter 3), with its numbers from the summary."""
    df, base = _solved(inputs)
    if cid in ("point_mass_thrust", "point_mass_alpha_max", "conventional_thrust", "morphing_thrust"):
        return (
            "the feasible sets are nested along this sweep, so a rise marks a local optimum of the optimiser, "
            "not a physical effect (orderings caption)"
        )
    if cid == "point_mass_morphing_conventional":
        above = [T for T, pm, mo in _pairs(_neutral(df, "point_mass", base), _neutral(df, "morphing", base)) if pm > mo]
        where = f" at T/W {', '.join(f'{T:g}' for T in above)}" if above else ""
        return (
            f"the point mass lands above the morphing aircraft{where}: its polar is the least-squares fit to the "
            "trimmed attached sweep plus the flat plate, not the aircraft's full polar with its tilted wings', "
            "tail's and body's separated drag, so the two are different aerodynamics (README, Chapter 3)"
        )
    if cid == "morphing_cg_insensitive":
        return (
            "the morphing NLP is the most multimodal of the study and its c.g. cases are not nested, so no "
            "construction makes their comparison global (README, Chapter 3)"
        )
    if cid == "no_dive_at_high_thrust":
        traj = inputs.artifact("summary").config["trajectories"]
        high = df[df["thrust_to_weight"].astype(float) >= 0.25 - 1e-9]
        dives = ", ".join(
            f"{r.name} {_g(float(r.dive_altitude), 3)} l" for r in high.itertuples() if float(r.dive_altitude) >= 0.05
        )
        if traj.get("dive_priority", "weighted") == "lexicographic":
            return (
                f"{dives or 'a case'} dives even with the undershoot held within "
                f"{_g(traj.get('lexicographic_tolerance', 1e-3))} l of its optimum: the climb's best start is "
                "not reached from a level trim without losing height (README, Chapter 3)"
            )
        return (
            f"{dives or 'a case'} dives: the joint cost weighs the dive altitude at dive_weight = "
            f"{_g(traj.get('dive_weight'))} of the undershoot, and that dive buys undershoot; "
            "dive_priority: lexicographic implements the dissertation's order (README, Chapter 3)"
        )
    if cid == "morphing_keeps_authority":
        return (
            "our conventional optimum rarely saturates its elevator (it pitches with thrust and α, not at the "
            "δe limits), while the morphing optima swing the tail through stall late in the climb (boom down, "
            "tail incidence toward -60°: its mixing state falls to 0 and the elevator acts neither way; "
            "Fig. 3.23; README, Chapter 3)"
        )
    return "the optimum found does not satisfy the ordering"


# --------------------------------------------------------------------------------------------
# sections
# --------------------------------------------------------------------------------------------


@dataclass
class Section:
    """A chapter of the report: its source artifacts, its rows and any extra markdown."""

    chapter: int
    sources: list[str]
    blocks: list[tuple[str, list[Row] | str]] = field(default_factory=list)

    @property
    def rows(self) -> list[Row]:
        return [r for _, b in self.blocks if isinstance(b, list) for r in b]


def _chapter_1(inputs: Inputs, ref: Reference) -> Section:
    sec = Section(1, ["table_1_1", "wing_sweep", "distributions", "cp_shift", "published", "claims"])
    table = inputs.artifact("table_1_1").frame
    rows: list[Row] = []
    families = sorted(table["family"].unique(), key=lambda f: (f != "constant_span", f))  # the published order
    for family in families:
        fam = table[table["family"] == family].sort_values("a")
        zero = fam[np.isclose(fam["a"].astype(float), 0.0)]
        for _, r in fam.iterrows():
            a = float(r["a"])
            for q, label in (("lift_N", "lift"), ("drag_N", "drag"), ("lift_to_drag", "L/D")):
                p = ref.value(f"table_1_1.{q}")
                rid, item = f"table_1_1.{family}.a{a:g}.{q}", f"{family.replace('_', ' ')}, a = {a:g}: {label}"
                pub = r.get(f"published_{q}")
                ours = float(r[q])
                if _isnan(pub):
                    rows.append(
                        Row(
                            rid,
                            item,
                            p.source,
                            "not given",
                            _unit(_g(ours), p.unit),
                            None,
                            _tolerance_text(p),
                            NOT_REPRODUCIBLE,
                            f"the dissertation's Table 1.1 has no row a = {a:g}",
                        )
                    )
                    continue

                def reason(r: pd.Series = r, zero: pd.DataFrame = zero, a: float = a) -> str:
                    text = "not reproducible with the validated kernel: the published a > 0 rows have the drag rising with curvature"
                    if len(zero) and not _isnan(zero["published_drag_N"].iloc[0]) and a > 0:
                        z = zero.iloc[0]
                        text += (
                            f" (D(a = {a:g})/D(0): published {float(r['published_drag_N']) / float(z['published_drag_N']):.3f}, "
                            f"ours {float(r['drag_N']) / float(z['drag_N']):.3f})"
                        )
                    return (
                        text
                        + "; the vortex-lattice check on the same curved wing agrees with our solver (README; spec equations.md §1.10)"
                    )

                rows.append(
                    _value_row(
                        p, ours, _unit(_g(ours), p.unit), published=float(pub), reason=reason, rid=rid, item=item
                    )
                )
    sec.blocks.append(("Table 1.1: gull wings (AR 10, α = 3°)", rows))

    cp = inputs.artifact("cp_shift")
    p = ref.value("fig_1_9.cp_shift")
    pub = cp.extra.get("published_cp_shift_root_chords")
    shift = cp.frame[cp.frame["a"].astype(float) > 0]
    cp_rows: list[Row] = []
    if _isnan(pub):
        cp_rows.append(
            Row(
                p.id,
                p.item,
                p.source,
                "not given",
                "—",
                None,
                _tolerance_text(p),
                NOT_REPRODUCIBLE,
                "the artifact carries no published value",
            )
        )
    elif shift.empty:
        cp_rows.append(_missing_row(p, _NEEDS_SWEEP))
    else:
        best = shift.loc[shift["cp_shift_by_twist_root_chords"].astype(float).idxmax()]
        ours = float(best["cp_shift_by_twist_root_chords"])
        twist = cp.config.get("twist_max_deg")

        def cp_reason() -> str:
            return (
                f"not reproduced (spec equations.md §1.10): with θ_max = {_g(twist)}° the twisted c.p. at a = "
                f"{float(best['a']):g} lies {ours:.1%} of c0 ahead of the untwisted one and "
                f"{float(best['cp_shift_twisted_root_chords']):.1%} ahead of the straight wing's"
            )

        cp_rows.append(
            _value_row(
                p, ours, f"{_g(ours, 3)} root chords (a = {float(best['a']):g})", published=float(pub), reason=cp_reason
            )
        )
    claims = [_evaluate(inputs, c) for c in ref.claims_of(1)]
    sec.blocks.append(("Figs 1.3–1.9 and the text: trends", cp_rows + claims))
    return sec


def _axis_range(frame: pd.DataFrame, column: str) -> tuple[float, float, int]:
    values = np.unique(frame[column].astype(float))
    return float(values.min()), float(values.max()), len(values)


def _chapter_2(inputs: Inputs, ref: Reference) -> Section:
    sims = [f"{SIMULATION_PREFIX}{m}" for m in MANEUVERS if f"{SIMULATION_PREFIX}{m}" in inputs.paths]
    sec = Section(
        2, ["wingbody", "tail", "trim_sweep", "trim_maneuvers", "eigenvalues", "plants", *sims, "published", "claims"]
    )
    wb, tail = inputs.artifact("wingbody").frame, inputs.artifact("tail").frame
    rows: list[Row] = []
    axes = {
        "alpha_deg": ("wingbody", wb, "alpha_deg"),
        "incidence_deg": ("wingbody", wb, "incidence_deg"),
        "boom_deg": ("wingbody", wb, "boom_deg"),
        "flaperon_deg": ("wingbody", wb, "flaperon_deg"),
        "elevator_deg": ("tail", tail, "elevator_deg"),
    }
    for axis in ("alpha_deg", "incidence_deg", "boom_deg", "tail_incidence_deg", "flaperon_deg", "elevator_deg"):
        p = ref.value(f"table_2_1.{axis}")
        if axis == "tail_incidence_deg":
            lo, hi, n = _axis_range(tail, "alpha_tail_deg")
            rows.append(
                Row(
                    p.id,
                    p.item,
                    p.source,
                    _published_text(p),
                    f"not a table axis (tail α_t {lo:g} … {hi:g}°)",
                    None,
                    _tolerance_text(p),
                    DIFFERS,
                    f"θ_t is not a table axis: the tail table runs over the tail's own angle of attack "
                    f"α + θ_t − ε ({lo:g} … {hi:g}°, {n} values), and the lookup continues it linearly beyond "
                    "(README, aero database)",
                )
            )
            continue
        component, frame, column = axes[axis]
        lo, hi, n = _axis_range(frame, column)
        rows.append(
            _value_row(
                p,
                (lo, hi),
                f"{lo:g} … {hi:g} deg ({n} values)",
                reason=lambda c=component, a=axis, lo=lo, hi=hi: (
                    f"the configured grid ({lo:g} … {hi:g}°) does not span the published range (config aero.{c}.{a})"
                ),
            )
        )
    p = ref.value("aero.combinations")
    n_wb, n_tail = len(wb), len(tail)
    rows.append(
        _value_row(
            p,
            float(n_wb + n_tail),
            f"{n_wb + n_tail:,} rows (wing-body {n_wb:,} + tail {n_tail:,})",
            reason=lambda: "the configured grids (config aero) are coarser than the dissertation's",
        )
    )
    sec.blocks.append(("Table 2.1: the aerodynamic database", rows))

    # trim
    sweep = inputs.artifact("trim_sweep")
    trimmed = _trimmed(sweep.frame)
    optimum = {float(k): v for k, v in sweep.extra.get("optimum", {}).items()}
    rows = []
    p = ref.value("fig_2_9.thrust_to_weight")
    if trimmed.empty:
        rows.append(_missing_row(p, "no trimmed point in the sweep"))
    else:
        tw = trimmed["thrust_to_weight"].astype(float)
        best = trimmed.loc[tw.idxmin()]
        positive = trimmed[trimmed["alpha_deg"].astype(float) >= 0]["thrust_to_weight"].astype(float)
        rows.append(
            _value_row(
                p,
                float(tw.median()),
                f"{_g(tw.median(), 3)} (median of {len(tw)} points; {_g(tw.min(), 3)} … {_g(tw.max(), 3)})",
                reason=lambda: (
                    f"the stand-in aircraft (config/aircraft/ares_c.yaml; spec equations.md §2.1 [A]) is cleaner "
                    f"than ARES: its trim T/W is {_g(positive.min(), 3)} … {_g(positive.max(), 3)} for α ≥ 0 and "
                    f"at least {_g(tw.min(), 3)} (α = {float(best['alpha_deg']):g}°, δa = "
                    f"{float(best['flaperon_deg']):g}°), the same order as the published {_g(p.value)}"
                ),
            )
        )
    p = ref.value("fig_2_9.alpha_min_thrust_deg")
    pos = {f: v for f, v in optimum.items() if f > 0 and not _isnan(v.get("alpha_min_thrust_deg"))}
    if not pos:
        rows.append(_missing_row(p, "config trim.sweep.flaperon_deg has no positive setting with a trimmed optimum"))
    else:
        results = [(f, float(v["alpha_min_thrust_deg"])) for f, v in sorted(pos.items())]
        compared = [(_compare(p, a), f, a) for f, a in results]
        worst = max(compared, key=lambda c: (not c[0][1], abs(c[0][0] or 0.0)))
        text = ", ".join(f"{a:g}° (δa = {f:g}°)" for f, a in results)
        ok = all(c[0][1] for c in compared)
        rows.append(
            Row(
                p.id,
                p.item,
                p.source,
                _published_text(p),
                text,
                worst[0][0],
                _tolerance_text(p),
                REPRODUCED if ok else DIFFERS,
                "" if ok else f"the sweep's minimum-thrust α is {worst[2]:g}° at δa = {worst[1]:g}°",
            )
        )
    p = ref.value("fig_2_9.alpha_min_power_deg")
    power = ", ".join(
        f"{float(v['alpha_min_power_deg']):g}° (δa = {f:g}°)"
        for f, v in sorted(optimum.items())
        if not _isnan(v.get("alpha_min_power_deg"))
    )
    rows.append(
        Row(
            p.id,
            p.item,
            p.source,
            "not given",
            power or "—",
            None,
            "—",
            NOT_REPRODUCIBLE,
            "the dissertation's range is lost in the OCR text",
        )
    )
    rows += [_evaluate(inputs, c) for c in ref.claims_of(2, "fig_2_9.") + ref.claims_of(2, "fig_2_12.")]
    sec.blocks.append(("Trim (Figs 2.9, 2.11, 2.12)", rows))

    # stability
    rows = [_evaluate(inputs, c) for c in ref.claims_of(2, "fig_2_10.") + ref.claims_of(2, "fig_2_13.")]
    p = ref.value("fig_2_10.eigenvalues")
    rows.append(
        Row(
            p.id,
            p.item,
            p.source,
            "not given",
            "see the table below",
            None,
            "—",
            NOT_REPRODUCIBLE,
            "Fig. 2.10 plots the eigenvalues; the text gives no numbers",
        )
    )
    sec.blocks.append(("Stability (Figs 2.10, 2.13)", rows))
    sec.blocks.append(
        ("Our eigenvalues at the trim optimum points (no published numbers)", _eigen_table(inputs, ref, optimum))
    )

    # simulation
    rows = []
    for m in MANEUVERS:
        art = inputs.simulation(m)
        for what in ("peak_alpha_deg", "final_alpha_deg"):
            p = ref.value(f"fig_2_16.{m}.{what}")
            if art is None:
                rows.append(_missing_row(p, f"config trim.maneuvers has no {m} (not simulated)"))
                continue
            e = art.extra
            if not e.get("success"):
                rows.append(
                    Row(
                        p.id,
                        p.item,
                        p.source,
                        _published_text(p),
                        "—",
                        None,
                        _tolerance_text(p),
                        DIFFERS,
                        f"the simulation ended {e.get('status')}: {e.get('message')}",
                    )
                )
                continue
            ours = float(e[what])
            text = (
                f"{ours:.2f}° at t = {_g(e.get('t_peak_alpha_s'), 3)} s"
                if what == "peak_alpha_deg"
                else f"{ours:.2f}° at t = {_g(e.get('t_reached_s'), 3)} s"
            )
            swing, t_end = _gamma_swing(art)

            def sim_reason(
                what: str = what, e: Mapping[str, Any] = e, swing: float = swing, t_end: float = t_end, m: str = m
            ) -> str:
                if what == "peak_alpha_deg":
                    steady = ref.value(f"fig_2_16.{m}.final_alpha_deg").value
                    pub = ref.value(f"fig_2_16.{m}.peak_alpha_deg").value
                    return (
                        f"our α overshoots its final value by {float(e['peak_alpha_deg']) - float(e['final_alpha_deg']):.2f}° "
                        f"(published: {_g((pub or 0.0) - (steady or 0.0), 3)}° over {_g(steady)}°); after the command "
                        f"ends at t = {t_end:g} s the phugoid swings γ by {swing:.1f}° peak to peak (README, maneuver simulation)"
                    )
                return (
                    f"at t = {_g(e.get('t_reached_s'), 3)} s the lightly damped phugoid is still swinging (γ "
                    f"{swing:.1f}° peak to peak after the command ends)"
                )

            rows.append(_value_row(p, ours, text, reason=sim_reason))
    rows += [
        _evaluate(inputs, c)
        for c in ref.claims_of(2, "fig_2_14.") + ref.claims_of(2, "fig_2_15.") + ref.claims_of(2, "fig_2_16.")
    ]
    sec.blocks.append(("Maneuver simulation (Figs 2.14–2.16)", rows))
    return sec


def _eigen_table(inputs: Inputs, ref: Reference, optimum: Mapping[float, Mapping[str, Any]]) -> str:
    flap = _fig_2_10_flaperon(inputs)
    opt = next((v for f, v in optimum.items() if math.isclose(f, flap)), None)
    if opt is None:
        return f"Not computed: {_no_fig_2_10(inputs)}."
    ev = inputs.artifact("eigenvalues").frame
    sweep = ev[(ev["source"] == "sweep") & np.isclose(ev["flaperon_deg"].astype(float), flap)]
    lines = [
        [
            "trim point",
            "α (deg)",
            "V (m/s)",
            "mode",
            "eigenvalue (1/s)",
            "ω_n (rad/s)",
            "ζ",
            "period (s)",
            "t½ / t×2 (s)",
        ]
    ]
    for label, key in (("minimum thrust", "alpha_min_thrust_deg"), ("minimum power", "alpha_min_power_deg")):
        alpha = opt.get(key)
        if _isnan(alpha):
            continue
        pts = sweep[np.isclose(sweep["alpha_deg"].astype(float), float(alpha))]
        pts = pts[pts["mode"].notna()]
        seen: set[tuple[str, float]] = set()
        for r in pts.itertuples():
            im = abs(float(r.imag_radps))
            if (str(r.mode), round(float(r.real_per_s), 9)) in seen:
                continue
            seen.add((str(r.mode), round(float(r.real_per_s), 9)))
            eig = f"{float(r.real_per_s):.4g} ± {im:.4g}i" if im > 0 else f"{float(r.real_per_s):.4g}"
            half = r.t_half_s if not _isnan(r.t_half_s) else r.t_double_s
            tag = "" if _isnan(half) else (" (×2)" if _isnan(r.t_half_s) else "")
            lines.append(
                [
                    f"{label}, δa = {flap:g}°",
                    f"{float(alpha):g}",
                    _g(r.V_mps, 4),
                    str(r.mode),
                    eig,
                    _g(r.wn_radps, 4),
                    _g(r.zeta, 3),
                    _g(r.period_s, 4),
                    _g(half, 3) + tag,
                ]
            )
    if len(lines) == 1:
        return "Not computed: the trim optimum points have no eigenvalues (untrimmed)."
    return _markdown_table(lines)


def _chapter_3(inputs: Inputs, ref: Reference) -> Section:
    sec = Section(3, ["summary", "orderings", "trim_sweep", "published", "claims"])
    aircraft = inputs.artifact("trim_sweep").config["aircraft"]
    limits, nominal = aircraft["limits"], aircraft["nominal"]
    rows: list[Row] = []
    for control in ("incidence", "boom", "tail_incidence", "elevator"):
        for what in ("nominal", "range", "rate"):
            p = ref.value(f"table_3_1.{control}.{what}")
            if what == "nominal":
                ours: float | tuple[float, float] = float(nominal[f"{control}_deg"])
                text = f"{ours:g} deg"
            elif what == "range":
                ours = (float(limits[f"{control}_deg"][0]), float(limits[f"{control}_deg"][1]))
                text = f"{ours[0]:g} … {ours[1]:g} deg"
            else:
                ours = float(limits["rate_dps"][control])
                text = f"{ours:g} deg/s"

            def limit_reason(control: str = control, what: str = what, text: str = text, p: Published = p) -> str:
                if (control, what) == ("tail_incidence", "nominal"):
                    return (
                        f"the published nominal θ_t = {_g(p.value)}° would stall the tail in cruise under our "
                        "convention (θ_t from the fuselage axis, the tail sees α + θ_t − ε), so the cruise tail is "
                        f"aligned with the fuselage: θ_t = {text} (config/aircraft/ares_c.yaml; README)"
                    )
                return f"config/aircraft/ares_c.yaml sets {text}"

            rows.append(_value_row(p, ours, text, reason=limit_reason))
    sec.blocks.append(("Table 3.1: actuator constraints (the aircraft of the trim sweep artifact)", rows))

    orderings = inputs.artifact("orderings").frame
    known = {c.id: c for c in ref.claims_of(3, "orderings.")}
    rows = []
    for r in orderings.itertuples():
        cid = f"orderings.{r.claim}"
        claim = known.pop(cid, None) or Claim(
            cid,
            3,
            "—",
            str(r.statement),
            f"orderings.parquet (no citation in {ref.claims_csv})",
            "orderings",
            None,
            "orderings.parquet",
        )
        holds = None if _isnan(r.holds) else bool(r.holds)
        outcome = Outcome(
            holds,
            str(r.evidence),
            _ordering_reason(inputs, str(r.claim))
            if holds is False
            else (
                ""
                if holds
                else "orderings.parquet leaves it empty: a case it needs is not in config "
                "trajectories or did not solve (see the summary)"
            ),
        )
        row = _claim_row(claim, outcome)
        if holds is None:
            row = Row(
                row.id, row.item, row.source, row.published, row.ours, None, row.tolerance, NOT_COMPUTED, outcome.reason
            )
        rows.append(row)
    for claim in known.values():
        rows.append(
            Row(
                claim.id,
                claim.statement,
                f"{claim.figure}; {claim.source}",
                "claimed",
                "—",
                None,
                claim.criterion,
                NOT_COMPUTED,
                "orderings.parquet has no such claim",
            )
        )
    rows += [_evaluate(inputs, c) for c in ref.claims_of(3, "summary.") + ref.claims_of(3, "none.")]
    sec.blocks.append(("The dissertation's qualitative claims (spec equations.md §3.5)", rows))
    sec.blocks.append(("Per-case summary (`results/trajectories/summary.parquet`)", _summary_table(inputs)))
    return sec


def _summary_table(inputs: Inputs) -> str:
    s = inputs.artifact("summary")
    df = s.frame
    if df.empty:
        return "No trajectory case in this study (config trajectories)."
    units = s.extra.get("units", {})
    lines = [
        [
            "case",
            "kind",
            "c.g.",
            "T/W",
            "α_max (deg)",
            "V_f",
            f"undershoot ({units.get('undershoot', 'l')})",
            "undershoot (m)",
            f"climb alone ({units.get('climb_only_undershoot', 'l')})",
            f"dive altitude ({units.get('dive_altitude', 'l')})",
            f"V0 ({units.get('start_speed', '')})".replace(" ()", ""),
            "status (climb / dive)",
            "start",
            "resim. defect",
        ]
    ]
    for r in df.itertuples():
        lines.append(
            [
                str(r.name),
                str(r.kind),
                str(r.cg),
                _g(r.thrust_to_weight),
                _g(r.alpha_max_deg),
                _g(r.final_speed),
                _g(r.undershoot),
                _g(r.undershoot_m),
                _g(getattr(r, "climb_only_undershoot", None)),
                _g(r.dive_altitude, 3),
                _g(r.start_speed, 3),
                f"{r.status} / {r.dive_status}",
                "—" if _isnan(getattr(r, "start", None)) else str(r.start),
                _g(r.resimulation_defect, 2),
            ]
        )
    return _markdown_table(lines)


# --------------------------------------------------------------------------------------------
# rendering
# --------------------------------------------------------------------------------------------


def _cell(text: Any) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _markdown_table(lines: Sequence[Sequence[Any]]) -> str:
    head, *body = lines
    out = ["| " + " | ".join(_cell(c) for c in head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in body]
    return "\n".join(out)


def _rows_table(rows: Sequence[Row]) -> str:
    lines: list[list[Any]] = [
        ["id", "item", "source", "published", "ours", "rel. diff", "tolerance", "verdict", "reason"]
    ]
    for r in rows:
        lines.append(
            [
                f"`{r.id}`",
                r.item,
                r.source,
                r.published,
                r.ours,
                _pct(r.rel_diff),
                r.tolerance,
                f"**{r.verdict}**",
                r.reason or "—",
            ]
        )
    return _markdown_table(lines)


def _counts(rows: Sequence[Row]) -> dict[str, int]:
    return {v: sum(r.verdict == v for r in rows) for v in VERDICTS}


def render(sections: Sequence[Section], inputs: Inputs, ref: Reference) -> str:
    """The markdown text of the report."""
    out = [
        "# Reproduction report: Wickenheiser's dissertation against this run",
        "",
        f"Written by perchpipe {__version__} (`perchpipe.report.reproduction`) from this run's Parquet artifacts and from "
        f"the reference tables `{ref.published_csv}` and `{ref.claims_csv}` (the dissertation's numbers that no "
        "artifact carries and its qualitative claims, each citing its table, figure or text and the line of the OCR "
        "text `../shared/seed/000_4dc25ea616b7d136.txt`). Nothing here is typed by hand: every number of ours comes "
        "from an artifact listed under its chapter, with the artifact's perchpipe version and the hash of the config "
        "slice it was computed from.",
        "",
        "Verdicts: **reproduced** within the row's stated tolerance, or the claim holds on the artifacts; "
        "**differs** outside it, or the claim does not hold, with the reason; **not reproducible** the dissertation "
        "gives no clear number; **not computed** the config does not produce what the row needs; **not checked** a "
        "claim only a figure shows, which no artifact column measures. Relative difference = (ours − published) / "
        "|published| (for a range, from its nearer end).",
        "",
        "## Summary",
        "",
    ]
    lines: list[list[Any]] = [["chapter", *VERDICTS, "rows"]]
    for sec in sections:
        c = _counts(sec.rows)
        lines.append([_CHAPTER_TITLES[sec.chapter], *(c[v] for v in VERDICTS), len(sec.rows)])
    total = _counts([r for s in sections for r in s.rows])
    lines.append(["all", *(total[v] for v in VERDICTS), sum(total.values())])
    out += [_markdown_table(lines), ""]
    for sec in sections:
        out += [f"## {_CHAPTER_TITLES[sec.chapter]}", "", "Sources:", ""]
        out += [
            _markdown_table(
                [
                    ["input", "path", "artifact", "perchpipe", "schema", "config slice hash"],
                    *(inputs.provenance(k) for k in sec.sources),
                ]
            ),
            "",
        ]
        for title, block in sec.blocks:
            out += [f"### {title}", ""]
            out += [_rows_table(block) if isinstance(block, list) else block, ""]
    return "\n".join(out).rstrip() + "\n"


def build(inputs: Mapping[str, str], output: str | Path) -> str:
    """Write the reproduction report to ``output`` (atomically) and return its text.

    ``inputs`` maps the keys of :data:`ARTIFACTS` and :data:`REFERENCES` (all required) and
    ``simulation_<maneuver>`` (one per dissertation maneuver the config simulates) to paths;
    :func:`standard_inputs` gives the workflow's mapping.
    """
    inp = Inputs(inputs)
    ref = inp.reference
    sections = [_chapter_1(inp, ref), _chapter_2(inp, ref), _chapter_3(inp, ref)]
    text = render(sections, inp, ref)
    with atomic_path(output) as tmp:
        tmp.write_text(text, encoding="utf-8")
    total = _counts([r for s in sections for r in s.rows])
    log.info("reproduction report %s: %s", output, ", ".join(f"{v} {n}" for v, n in total.items()))
    return text


def run(*, inputs: Mapping[str, str], output: str, log: str | None = None) -> str:
    """Entry point of rule ``reproduction``: :func:`build` with the job's log."""
    configure_job_log(log)
    return build(inputs, output)
