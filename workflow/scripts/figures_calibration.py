"""Adapter of rule figures_calibration: Snakemake job -> perchpipe.stages.figures.render_calibration_figure."""

from pathlib import Path

from perchpipe.stages.figures import render_calibration_figure

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

render_calibration_figure(targets=snakemake.input.targets, output=snakemake.output[0], log=snakemake.log[0])
Path(snakemake.log[0]).touch(exist_ok=True)  # the log exists even if nothing was logged
