"""The dissertation's qualitative results (orderings of the undershoot) checked on a study summary.

Each case's optimum comes from its own independent global search (issue 19), so a claim is first
checked on those optima: its ``basis`` is then "by search". Along a *nested* sweep (a larger T/W or
α_max at the same model, c.g. and final speed) the less capable case's optimum is a feasible point
of the more capable one, so the more capable case's undershoot may legitimately be replaced by
``min(own, predecessor's)``; a claim that holds only after that replacement is "by construction",
and its evidence names each search hole. A case whose optimum sits on an artificial bound
(``on_artificial_bound``) is not a result: a claim that needs it is not decided.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

__all__ = ["BY_CONSTRUCTION", "BY_SEARCH", "CLAIM_COLUMNS", "orderings"]

BY_SEARCH = "by search"
BY_CONSTRUCTION = "by construction"
#: Columns of the orderings artifact.
CLAIM_COLUMNS = ["claim", "statement", "holds", "basis", "evidence"]


def _usable(frame: pd.DataFrame) -> pd.DataFrame:
    """The solved cases (success and an undershoot), whether or not they sit on an artificial bound."""
    return frame[frame["success"].astype(bool) & frame["undershoot"].notna()]


def _flag(rows: pd.DataFrame, column: str) -> np.ndarray:
    """``rows[column]`` as booleans, False where the column or the value is missing (older summaries)."""
    if column not in rows:
        return np.zeros(len(rows), dtype=bool)
    return np.array([bool(v) if v is not None and not pd.isna(v) else False for v in rows[column]], dtype=bool)


def _bounds_of(row: Any) -> str:
    """The artificial bounds a case's optimum sits on, as recorded in the summary row."""
    for column in ("artificial_bounds_active", "active_bounds"):
        value = getattr(row, column, None)
        if isinstance(value, str) and value:
            return value
    return "an artificial bound"


def _not_counted(rows: pd.DataFrame) -> str | None:
    """Evidence naming the cases of ``rows`` on an artificial bound (None if there is none)."""
    flagged = rows[_flag(rows, "on_artificial_bound")]
    if flagged.empty:
        return None
    return "; ".join(
        f"{r.name} is on the artificial bound {_bounds_of(r)}, so it is not counted as a result"
        for r in flagged.itertuples()
    )


def _fmt(values: list[float]) -> str:
    return ", ".join(f"{v:.4g}" for v in values)


@dataclass(frozen=True)
class _Verdict:
    """One claim's outcome: holds (None: not decided), its basis and the numbers behind it."""

    holds: bool | None
    basis: str | None
    evidence: str


def _search_only(holds: bool | None, evidence: str) -> _Verdict:
    """A claim that compares non-nested cases: it can only hold by search."""
    return _Verdict(holds, BY_SEARCH if holds else None, evidence)


def _falling(rows: pd.DataFrame, key: str, label: str, tolerance: float, *, nested: bool) -> _Verdict:
    """Whether the undershoot falls with ``key`` (non-increasing within ``tolerance``) on ``rows``.

    With ``nested`` (the feasible sets grow with ``key``), a failure on the cases' own optima is
    checked again on the running minimum: every less capable case's optimum is feasible for the
    more capable one, so min(own, predecessors') is a legitimate bound, and every case above it
    is named as a hole of its search."""
    rows = rows.sort_values(key)
    x = rows[key].astype(float).tolist()
    J = rows["undershoot"].astype(float).to_numpy()
    names = rows["name"].astype(str).tolist()
    evidence = f"{label} {_fmt(x)}: undershoot {_fmt(J.tolist())} l"
    if len(J) < 2:
        return _Verdict(None, None, evidence)
    by_search = bool(np.all(np.diff(J) <= tolerance))
    if not nested:
        return _search_only(by_search, evidence)
    best = np.minimum.accumulate(J)
    holes = [
        f"case {names[i]}'s search missed the optimum of {names[int(np.argmin(J[: i + 1]))]} "
        f"({best[i]:.4g} l < {J[i]:.4g} l), which is feasible for it"
        for i in range(len(J))
        if J[i] > best[i] + tolerance
    ]
    evidence = "; ".join([evidence, *holes])
    if by_search:
        return _Verdict(True, BY_SEARCH, evidence)
    if np.all(np.diff(best) <= tolerance):  # always, for a running minimum: the claim is then nestedness alone
        return _Verdict(True, BY_CONSTRUCTION, f"{evidence} (running minimum {_fmt(best.tolist())} l)")
    return _Verdict(False, None, evidence)


def orderings(frame: pd.DataFrame, baseline: Mapping[str, float], *, tolerance: float = 1e-3) -> pd.DataFrame:
    """The qualitative results of the dissertation (Figs 3.8–3.23) checked on a study
    summary (:func:`~perchpipe.stages.trajectory.summary.summary`'s frame): one row per claim
    (:data:`CLAIM_COLUMNS`) with ``holds`` True/False, or None when a case it needs is absent,
    failed or on an artificial bound; ``basis`` "by search" (it holds on the cases' own optima),
    "by construction" (only once a nested sweep's undershoot is the running minimum over its less
    capable cases; the T/W and α_max sweeps alone) or None (it does not hold, or was not decided);
    and the numbers behind it (``evidence``).

    "Falls with" means non-increasing within ``tolerance`` (l). The final speed is a terminal
    equality, so its sweep is not nested, and neither are the c.g., model and authority claims.
    """
    ok = _usable(frame)
    T0, a0, v0 = (float(baseline[k]) for k in ("thrust_to_weight", "alpha_max_deg", "final_speed"))
    at = lambda df, **kw: df[np.logical_and.reduce([np.isclose(df[k].astype(float), v) for k, v in kw.items()])]  # noqa: E731
    pm = ok[ok["kind"] == "point_mass"]
    rows: list[dict[str, Any]] = []

    def claim(name: str, text: str, needs: pd.DataFrame, check: Callable[[pd.DataFrame], _Verdict]) -> None:
        """Add claim ``name``, decided by ``check`` on the cases ``needs`` unless one of them is on
        an artificial bound (then holds None, the evidence naming it and the counted numbers)."""
        excluded = _not_counted(needs)
        if excluded is not None:
            counted = needs[~_flag(needs, "on_artificial_bound")]
            rest = check(counted).evidence if len(counted) else "none"
            v = _Verdict(None, None, f"{excluded}; counted: {rest}")
        else:
            v = check(needs)
        rows.append({"claim": name, "statement": text, "holds": v.holds, "basis": v.basis, "evidence": v.evidence})

    def falling(name: str, text: str, df: pd.DataFrame, key: str, label: str, nested: bool) -> None:
        claim(name, text, df, lambda d: _falling(d, key, label, tolerance, nested=nested))

    falling(
        "point_mass_thrust",
        "point mass: undershoot falls with T/W",
        at(pm, alpha_max_deg=a0, final_speed=v0),
        "thrust_to_weight",
        "T/W",
        True,
    )
    falling(
        "point_mass_alpha_max",
        "point mass: undershoot falls with alpha_max",
        at(pm, thrust_to_weight=T0, final_speed=v0),
        "alpha_max_deg",
        "alpha_max",
        True,
    )
    falling(
        "point_mass_final_speed",
        "point mass: a larger allowed final speed gives less undershoot",
        at(pm, thrust_to_weight=T0, alpha_max_deg=a0),
        "final_speed",
        "V_f",
        False,
    )
    for kind in ("conventional", "morphing"):
        ac = at(ok[(ok["kind"] == kind) & (ok["cg"] == "neutral")], alpha_max_deg=a0, final_speed=v0)
        falling(
            f"{kind}_thrust", f"{kind}: undershoot falls with T/W (neutral c.g.)", ac, "thrust_to_weight", "T/W", True
        )
    _model_claims(claim, ok, at, T0, a0, v0, tolerance)
    return pd.DataFrame(rows, columns=CLAIM_COLUMNS)


def _model_claims(claim, ok: pd.DataFrame, at, T0: float, a0: float, v0: float, tolerance: float) -> None:
    """The claims that compare different models or c.g. positions (none nested: by search only)."""
    order = ("point_mass", "morphing", "conventional")
    base = at(ok, alpha_max_deg=a0, final_speed=v0)
    base = base[base["kind"].isin(order) & ((base["kind"] == "point_mass") | (base["cg"] == "neutral"))]
    # only the T/W levels with all three kinds are compared: the cases a level needs
    full = [T for T in sorted(set(base["thrust_to_weight"].astype(float))) if _kinds_at(base, at, T) == set(order)]
    triples = base[np.isin(base["thrust_to_weight"].astype(float), full)] if full else base.iloc[:0]

    def kinds(d: pd.DataFrame) -> _Verdict:
        held, parts = [], []
        for T in full:
            at_T = at(d, thrust_to_weight=T)
            if set(at_T["kind"]) != set(order):
                continue
            j = [float(at_T[at_T["kind"] == k]["undershoot"].iloc[0]) for k in order]
            held.append(j[0] <= j[1] + tolerance and j[1] <= j[2] + tolerance)
            parts.append(f"T/W {T:g}: {_fmt(j)} l")
        return _search_only(bool(all(held)) if held else None, "; ".join(parts) or "no T/W with all three kinds")

    claim("point_mass_morphing_conventional", "point mass <= morphing <= conventional at equal T/W", triples, kinds)
    cg_rows = {
        kind: at(ok[ok["kind"] == kind], thrust_to_weight=T0, alpha_max_deg=a0, final_speed=v0)
        for kind in ("conventional", "morphing")
    }

    def by_cg(d: pd.DataFrame) -> dict[str, float]:
        return {str(r.cg): float(r.undershoot) for r in d.itertuples()}

    def listed(c: dict[str, float]) -> str:
        return ", ".join(f"{k} {v:.4g}" for k, v in sorted(c.items())) + " l"

    def cg_order(d: pd.DataFrame) -> _Verdict:
        c = by_cg(d)
        have = {"stable", "neutral", "unstable"} <= set(c)
        return _search_only((c["unstable"] < c["neutral"] < c["stable"]) if have else None, listed(c))

    def unstable_below(d: pd.DataFrame) -> _Verdict:
        c = by_cg(d)
        return _search_only((c["unstable"] < c["stable"]) if {"stable", "unstable"} <= set(c) else None, listed(c))

    conv = cg_rows["conventional"]
    claim("conventional_cg_order", "conventional: unstable < neutral < stable c.g.", conv, cg_order)
    claim(
        "conventional_unstable_below_stable",
        "conventional: an unstable c.g. gives less undershoot than a stable one",
        conv[conv["cg"].isin(["stable", "unstable"])],
        unstable_below,
    )

    def insensitive(d: pd.DataFrame) -> _Verdict:
        spread = {}
        for kind in ("conventional", "morphing"):
            v = by_cg(d[d["kind"] == kind])
            spread[kind] = (max(v.values()) - min(v.values())) if len(v) >= 2 else None
        text = ", ".join(f"{k} {'n/a' if v is None else f'{v:.4g}'}" for k, v in spread.items())
        return _search_only(
            (spread["morphing"] < spread["conventional"]) if None not in spread.values() else None,
            f"spread over c.g.: {text} l",
        )

    claim(
        "morphing_cg_insensitive",
        "morphing: the undershoot is less sensitive to the c.g. than the conventional's",
        pd.concat(list(cg_rows.values())),
        insensitive,
    )
    dives = ok[(ok["thrust_to_weight"].astype(float) >= 0.25 - 1e-9) & ok["dive_success"].astype(bool)]

    def no_dive(d: pd.DataFrame) -> _Verdict:
        return _search_only(
            bool((d["dive_altitude"].astype(float) < 0.05).all()) if len(d) else None,
            ", ".join(f"{r.name} {float(r.dive_altitude):.3g}" for r in d.itertuples())
            or "no solved dive at T/W >= 0.25",
        )

    claim("no_dive_at_high_thrust", "T/W >= 0.25: the dive needs no altitude (< 0.05 l)", dives, no_dive)
    if "authority_both_fraction" in ok:
        baseline = at(ok[ok["cg"] == "neutral"], thrust_to_weight=T0, alpha_max_deg=a0, final_speed=v0)
        neutral = {k: baseline[baseline["kind"] == k] for k in ("conventional", "morphing")}

        def authority(d: pd.DataFrame) -> _Verdict:
            a = {k: d[d["kind"] == k]["authority_both_fraction"].dropna() for k in ("conventional", "morphing")}
            if not all(len(v) for v in a.values()):
                return _Verdict(None, None, "cases missing")
            c, m = float(a["conventional"].iloc[0]), float(a["morphing"].iloc[0])
            return _search_only(
                bool(m > c), f"fraction of the manoeuvre with both: conventional {c:.3f}, morphing {m:.3f}"
            )

        claim(
            "morphing_keeps_authority",
            "morphing keeps elevator authority both ways over more of the manoeuvre",
            pd.concat(list(neutral.values())),
            authority,
        )


def _kinds_at(df: pd.DataFrame, at, T: float) -> set[str]:
    """The kinds of case ``df`` holds at T/W ``T``."""
    return set(at(df, thrust_to_weight=T)["kind"])
