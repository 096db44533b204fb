# Stage: trim figures and the 3-DOF maneuver simulation (Chapter 2, eqs. (2.1)-(2.10), Figs 2.14-2.16).
#
# rule figures_trim      results/figures/fig_2_{9,11,12}_*.png from results/trim/*.parquet
# rule simulate          results/simulation/{case}.parquet, one job per maneuver of trim.maneuvers:
#                        the trim sequence commanded open loop from t_start_s to t_end_s
# rule figures_simulate  results/figures/fig_2_{14,15,16}_*.png: trajectories, V and γ, α and δe

TRIM_FIGURES = {
    "fig_2_9_trim_sweep": ["sweep"],
    "fig_2_11_maneuver_schedules": ["maneuvers"],
    "fig_2_12_maneuver_trim": ["maneuvers"],
}
TRIM_FIGURE_OUTPUTS = expand("results/figures/{fig}.png", fig=list(TRIM_FIGURES))

SIMULATION_CASES = list(config["trim"]["maneuvers"])
SIMULATION_OUTPUTS = expand("results/simulation/{case}.parquet", case=SIMULATION_CASES)
SIMULATION_FIGURES = ["fig_2_14_position", "fig_2_15_velocity", "fig_2_16_alpha"]
SIMULATION_FIGURE_OUTPUTS = expand("results/figures/{fig}.png", fig=SIMULATION_FIGURES)
CONFIG_USES["figures_trim"] = []
CONFIG_USES["simulate"] = [{"section": "simulation"}, {"section": "aircraft"}]
CONFIG_USES["figures_simulate"] = []


rule figures_trim:
    input:
        unpack(lambda wildcards: {k: f"results/trim/{k}.parquet" for k in TRIM_FIGURES[wildcards.fig]}),
    output:
        report(
            "results/figures/{fig}.png",
            caption="../report/figures_simulate.rst",
            category="Chapter 2: ARES-C aerodynamics, trim and stability",
            subcategory="Trim and maneuvers",
        ),
    log:
        "results/logs/figures/{fig}.log",
    wildcard_constraints:
        fig="|".join(TRIM_FIGURES),
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    params:
        code=code_hash("figures_simulate.py"),
    script:
        "../scripts/figures_simulate.py"


rule simulate:
    input:
        wingbody="results/aero/wingbody.parquet",
        tail="results/aero/tail.parquet",
        maneuvers="results/trim/maneuvers.parquet",
        calibration=CALIBRATION_PARAMETERS,
    output:
        "results/simulation/{case}.parquet",
    log:
        "results/logs/simulation/{case}.log",
    wildcard_constraints:
        case="|".join(SIMULATION_CASES),
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    params:
        cfg=rule_config("simulate"),
        aircraft=aircraft_slice,
        code=code_hash("simulate.py"),
    script:
        "../scripts/simulate.py"


rule figures_simulate:
    input:
        **{case: f"results/simulation/{case}.parquet" for case in SIMULATION_CASES},
    output:
        report(
            "results/figures/{fig}.png",
            caption="../report/figures_simulate.rst",
            category="Chapter 2: ARES-C aerodynamics, trim and stability",
            subcategory="Trim and maneuvers",
        ),
    log:
        "results/logs/figures/{fig}.log",
    wildcard_constraints:
        fig="|".join(SIMULATION_FIGURES),
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    params:
        code=code_hash("figures_simulate.py"),
    script:
        "../scripts/figures_simulate.py"
