# Stage: calibration of the stand-in aircraft to the published Chapter 2 behaviour (issue 18).
#
# rule calibration           results/calibration/{parameters,targets}.parquet: the fitted values of
#                            config calibration.parameters (bounded least squares on the number
#                            targets of the target table) and every target published /
#                            uncalibrated / calibrated; with calibration.enabled false, fitted =
#                            initial. Trim, stability, simulate and trajectory build their aircraft
#                            from it (perchpipe.stages.calibration.calibrated_aircraft).
# rule figures_calibration   results/figures/calibration.png

import perchpipe.calibration.keys

CALIBRATION_OUTPUTS = ["results/calibration/parameters.parquet", "results/calibration/targets.parquet"]
CALIBRATION_PARAMETERS = "results/calibration/parameters.parquet"
CALIBRATION_TARGETS = "resources/dissertation/calibration_targets.csv"
CALIBRATION_FIGURE_OUTPUTS = ["results/figures/calibration.png"]
# the fit trims, linearises and flies as the trim, stability and simulate stages do
CONFIG_USES["calibration"] = [
    {"section": "calibration"},
    {"section": "trim"},
    {"section": "stability", "keys": ("fd_step_deg", "fd_speed_step")},
    {"section": "simulation"},
    {"section": "aircraft"},
]
CONFIG_USES["figures_calibration"] = []


# Only keys the aero database does not depend on may be fitted, lower < upper: fails before any job runs.
perchpipe.calibration.keys.check_parameters(config["calibration"]["parameters"], AIRCRAFT)
# params.cfg of rule calibration: its section, the trim and simulation sections, the stability steps
CALIBRATION_CFG = perchpipe.tools.canonical.canonical(
    {
        "calibration": config["calibration"],
        "trim": config["trim"],
        "stability": {k: config["stability"][k] for k in ("fd_step_deg", "fd_speed_step")},
        "simulation": config["simulation"],
    }
)


rule calibration:
    input:
        wingbody="results/aero/wingbody.parquet",
        tail="results/aero/tail.parquet",
        targets=CALIBRATION_TARGETS,
    output:
        parameters=CALIBRATION_PARAMETERS,
        targets="results/calibration/targets.parquet",
    log:
        "results/logs/calibration/calibration.log",
    conda:
        "../envs/perchpipe.yaml"
    threads: 2  # the multi-start's local fits run in parallel; every later job waits for this one
    params:
        cfg=CALIBRATION_CFG,
        aircraft=aircraft_slice,
        code=code_hash("calibration.py"),
    script:
        "../scripts/calibration.py"


rule figures_calibration:
    input:
        targets="results/calibration/targets.parquet",
    output:
        report(
            "results/figures/calibration.png",
            caption="../report/figures_calibration.rst",
            category="Chapter 2: ARES-C aerodynamics, trim and stability",
            subcategory="Calibration",
        ),
    log:
        "results/logs/figures/calibration.log",
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    params:
        code=code_hash("figures_calibration.py"),
    script:
        "../scripts/figures_calibration.py"
