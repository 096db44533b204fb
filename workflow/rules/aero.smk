# Stage: aerodynamic database of the ARES-C (Chapter 2, Table 2.1).
#
# rule aero_table_shard   results/aero/shards/{component}_{scatteritem}.parquet (scattergather)
# rule aero_table_gather  results/aero/{component}.parquet, component in {wingbody, tail}
# rule figures_aero       results/figures/fig_2_*.png: aircraft drawing, Figs 2.7 and 2.8

AERO_COMPONENTS = ["wingbody", "tail"]
AERO_OUTPUTS = expand("results/aero/{component}.parquet", component=AERO_COMPONENTS)
AERO_FIGURES = {
    "fig_2_2_aircraft": [],
    "fig_2_7_tail_loads": ["tail"],
    "fig_2_8_wingbody_loads": ["wingbody"],
}
AERO_FIGURE_OUTPUTS = expand("results/figures/{fig}.png", fig=list(AERO_FIGURES))
# aero_cfg and aero_geometry: each component's table its own grid (no shard count), the wing-body's the wing too
CONFIG_USES["aero_table_shard"] = [{"section": "aero"}, {"section": "aircraft", "keys": ("wing", "tail")}]
CONFIG_USES["aero_table_gather"] = CONFIG_USES["aero_table_shard"]
CONFIG_USES["figures_aero"] = [{"section": "aircraft"}]


rule aero_table_shard:
    input:
        unpack(aero_polar_inputs),
    output:
        "results/aero/shards/{component}_{scatteritem}.parquet",
    log:
        "results/logs/aero/{component}_{scatteritem}.log",
    wildcard_constraints:
        component="|".join(AERO_COMPONENTS),
        scatteritem=r"\d+-of-\d+",
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    params:
        cfg=aero_cfg,
        geometry=aero_geometry,
        code=code_hash("aero_table_shard.py"),
    script:
        "../scripts/aero_table_shard.py"


rule aero_table_gather:
    input:
        aero_shards,
    output:
        "results/aero/{component}.parquet",
    log:
        "results/logs/aero/{component}_gather.log",
    wildcard_constraints:
        component="|".join(AERO_COMPONENTS),
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    params:
        cfg=aero_cfg,
        geometry=aero_geometry,
        code=code_hash("aero_table_gather.py"),
    script:
        "../scripts/aero_table_gather.py"


rule figures_aero:
    input:
        unpack(aero_figure_inputs),
    output:
        report(
            "results/figures/{fig}.png",
            caption="../report/figures_aero.rst",
            category="Chapter 2: ARES-C aerodynamics, trim and stability",
            subcategory="Aerodynamic database",
        ),
    log:
        "results/logs/figures/{fig}.log",
    wildcard_constraints:
        fig="|".join(AERO_FIGURES),
    conda:
        "../envs/perchpipe.yaml"
    threads: 1
    params:
        aircraft=aircraft_slice,
        code=code_hash("figures_aero.py"),
    script:
        "../scripts/figures_aero.py"
