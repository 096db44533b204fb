"""Where a study's wall time went, from its Snakemake log: ``python bench/study_log.py LOG``.

Snakemake prints a timestamp before every job it starts (``[Tue Dec 22 10:35:11 2026]`` then
``rule NAME:`` or ``localrule NAME:`` and ``jobid: N``) and before every job it finishes
(``Finished jobid: N (Rule: NAME)``). From those pairs this prints, per rule, its jobs, their
summed and longest durations (minutes) and their share of all job time, then the longest jobs and
the run's wall time (first start to last finish). Job time summed over rules exceeds the wall time
by the jobs' overlap (``-j2``: at most about twice). Timestamps have a resolution of a second.
"""

from __future__ import annotations

import re
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

_STAMP = re.compile(r"^\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\]$")
_START = re.compile(r"^(?:local)?rule (\w+):$")
_JOBID = re.compile(r"^\s+jobid: (\d+)$")
_WILDCARDS = re.compile(r"^\s+wildcards: (.*)$")
_FINISH = re.compile(r"^Finished jobid: (\d+) \(Rule: (\w+)\)$")


@dataclass(frozen=True)
class Job:
    """One job of the log: rule, wildcards (as printed), start and finish times."""

    jobid: int
    rule: str
    wildcards: str
    start: datetime
    finish: datetime

    @property
    def minutes(self) -> float:
        return (self.finish - self.start).total_seconds() / 60.0


def parse(lines: Iterable[str]) -> list[Job]:
    """The finished jobs of a Snakemake log, in the order they finished."""
    stamp: datetime | None = None
    pending: dict[int, tuple[str, str, datetime]] = {}
    current: tuple[str, datetime] | None = None  # the rule just started, until its jobid line
    last_id: int | None = None
    jobs: list[Job] = []
    for raw in lines:
        line = raw.rstrip("\n")
        if m := _STAMP.match(line):
            stamp = datetime.strptime(" ".join(m.group(1).split()), "%a %b %d %H:%M:%S %Y")
            current = None
        elif (m := _START.match(line)) and stamp is not None:
            current, last_id = (m.group(1), stamp), None
        elif (m := _JOBID.match(line)) and current is not None:
            last_id = int(m.group(1))
            pending[last_id] = (current[0], "", current[1])
            current = None
        elif (m := _WILDCARDS.match(line)) and last_id is not None and last_id in pending:
            rule, _, start = pending[last_id]
            pending[last_id] = (rule, m.group(1), start)
        elif (m := _FINISH.match(line)) and stamp is not None:
            jobid = int(m.group(1))
            if jobid in pending:
                rule, wildcards, start = pending.pop(jobid)
                jobs.append(Job(jobid, rule, wildcards, start, stamp))
    return jobs


def report(jobs: Sequence[Job], top: int = 10) -> str:
    """The per-rule table, the ``top`` longest jobs and the wall time, as text."""
    if not jobs:
        return "no finished jobs in the log"
    total = sum(j.minutes for j in jobs)
    by_rule: dict[str, list[Job]] = {}
    for j in jobs:
        by_rule.setdefault(j.rule, []).append(j)
    out = [f"{'rule':<24s} {'jobs':>5s} {'job-min':>8s} {'longest':>8s} {'share':>6s}"]
    for rule, js in sorted(by_rule.items(), key=lambda kv: -sum(j.minutes for j in kv[1])):
        minutes = sum(j.minutes for j in js)
        longest = max(j.minutes for j in js)
        out.append(f"{rule:<24s} {len(js):5d} {minutes:8.1f} {longest:8.1f} {minutes / total:6.1%}")
    out.append(f"{'all jobs':<24s} {len(jobs):5d} {total:8.1f}")
    out.append(f"\nthe {min(top, len(jobs))} longest jobs (min):")
    for j in sorted(jobs, key=lambda j: -j.minutes)[:top]:
        out.append(f"  {j.minutes:6.1f}  {j.rule} {j.wildcards}")
    wall = (max(j.finish for j in jobs) - min(j.start for j in jobs)).total_seconds() / 60.0
    out.append(f"\nwall time, first start to last finish: {wall:.1f} min; job time / wall time {total / wall:.2f}")
    return "\n".join(out)


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) != 1:
        print(__doc__.split("\n\n")[0], file=sys.stderr)
        return 2
    print(report(parse(Path(args[0]).read_text().splitlines())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
