"""Chapter 3 rows: Table 3.1 (actuator limits), the trajectory claims (orderings, summary evaluators), the cases."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from perchpipe.report.reproduction.inputs import ReportInputs
from perchpipe.report.reproduction.references import Claim, Reference
from perchpipe.report.reproduction.render import markdown_table
from perchpipe.report.reproduction.verdicts import (
    NOT_COMPUTED,
    Outcome,
    Row,
    Section,
    claim_row,
    evaluate,
    evaluator,
    fmt,
    is_nan,
    value_row,
)

__all__ = ["chapter_3"]


def _at(df: pd.DataFrame, **values: float) -> pd.DataFrame:
    """Rows of ``df`` whose columns equal ``values`` (to np.isclose)."""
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
    "on_artificial_bound",
    "artificial_bounds_active",
)
#: The bases of a claim that holds (the orderings artifact's ``basis`` column; issue 19).
BY_SEARCH, BY_CONSTRUCTION = "by search", "by construction"


def _solved(inputs: ReportInputs) -> tuple[pd.DataFrame, dict[str, float]]:
    """The solved cases of the summary, those on an artificial bound included (:func:`_counted`
    separates them), and the sweeps' baseline (config trajectories.baseline)."""
    art = inputs.artifact("summary")
    df = art.frame
    if df.empty:  # no case configured: an empty frame with the columns the checks read
        df = pd.DataFrame(columns=list(_SUMMARY_READ))
    else:
        df = df[df["success"].astype(bool) & df["undershoot"].notna()]
    base = art.config["trajectories"]["baseline"]
    return df, {k: float(base[k]) for k in ("thrust_to_weight", "alpha_max_deg", "final_speed")}


def _on_artificial_bound(df: pd.DataFrame) -> np.ndarray:
    """Which rows of ``df`` sit on an artificial bound (False for a summary without the column)."""
    if "on_artificial_bound" not in df:
        return np.zeros(len(df), dtype=bool)
    return np.array([not is_nan(v) and bool(v) for v in df["on_artificial_bound"]], dtype=bool)


def _artificial_text(df: pd.DataFrame) -> str:
    """The cases of ``df`` on an artificial bound, each with its bounds ("" if none)."""
    flagged = df[_on_artificial_bound(df)]
    parts = []
    for r in flagged.itertuples():
        bounds = getattr(r, "artificial_bounds_active", None)
        parts.append(f"{r.name} on {bounds if isinstance(bounds, str) and bounds else 'an artificial bound'}")
    return "; ".join(parts)


def _not_counted(needed: pd.DataFrame, evidence: str) -> Outcome | None:
    """The outcome of a claim that needs a case on an artificial bound: not decided, the case named
    (such an optimum is not a result, issue 19). None when every needed case counts."""
    text = _artificial_text(needed)
    if not text:
        return None
    return Outcome(None, evidence, f"not counted: {text}, an artificial bound (not a result)")


def _by_search(outcome: Outcome) -> Outcome:
    """``outcome`` with its evidence marked "by search" when it holds: the summary's claims compare
    the optima of different models or c.g. positions, none of them nested, so no construction applies."""
    if outcome.holds:
        return Outcome(outcome.holds, f"{BY_SEARCH}: {outcome.evidence}", outcome.reason)
    return outcome


def _neutral(df: pd.DataFrame, kind: str, base: Mapping[str, float]) -> pd.DataFrame:
    """Cases of ``kind`` at the baseline α_max and final speed (aircraft at the neutral c.g.)."""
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


def _paired(a: pd.DataFrame, b: pd.DataFrame) -> pd.DataFrame:
    """The rows of ``a`` and ``b`` at the T/W levels both have (the cases :func:`_pairs` compares)."""
    common = sorted(set(a["thrust_to_weight"].astype(float)) & set(b["thrust_to_weight"].astype(float)))
    both = pd.concat([a, b])
    return both[np.isin(both["thrust_to_weight"].astype(float), common)]


@evaluator("summary.lower_alpha_max_longer")
def _lower_alpha_longer(inputs: ReportInputs, claim: Claim) -> Outcome:
    df, base = _solved(inputs)
    pm = _at(
        df[df["kind"] == "point_mass"], thrust_to_weight=base["thrust_to_weight"], final_speed=base["final_speed"]
    ).sort_values("alpha_max_deg")
    if len(pm) < 2:
        return Outcome(None, "needs two solved point-mass α_max cases (config trajectories.point_mass.alpha_max_deg)")
    t = pm["climb_time"].to_numpy(float)
    evidence = (
        f"α_max {', '.join(f'{a:g}' for a in pm['alpha_max_deg'])}: climb time {', '.join(fmt(x) for x in t)} √(l/g)"
    )
    return _not_counted(pm, evidence) or _by_search(
        Outcome(bool(np.all(np.diff(t) <= (claim.threshold or 0.0))), evidence)
    )


@evaluator("summary.extents_order_one")
def _extents(inputs: ReportInputs, claim: Claim) -> Outcome:
    df, _ = _solved(inputs)
    if df.empty:
        return Outcome(None, "no solved trajectory case (config trajectories)")
    flagged = _artificial_text(df)
    df = df[~_on_artificial_bound(df)]  # a claim over every case: the flagged ones are left out, and named
    if df.empty:
        return Outcome(None, "no solved case off an artificial bound", f"not counted: {flagged}")
    j = df["undershoot"].astype(float)
    k = claim.threshold or 10.0
    left_out = f" ({flagged}, an artificial bound, not counted)" if flagged else ""
    return Outcome(
        bool(((j > 1 / k) & (j < k)).all()),
        f"undershoot of {len(j)} solved cases: {fmt(j.min())} … {fmt(j.max())} l{left_out}",
    )


@evaluator("summary.conventional_larger_than_point_mass")
def _conventional_larger(inputs: ReportInputs, claim: Claim) -> Outcome:
    df, base = _solved(inputs)
    if df.empty:
        return Outcome(None, "no solved trajectory case (config trajectories)")
    conv, pm = _neutral(df, "conventional", base), _neutral(df, "point_mass", base)
    pairs = _pairs(conv, pm)
    if not pairs:
        return Outcome(None, "no T/W with both a solved conventional (neutral c.g.) and a point-mass case")
    evidence = "; ".join(f"T/W {T:g}: conventional {fmt(c)}, point mass {fmt(p)} l" for T, c, p in pairs)
    return _not_counted(_paired(conv, pm), evidence) or _by_search(Outcome(all(c > p for _, c, p in pairs), evidence))


@evaluator("summary.morphing_tighter")
def _morphing_tighter(inputs: ReportInputs, claim: Claim) -> Outcome:
    df, base = _solved(inputs)
    if df.empty:
        return Outcome(None, "no solved trajectory case (config trajectories)")
    morph, conv = _neutral(df, "morphing", base), _neutral(df, "conventional", base)
    pairs = _pairs(morph, conv)
    if not pairs:
        return Outcome(None, "no T/W with both a solved morphing and a conventional case (neutral c.g.)")
    evidence = "; ".join(f"T/W {T:g}: morphing {fmt(m)}, conventional {fmt(c)} l" for T, m, c in pairs)
    return _not_counted(_paired(morph, conv), evidence) or _by_search(
        Outcome(all(m < c for _, m, c in pairs), evidence)
    )


def _ordering_reason(inputs: ReportInputs, cid: str) -> str:
    """Why an orderings claim fails (docs/decisions.md, Chapter 3), with its numbers from the summary."""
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
            "tail's and body's separated drag, so the two are different aerodynamics (docs/decisions.md, Chapter 3)"
        )
    if cid == "morphing_cg_insensitive":
        return (
            "the morphing NLP is the most multimodal of the study and its c.g. cases are not nested, so no "
            "construction makes their comparison global (docs/decisions.md, Chapter 3)"
        )
    if cid == "no_dive_at_high_thrust":
        traj = inputs.artifact("summary").config["trajectories"]
        high = df[df["thrust_to_weight"].astype(float) >= 0.25 - 1e-9]
        dives = ", ".join(
            f"{r.name} {fmt(float(r.dive_altitude), 3)} l" for r in high.itertuples() if float(r.dive_altitude) >= 0.05
        )
        if traj.get("dive_priority", "weighted") == "lexicographic":
            return (
                f"{dives or 'a case'} dives even with the undershoot held within "
                f"{fmt(traj.get('lexicographic_tolerance', 1e-3))} l of its optimum: the climb's best start is "
                "not reached from a level trim without losing height (docs/decisions.md, Chapter 3)"
            )
        return (
            f"{dives or 'a case'} dives: the joint cost weighs the dive altitude at dive_weight = "
            f"{fmt(traj.get('dive_weight'))} of the undershoot, and that dive buys undershoot; "
            "dive_priority: lexicographic implements the dissertation's order (docs/decisions.md, Chapter 3)"
        )
    if cid == "morphing_keeps_authority":
        return (
            "our conventional optimum rarely saturates its elevator (it pitches with thrust and α, not at the "
            "δe limits), while the morphing optima swing the tail through stall late in the climb (boom down, "
            "tail incidence toward -60°: its mixing state falls to 0 and the elevator acts neither way; "
            "Fig. 3.23; docs/decisions.md, Chapter 3)"
        )
    return "the optimum found does not satisfy the ordering"


def _ordering_row(inputs: ReportInputs, claim: Claim, r: Any) -> Row:
    """The report row of one row ``r`` of the orderings artifact: the evidence says on which basis
    a claim holds ("by search": on the cases' own optima; "by construction": only with a nested
    sweep's running minimum, the search holes named), and a claim left undecided because a case it
    needs sits on an artificial bound says so, naming the case (an older artifact without the
    ``basis`` column is shown as it is)."""
    holds = None if is_nan(r.holds) else bool(r.holds)
    basis = getattr(r, "basis", None)
    basis = None if is_nan(basis) else str(basis)
    evidence = f"{basis}: {r.evidence}" if holds and basis else str(r.evidence)
    if holds is False:
        reason = _ordering_reason(inputs, str(r.claim))
    elif holds and basis == BY_CONSTRUCTION:
        reason = (
            "holds by construction only: along this nested sweep a less capable case's optimum is feasible for "
            "the more capable one, and the search of a case named in the evidence missed it (a hole of its search)"
        )
    elif holds:
        reason = ""
    else:
        df, _ = _solved(inputs)
        flagged = df[_on_artificial_bound(df)]
        # the orderings name each case they did not count (perchpipe.stages.trajectory.claims)
        named_in = [f"{n} is on the artificial bound" in str(r.evidence) for n in flagged["name"]]
        named = _artificial_text(flagged[named_in])
        reason = (
            f"not counted: {named}, an artificial bound (such an optimum is not a result)"
            if named
            else "orderings.parquet leaves it empty: a case it needs is not in config "
            "trajectories or did not solve (see the summary)"
        )
    row = claim_row(claim, Outcome(holds, evidence, reason))
    if holds is None:
        return Row(row.id, row.item, row.source, row.published, row.ours, None, row.tolerance, NOT_COMPUTED, reason)
    if reason and holds:
        return Row(row.id, row.item, row.source, row.published, row.ours, None, row.tolerance, row.verdict, reason)
    return row


def chapter_3(inputs: ReportInputs, ref: Reference) -> Section:
    """Chapter 3 of the report: Table 3.1, the orderings and summary claims, and the per-case table."""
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

            def limit_reason(text: str = text) -> str:
                return f"config/aircraft/ares_c.yaml sets {text}"

            rows.append(value_row(p, ours, text, reason=limit_reason))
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
        rows.append(_ordering_row(inputs, claim, r))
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
    rows += [evaluate(inputs, c) for c in ref.claims_of(3, "summary.") + ref.claims_of(3, "none.")]
    sec.blocks.append(("The dissertation's qualitative claims (docs/methods/ch3-perching.md)", rows))
    sec.blocks.append(("Per-case summary (`results/trajectories/summary.parquet`)", _summary_table(inputs)))
    return sec


def _summary_table(inputs: ReportInputs) -> str:
    """The per-case Markdown table of the trajectory summary."""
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
            f"dive altitude ({units.get('dive_altitude', 'l')})",
            f"V0 ({units.get('start_speed', '')})".replace(" ()", ""),
            "status (climb / dive)",
            "search: best found by / starts",
            "active bounds",
            "flags",
            "resim. defect",
        ]
    ]
    for r in df.itertuples():
        lines.append(
            [
                str(r.name),
                str(r.kind),
                str(r.cg),
                fmt(r.thrust_to_weight),
                fmt(r.alpha_max_deg),
                fmt(r.final_speed),
                fmt(r.undershoot),
                fmt(r.undershoot_m),
                fmt(r.dive_altitude, 3),
                fmt(r.start_speed, 3),
                f"{r.status} / {r.dive_status}",
                _search_cell(r),
                _text(getattr(r, "active_bounds", None)) or "none",
                _flags(r),
                fmt(r.resimulation_defect, 2),
            ]
        )
    return markdown_table(lines)


def _text(value: Any) -> str:
    """A string cell of the summary ("" for None/NaN, e.g. a summary written before the search)."""
    return "" if is_nan(value) or value is None else str(value)


def _search_cell(r: Any) -> str:
    """ "m / K": how many of the case's K starts reached its best (— without a search record)."""
    found, starts = getattr(r, "search_best_found_by", None), getattr(r, "search_starts", None)
    if is_nan(found) or is_nan(starts):
        return "—"
    return f"{int(found)} / {int(starts)}"


def _flags(r: Any) -> str:
    """What keeps a case from counting, or qualifies it: an artificial bound at its optimum (named),
    a climb flown through the perch point and back; "—" for neither."""
    flags = []
    if not is_nan(getattr(r, "on_artificial_bound", None)) and bool(r.on_artificial_bound):
        bounds = _text(getattr(r, "artificial_bounds_active", None)) or "an artificial bound"
        flags.append(f"on {bounds}: not counted")
    if not is_nan(getattr(r, "flown_through", None)) and bool(r.flown_through):
        flags.append("flown through")
    return "; ".join(flags) or "—"
