"""Adapter of rule stall_figures: Snakemake job -> perchpipe.stages.stall_figures.run."""

from pathlib import Path

from perchpipe.stages.stall_figures import run

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

run(
    cfg=snakemake.params.cfg,
    aircraft=snakemake.params.aircraft,
    wingbody=snakemake.input.wingbody,
    tail=snakemake.input.tail,
    calibration=snakemake.input.get("calibration"),  # the calibrated aircraft, when the rule has that input
    outputs=dict(snakemake.output),
    log=snakemake.log[0],
)
Path(snakemake.log[0]).touch(exist_ok=True)  # the log exists even if nothing was logged
