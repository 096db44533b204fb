"""Adapter of rule figures_stability: Snakemake job -> perchpipe.stages.figures.render_stability_figure."""

from pathlib import Path

from perchpipe.stages.figures import render_stability_figure

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

render_stability_figure(
    name=snakemake.wildcards.fig,
    inputs=dict(snakemake.input),
    output=snakemake.output[0],
    flaperon_deg=snakemake.params.cfg["figure_flaperon_deg"],
    log=snakemake.log[0],
)
Path(snakemake.log[0]).touch(exist_ok=True)  # the log exists even if nothing was logged
