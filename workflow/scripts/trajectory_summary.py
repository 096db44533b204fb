"""Adapter of rule trajectory_summary: Snakemake job -> perchpipe.stages.trajectory.summary.summary."""

from pathlib import Path

from perchpipe.stages.trajectory.summary import summary
from perchpipe.tools.io import configure_job_log

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

configure_job_log(snakemake.log[0])
summary(
    inputs=list(snakemake.input),
    cfg=snakemake.params.cfg,
    output=snakemake.output.summary,
    orderings_output=snakemake.output.orderings,
)
Path(snakemake.log[0]).touch(exist_ok=True)
