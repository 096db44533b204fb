"""Adapter of rules trajectory and trajectory_round1: Snakemake job -> perchpipe.stages.trajectory.run.run_case."""

from pathlib import Path

from perchpipe.stages.trajectory.run import run_case

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

run_case(
    case=snakemake.params.case,
    cfg=snakemake.params.cfg,
    aircraft=snakemake.params.aircraft,
    wingbody=snakemake.input.wingbody,
    tail=snakemake.input.tail,
    calibration=snakemake.input.calibration,
    trim_sweep=snakemake.input.trim_sweep,
    output=snakemake.output[0],
    log=snakemake.log[0],
    warm_starts=list(getattr(snakemake.input, "warm_starts", [])),
    previous=getattr(snakemake.input, "previous", None),
    timings=snakemake.output.timings,
)
Path(snakemake.log[0]).touch(exist_ok=True)
