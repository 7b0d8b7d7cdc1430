# The bifurcation map (`snakemake regime_map`): its own target, sharing run files with the sweeps.
REGIME = config["regime_map"]
REGIME_RUNS = sorted(
    {run_path(D, Wo, REGIME["stiffness"]) for D in REGIME["D"] for Wo in REGIME["Wo"]}
)
REGIME_OUT = [
    "results/tables/regime_map.csv",
    "results/tables/regime_transitions.csv",
    "results/tables/regime_electro.csv",
    "results/regime_map.md",
    *figure_files("regime_map_lines"),
    *figure_files("regime_map_grid"),
    *figure_files("regime_map_electro"),
]


rule regime_map:
    input:
        REGIME_OUT,


rule regime_map_table:
    input:
        runs=REGIME_RUNS,
        convergence=CONV_OUT[0],
        fine=lambda wc: existing(FINE_TABLE),
        code=STATS_CODE,
    output:  # the order of REGIME_OUT (workflow/scripts/regime_map.py writes them by position)
        reported(
            REGIME_OUT[0],
            "regime_map_table",
            "regime",
            "table: mean U* on the map's D grid (regime_map.csv)",
        ),
        reported(
            REGIME_OUT[1],
            "regime_transitions",
            "regime",
            "table: where the flow changes per Wo (regime_transitions.csv)",
        ),
        reported(
            REGIME_OUT[2],
            "regime_electro",
            "regime",
            "table: the FHN cable alone over D (regime_electro.csv)",
        ),
        REGIME_OUT[3],
        figure_report(
            "regime_map_lines",
            "regime_map_lines",
            "regime",
            "figure: mean U* against D",
        ),
        figure_report(
            "regime_map_grid", "regime_map_grid", "regime", "figure: D x Wo grid"
        ),
        figure_report(
            "regime_map_electro",
            "regime_map_electro",
            "regime",
            "figure: electrophysiology against D",
        ),
        section=reported(
            "results/sections/regime_map.html",
            "regime_section",
            "regime",
            "section: where the bifurcation is (results/regime_map.md)",
        ),
    log:
        "results/logs/regime_map.log",
    conda:
        "../envs/heartpump.yaml"
    threads: 1
    resources:
        runtime=30,
        mem_mb=4000,
    params:
        n_default=N_DEFAULT,
        electro_D=REGIME["electro_D"],
    script:
        "../scripts/regime_map.py"
