"""Adapter of rule figures_calibration: Snakemake job -> perchpipe.stages.calibration.render_figure."""

from pathlib import Path

from perchpipe.stages.calibration import render_figure

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

render_figure(targets=snakemake.input.targets, output=snakemake.output[0], log=snakemake.log[0])
Path(snakemake.log[0]).touch(exist_ok=True)  # the log exists even if nothing was logged
