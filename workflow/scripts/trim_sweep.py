"""Adapter of rule trim_sweep: Snakemake job -> perchpipe.stages.trim.run."""

from pathlib import Path

from perchpipe.stages.trim import run

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

run(
    cfg=snakemake.params.cfg,
    aircraft=snakemake.params.aircraft,
    wingbody=snakemake.input.wingbody,
    tail=snakemake.input.tail,
    calibration=snakemake.input.calibration,
    outputs={"sweep": snakemake.output.sweep, "maneuvers": snakemake.output.maneuvers},
    log=snakemake.log[0],
)
Path(snakemake.log[0]).touch(exist_ok=True)
