"""The calibration block of the report's Chapter 2 (issue 18): every target published, uncalibrated, calibrated.

Read from the calibration stage's two artifacts (``calibration_targets``, ``calibration_parameters``):
the targets with their source sentence, the metric before and after the fit with its verdict, and
the fitted parameters with their bounds. A block of text, not report rows: the Chapter 2 rows
above judge the downstream artifacts (which use the calibrated aircraft); this block says how the
calibration moved each target.
"""

from __future__ import annotations

import math
from typing import Any

from perchpipe.report.reproduction.inputs import ReportInputs
from perchpipe.report.reproduction.render import markdown_table

__all__ = ["SOURCES", "calibration_block"]

#: the report inputs this block reads
SOURCES = ["calibration_parameters", "calibration_targets"]


def _num(x: object) -> str:
    v = float(x)  # type: ignore[arg-type]
    return "—" if not math.isfinite(v) else f"{v:.4g}"


def _published(row: Any) -> str:
    lo, hi, p = (float(getattr(row, k)) for k in ("published_min", "published_max", "published"))
    if math.isfinite(lo) and math.isfinite(hi):
        return f"{lo:g}–{hi:g}"
    if not math.isfinite(p):
        return "(statement)"
    sigma = float(row.sigma)
    return f"{p:g}" + (f" (σ {sigma:g})" if math.isfinite(sigma) else "")


def calibration_block(inputs: ReportInputs) -> tuple[str, str]:
    """(title, markdown) of the calibration block."""
    targets = inputs.artifact("calibration_targets")
    params = inputs.artifact("calibration_parameters").frame
    extra = targets.extra
    lines = [["id", "kind", "source", "published", "uncalibrated", "calibrated", "evidence (calibrated)"]]
    for r in targets.frame.itertuples():
        lines.append(
            [
                r.id,  # plain: the report's rows above are found by their `id`
                r.kind,
                f"OCR {r.ocr_lines}: “{r.source}”",
                _published(r),
                f"{_num(r.uncalibrated)} ({r.uncalibrated_verdict})",
                f"{_num(r.calibrated)} (**{r.calibrated_verdict}**)",
                r.calibrated_evidence,
            ]
        )
    plines = [["parameter", "unit", "initial", "fitted", "bounds", "on a bound", "typical", "note"]]
    for p in params.itertuples():
        plines.append(
            [
                f"`{p.key}`",
                p.unit,
                f"{p.initial:.4g}",
                f"{p.fitted:.4g}",
                f"[{p.lower:g}, {p.upper:g}]",
                p.at_bound or "no",
                p.typical,
                p.note or "—",
            ]  # fmt: skip
        )
    head = (
        f"Fit ({'enabled' if extra.get('enabled') else 'disabled: fitted = initial'}): status {extra.get('status')} "
        f"({extra.get('message')}), {extra.get('nfev')} residual evaluations of the best start, cost ½Σr² "
        f"{_num(extra.get('cost_initial', math.nan))} → {_num(extra.get('cost', math.nan))}. Targets from "
        "`resources/dissertation/calibration_targets.csv`; the downstream stages use the calibrated aircraft."
    )
    optima = extra.get("local_optima") or []
    if optima:
        costs = ", ".join(_num(float(o["robust_cost"])) for o in optima)
        best = min(optima, key=lambda o: (float(o["robust_cost"]), int(o["start"])))
        head += (
            f" Multi-start: {len(optima)} local fits (the aircraft file's values and Sobol points over the "
            f"bounds), robust (Cauchy) costs {costs}; the best, start {best['start']}, is the fit."
        )
    text = "\n\n".join([head, markdown_table(plines), markdown_table(lines)])
    return "Calibration of the stand-in (issue 18): published / uncalibrated / calibrated", text
