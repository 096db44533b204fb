"""Adapter of rules figures_trim and figures_simulate: Snakemake job -> perchpipe.report.plots renderers."""

from pathlib import Path

from perchpipe.report.plots import TRIM_FIGURES, render_simulation_figure, render_trim_figure

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

name = snakemake.wildcards.fig
render = render_trim_figure if name in TRIM_FIGURES else render_simulation_figure
render(name=name, inputs=dict(snakemake.input), output=snakemake.output[0])
Path(snakemake.log[0]).touch(exist_ok=True)
