"""Adapter of rules trajectory_crosscheck and crosscheck_summary -> perchpipe.stages.crosscheck."""

from pathlib import Path

from perchpipe.stages.crosscheck import run_crosscheck, run_summary

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive

if snakemake.rule == "crosscheck_summary":
    run_summary(
        inputs=list(snakemake.input),
        cfg=snakemake.params.cfg["crosscheck"],
        output=snakemake.output[0],
        log=snakemake.log[0],
    )
else:
    run_crosscheck(
        case_artifact=snakemake.input.case,
        cfg=snakemake.params.cfg["crosscheck"],
        output=snakemake.output[0],
        timings=snakemake.output.timings,
        log=snakemake.log[0],
        aircraft=snakemake.params.aircraft,
        wingbody=getattr(snakemake.input, "wingbody", None),
        tail=getattr(snakemake.input, "tail", None),
        calibration=getattr(snakemake.input, "calibration", None),
    )
Path(snakemake.log[0]).touch(exist_ok=True)
