"""Markdown rendering of the reproduction report: the summary of verdicts, each chapter's sources and rows."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from perchpipe import __version__
from perchpipe.report.reproduction.inputs import ReportInputs
from perchpipe.report.reproduction.references import Reference
from perchpipe.report.reproduction.verdicts import VERDICTS, Row, Section, fmt_pct

__all__ = ["CHAPTER_TITLES", "counts", "markdown_table", "render"]

CHAPTER_TITLES = {
    1: "Chapter 1: gull-wing lifting-line study",
    2: "Chapter 2: ARES-C aerodynamics, trim, stability and maneuvers",
    3: "Chapter 3: perching trajectory optimisation",
}


def _cell(text: Any) -> str:
    """A table cell's text with Markdown's pipe escaped and newlines folded."""
    return str(text).replace("|", "\\|").replace("\n", " ")


def markdown_table(lines: Sequence[Sequence[Any]]) -> str:
    """A Markdown table from ``lines`` (the first is the header)."""
    head, *body = lines
    out = ["| " + " | ".join(_cell(c) for c in head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in body]
    return "\n".join(out)


def _rows_table(rows: Sequence[Row]) -> str:
    """The Markdown table of report rows (id, item, source, published, ours, difference, verdict, reason)."""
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
                fmt_pct(r.rel_diff),
                r.tolerance,
                f"**{r.verdict}**",
                r.reason or "—",
            ]
        )
    return markdown_table(lines)


def counts(rows: Sequence[Row]) -> dict[str, int]:
    """How many ``rows`` have each verdict, in the order of :data:`VERDICTS`."""
    return {v: sum(r.verdict == v for r in rows) for v in VERDICTS}


def render(sections: Sequence[Section], inputs: ReportInputs, ref: Reference) -> str:
    """The markdown text of the report."""
    out = [
        "# Reproduction report: Wickenheiser's dissertation against this run",
        "",
        f"Written by perchpipe {__version__} (`perchpipe.report.reproduction`) from this run's Parquet artifacts "
        f"and from the reference tables `{ref.published_csv}` and `{ref.claims_csv}` (the dissertation's numbers "
        "that no artifact carries and its qualitative claims, each citing its table, figure or text and the line of "
        "the OCR text `../shared/seed/000_4dc25ea616b7d136.txt`). Nothing here is typed by hand: every number of ours "
        "comes from an artifact listed under its chapter, with the artifact's perchpipe version and the hash of the "
        "config slice it was computed from.",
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
        c = counts(sec.rows)
        lines.append([CHAPTER_TITLES[sec.chapter], *(c[v] for v in VERDICTS), len(sec.rows)])
    total = counts([r for s in sections for r in s.rows])
    lines.append(["all", *(total[v] for v in VERDICTS), sum(total.values())])
    out += [markdown_table(lines), ""]
    for sec in sections:
        out += [f"## {CHAPTER_TITLES[sec.chapter]}", "", "Sources:", ""]
        out += [
            markdown_table(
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
