"""Adapter of rule figures_trajectory: Snakemake job -> perchpipe.stages.figures.trajectory_figure."""

from pathlib import Path

from perchpipe.stages.figures import trajectory_figure
from perchpipe.tools.io import configure_job_log

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

configure_job_log(snakemake.log[0])
trajectory_figure(
    snakemake.wildcards.fig,
    summary=snakemake.input.summary,
    cases=list(snakemake.input.cases),
    output=snakemake.output[0],
)
Path(snakemake.log[0]).touch(exist_ok=True)
