"""Adapter of rule stability: Snakemake job -> perchpipe.stages.stability.run."""

from pathlib import Path

from perchpipe.stages.stability import run

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

run(
    cfg=snakemake.params.cfg,
    aircraft=snakemake.params.aircraft,
    wingbody=snakemake.input.wingbody,
    tail=snakemake.input.tail,
    calibration=snakemake.input.calibration,
    sweep=snakemake.input.sweep,
    maneuvers=snakemake.input.maneuvers,
    outputs={"eigenvalues": snakemake.output.eigenvalues, "plants": snakemake.output.plants},
    log=snakemake.log[0],
)
Path(snakemake.log[0]).touch(exist_ok=True)
