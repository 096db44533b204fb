"""bench/study_log.py: per-rule job time from a Snakemake log, against durations read off by hand."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: two overlapping jobs (a 90 s search batch, a 30 s simulation inside it), as Snakemake 9 prints them
LOG = """\
Select jobs to execute...
Execute 2 jobs...

[Tue Dec 22 10:35:11 2026]
localrule trajectory_search:
    input: results/aero/wingbody.parquet
    output: results/trajectories/search/point_mass_T0p5_a60_vf0p1/batch0.parquet
    jobid: 66
    reason: Missing output files
    wildcards: case=point_mass_T0p5_a60_vf0p1, batch=0
    threads: 1

[Tue Dec 22 10:35:21 2026]
rule simulate:
    jobid: 39
    wildcards: case=perch_initiation
[Tue Dec 22 10:35:51 2026]
Finished jobid: 39 (Rule: simulate)
1 of 3 steps (33%) done
[Tue Dec 22 10:36:41 2026]
Finished jobid: 66 (Rule: trajectory_search)
2 of 3 steps (67%) done
[Tue Dec 22 10:36:42 2026]
localrule all:
    jobid: 0
"""


def _module():
    spec = importlib.util.spec_from_file_location("bench_study_log", ROOT / "bench" / "study_log.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def test_jobs_are_paired_by_jobid_with_their_wildcards_and_durations():
    m = _module()
    jobs = m.parse(LOG.splitlines())
    assert [(j.rule, j.jobid) for j in jobs] == [("simulate", 39), ("trajectory_search", 66)]
    assert [j.minutes for j in jobs] == pytest.approx([0.5, 1.5])
    assert jobs[1].wildcards == "case=point_mass_T0p5_a60_vf0p1, batch=0"
    text = m.report(jobs)
    # 2.0 job-minutes over a 1.5-minute wall (10:35:11 to 10:36:41): the simulation ran alongside
    assert "wall time, first start to last finish: 1.5 min; job time / wall time 1.33" in text
    assert text.splitlines()[1].split() == ["trajectory_search", "1", "1.5", "1.5", "75.0%"]
    # the unfinished job (all) is not counted
    assert "all " not in text.split("all jobs")[0]
