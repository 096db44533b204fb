# Stage: the separated-flow model of the perching study (Chapter 3, eqs (3.10)-(3.15); Figs 3.5-3.7).
#
# rule stall_figures  results/figures/fig_3_5_mixing.png (p0 of (3.14)), fig_3_6_static_stall.png
#                     (static C_L and C_M through stall), fig_3_7_hysteresis.png (the Goman-Khrabrov
#                     loop of a pitch oscillation) and results/stall/curves.parquet (every curve
#                     drawn), from the aero database, the aircraft and trajectories.stall

import perchpipe.report.figures.names

STALL_FIGURES = perchpipe.report.figures.names.STALL_FIGURES
STALL_FIGURE_OUTPUTS = expand("results/figures/{fig}.png", fig=STALL_FIGURES)
STALL_OUTPUTS = ["results/stall/curves.parquet", *STALL_FIGURE_OUTPUTS]
CONFIG_USES["stall_figures"] = [{"section": "trajectories", "keys": ("stall",)}, {"section": "aircraft"}]


rule stall_figures:
    input:
        wingbody="results/aero/wingbody.parquet",
        tail="results/aero/tail.parquet",
        calibration=CALIBRATION_PARAMETERS,
    output:
        **{
            fig: report(
                f"results/figures/{fig}.png",
                caption=f"../report/figures_stall_{fig}.rst",
                category="Chapter 3: perching trajectories",
                subcategory="Separated flow and dynamic stall",
            )
            for fig in STALL_FIGURES
        },
        curves="results/stall/curves.parquet",
    log:
        "results/logs/stall/stall_figures.log",
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    params:
        cfg=rule_config("stall_figures"),
        aircraft=aircraft_slice,
        code=code_hash("figures_stall.py"),
    script:
        "../scripts/figures_stall.py"
