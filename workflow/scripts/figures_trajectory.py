"""Adapter of rule figures_trajectory: Snakemake job -> perchpipe.stages.figures.trajectory_figure."""

from pathlib import Path

from perchpipe.stages.figures import trajectory_figure

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

trajectory_figure(
    snakemake.wildcards.fig,
    summary=snakemake.input.summary,
    cases=list(snakemake.input.cases),
    output=snakemake.output[0],
    log=snakemake.log[0],
)
Path(snakemake.log[0]).touch(exist_ok=True)  # the log exists even if nothing was logged
