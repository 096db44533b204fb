"""Adapter of rules figures_trim and figures_simulate: Snakemake job -> perchpipe.stages.figures."""

from pathlib import Path

from perchpipe.stages.figures import render_trim_or_simulation_figure

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

render_trim_or_simulation_figure(
    name=snakemake.wildcards.fig, inputs=dict(snakemake.input), output=snakemake.output[0], log=snakemake.log[0]
)
Path(snakemake.log[0]).touch(exist_ok=True)  # the log exists even if nothing was logged
