# Stage: airfoil polars (Chapter 2, section airfoil polars; Fig. 2.3).
#
# rule airfoil_polars  results/polars/{airfoil}.parquet, one job per key of config["airfoils"]
# rule figures_polars  results/figures/fig_2_3_section_lift.png (section lift and drag polars)

check_polar_config(config)  # fails before any job runs

AIRFOILS = list(config["airfoils"])
POLAR_OUTPUTS = expand("results/polars/{airfoil}.parquet", airfoil=AIRFOILS)
POLAR_FIGURES = ["fig_2_3_section_lift"]
POLAR_FIGURE_OUTPUTS = expand("results/figures/{fig}.png", fig=POLAR_FIGURES)
# polar_cfg: one airfoil entry per job; polar_grid for NeuralFoil airfoils only
CONFIG_USES["airfoil_polars"] = [{"section": "airfoils", "per_entry": True}, {"section": "polar_grid"}]
CONFIG_USES["figures_polars"] = []


rule airfoil_polars:
    input:
        polar_inputs,
    output:
        "results/polars/{airfoil}.parquet",
    log:
        "results/logs/airfoil_polars/{airfoil}.log",
    wildcard_constraints:
        airfoil="|".join(AIRFOILS),
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    params:
        cfg=polar_cfg,
        code=code_hash("airfoil_polars.py"),
        # a new NeuralFoil/AeroSandbox release can change the numbers: rerun on a version change
        tools=tool_versions("neuralfoil", "aerosandbox"),
    script:
        "../scripts/airfoil_polars.py"


rule figures_polars:
    input:
        **{airfoil: f"results/polars/{airfoil}.parquet" for airfoil in AIRFOILS},
    output:
        report(
            "results/figures/fig_2_3_section_lift.png",
            caption="../report/figures_polars.rst",
            category="Chapter 2: ARES-C aerodynamics, trim and stability",
            subcategory="Airfoil polars",
        ),
    log:
        "results/logs/figures/fig_2_3_section_lift.log",
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    params:
        code=code_hash("figures_polars.py"),
    script:
        "../scripts/figures_polars.py"
