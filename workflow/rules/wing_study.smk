# Stage: wing study (Chapter 1, Table 1.1, Figs 1.3-1.9).
#
# rule wing_study          results/wing_study/{product}.parquet, one job per product
# rule figures_wing_study  results/figures/{fig}.png, one job per figure

# Config keys (of config["wing_study"]) each product depends on.
WING_BASE_KEYS = ("span_m", "aspect_ratio", "alpha_deg", "rho_kgpm3", "speed_mps", "m", "M")
WING_STUDY_KEYS = {
    "table_1_1": WING_BASE_KEYS + ("table_a",),
    "distributions": WING_BASE_KEYS + ("distribution_a",),
    "cp_shift": WING_BASE_KEYS + ("sweep_a", "twist_max_deg"),
    "sweep": WING_BASE_KEYS + ("sweep_a",),
    # outlines only: geometry, no aerodynamics
    "planforms": ("span_m", "aspect_ratio", "distribution_a"),
}
WING_STUDY_PRODUCTS = list(WING_STUDY_KEYS)
CONFIG_USES["wing_study"] = [{"section": "wing_study", "jobs": WING_STUDY_KEYS}]
CONFIG_USES["figures_wing_study"] = []

# Each figure and the wing-study products it is drawn from.
WING_FIGURES = {
    "fig_1_3_planforms_constant_span": ["planforms"],
    "fig_1_4_circulation": ["distributions"],
    "fig_1_5_downwash": ["distributions"],
    "fig_1_6_lift": ["distributions"],
    "fig_1_7_drag": ["distributions"],
    "fig_1_8_planforms_constant_arc": ["planforms"],
    "fig_1_9_cp_cg": ["cp_shift"],
    "fig_1_table_1_1": ["table_1_1"],
}

WING_STUDY_OUTPUTS = expand("results/wing_study/{product}.parquet", product=WING_STUDY_PRODUCTS)
WING_FIGURE_OUTPUTS = expand("results/figures/{fig}.png", fig=list(WING_FIGURES))


rule wing_study:
    output:
        "results/wing_study/{product}.parquet",
    log:
        "results/logs/wing_study/{product}.log",
    wildcard_constraints:
        product="|".join(WING_STUDY_PRODUCTS),
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    params:
        cfg=wing_study_cfg,
        code=code_hash("wing_study.py"),
    script:
        "../scripts/wing_study.py"


rule figures_wing_study:
    input:
        unpack(wing_figure_inputs),
    output:
        report(
            "results/figures/{fig}.png",
            caption="../report/figures_wing_study.rst",
            category="Chapter 1: gull-wing lifting-line study",
        ),
    log:
        "results/logs/figures/{fig}.log",
    wildcard_constraints:
        fig="|".join(WING_FIGURES),
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    params:
        code=code_hash("figures_wing_study.py"),
    script:
        "../scripts/figures_wing_study.py"
