# Stage: linear longitudinal stability (Chapter 2, eq. (2.17); Figs 2.10 and 2.13).
#
# rule stability            results/stability/{eigenvalues,plants}.parquet: Eq. 17 plant and its
#                           labelled eigenvalues at every point of both trim artifacts
# rule figures_stability    results/figures/fig_2_10_eigenvalues_alpha.png (trim sweep over α) and
#                           fig_2_13_eigenvalues_maneuvers.png (along the morphing schedules)

STABILITY_OUTPUTS = ["results/stability/eigenvalues.parquet", "results/stability/plants.parquet"]
STABILITY_FIGURES = {
    "fig_2_10_eigenvalues_alpha": ["eigenvalues"],
    "fig_2_13_eigenvalues_maneuvers": ["eigenvalues", "plants"],
}
STABILITY_FIGURE_OUTPUTS = expand("results/figures/{fig}.png", fig=list(STABILITY_FIGURES))
CONFIG_USES["stability"] = [{"section": "stability", "keys": ("fd_step_deg", "fd_speed_step")}, {"section": "aircraft"}]
CONFIG_USES["figures_stability"] = [{"section": "stability", "keys": ("figure_flaperon_deg",)}]


rule stability:
    input:
        wingbody="results/aero/wingbody.parquet",
        tail="results/aero/tail.parquet",
        sweep="results/trim/sweep.parquet",
        maneuvers="results/trim/maneuvers.parquet",
        calibration=CALIBRATION_PARAMETERS,
    output:
        eigenvalues="results/stability/eigenvalues.parquet",
        plants="results/stability/plants.parquet",
    log:
        "results/logs/stability/stability.log",
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    params:
        cfg=rule_config("stability"),
        aircraft=aircraft_slice,
        code=code_hash("stability.py"),
    script:
        "../scripts/stability.py"


rule figures_stability:
    input:
        unpack(lambda wildcards: {k: f"results/stability/{k}.parquet" for k in STABILITY_FIGURES[wildcards.fig]}),
    output:
        report(
            "results/figures/{fig}.png",
            caption="../report/figures_stability.rst",
            category="Chapter 2: ARES-C aerodynamics, trim and stability",
            subcategory="Stability",
        ),
    log:
        "results/logs/figures/{fig}.log",
    wildcard_constraints:
        fig="|".join(STABILITY_FIGURES),
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    params:
        cfg=rule_config("figures_stability"),
        code=code_hash("figures_stability.py"),
    script:
        "../scripts/figures_stability.py"
