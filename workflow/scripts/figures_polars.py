"""Adapter of rule figures_polars: Snakemake job -> perchpipe.stages.figures.render_polar_figure."""

from pathlib import Path

from perchpipe.stages.figures import render_polar_figure

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

render_polar_figure(inputs=dict(snakemake.input), output=snakemake.output[0], log=snakemake.log[0])
Path(snakemake.log[0]).touch(exist_ok=True)  # the log exists even if nothing was logged
