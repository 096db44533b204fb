"""Adapter of rule simulate: Snakemake job -> perchpipe.stages.simulate.run."""

from pathlib import Path

from perchpipe.stages.simulate import run

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

run(
    cfg=snakemake.params.cfg,
    aircraft=snakemake.params.aircraft,
    wingbody=snakemake.input.wingbody,
    tail=snakemake.input.tail,
    calibration=snakemake.input.calibration,
    maneuvers=snakemake.input.maneuvers,
    output=snakemake.output[0],
    log=snakemake.log[0],
    case=snakemake.wildcards.case,
)
Path(snakemake.log[0]).touch(exist_ok=True)
