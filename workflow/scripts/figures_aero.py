"""Adapter of rule figures_aero: Snakemake job -> perchpipe.stages.figures.render_aero_figure."""

from pathlib import Path

from perchpipe.stages.figures import render_aero_figure

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

render_aero_figure(
    name=snakemake.wildcards.fig,
    inputs=dict(snakemake.input),
    aircraft=snakemake.params.aircraft,
    output=snakemake.output[0],
    log=snakemake.log[0],
)
Path(snakemake.log[0]).touch(exist_ok=True)  # the log exists even if nothing was logged
