"""Adapter of rule calibration: Snakemake job -> perchpipe.stages.calibration.run."""

from pathlib import Path

from perchpipe.stages.calibration import run

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

run(
    cfg=snakemake.params.cfg,
    aircraft=snakemake.params.aircraft,
    wingbody=snakemake.input.wingbody,
    tail=snakemake.input.tail,
    targets=snakemake.input.targets,
    outputs={"parameters": snakemake.output.parameters, "targets": snakemake.output.targets},
    log=snakemake.log[0],
    threads=snakemake.threads,
)
Path(snakemake.log[0]).touch(exist_ok=True)
