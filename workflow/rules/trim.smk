# Stage: trim (Chapter 2, eqs. (2.11)-(2.16), Figs 2.9, 2.11, 2.12).
#
# rule trim_sweep  results/trim/{sweep,maneuvers}.parquet

TRIM_OUTPUTS = ["results/trim/sweep.parquet", "results/trim/maneuvers.parquet"]
CONFIG_USES["trim_sweep"] = [{"section": "trim"}, {"section": "aircraft"}]


rule trim_sweep:
    input:
        wingbody="results/aero/wingbody.parquet",
        tail="results/aero/tail.parquet",
        calibration=CALIBRATION_PARAMETERS,
    output:
        sweep="results/trim/sweep.parquet",
        maneuvers="results/trim/maneuvers.parquet",
    log:
        "results/logs/trim/trim_sweep.log",
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    params:
        cfg=rule_config("trim_sweep"),
        aircraft=aircraft_slice,
        code=code_hash("trim_sweep.py"),
    script:
        "../scripts/trim_sweep.py"
