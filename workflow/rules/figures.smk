# Every figure of the paper's Results (PNG + PDF), the geometry figure and the generated report.


rule fig_fhn_waves:
    input:
        expand("results/fhn/D~{D}.nc", D=[fmt(D) for D in config["fhn_waves"]["D"]]),
    output:
        figure_files("fhn_waves"),
    log:
        "results/logs/figures/fhn_waves.log",
    conda:
        "../envs/heartpump.yaml"
    threads: 1
    resources:
        runtime=15,
        mem_mb=4000,
    params:
        figure="fhn_waves",
    script:
        "../scripts/figure.py"


rule fig_geometry:
    output:
        figure_files("geometry"),
    log:
        "results/logs/figures/geometry.log",
    conda:
        "../envs/heartpump.yaml"
    threads: 1
    resources:
        runtime=15,
        mem_mb=4000,
    params:
        figure="geometry",
        solver=run_config(config, 100.0, 1.0, 1.0),
    script:
        "../scripts/figure.py"


rule fig_ustar_time:
    input:
        lambda wc: [run_path(wc.D, Wo, 1.0) for Wo in FIG["ustar_time_Wo"]],
    output:
        figure_files("ustar_time_D~{D}"),
    log:
        "results/logs/figures/ustar_time_D~{D}.log",
    conda:
        "../envs/heartpump.yaml"
    threads: 1
    resources:
        runtime=15,
        mem_mb=4000,
    params:
        figure="ustar_time",
        beats=FIG["beats_shown"],
        inset_beat=FIG["inset_beat"],
    script:
        "../scripts/figure.py"


rule fig_ustar_diff:
    input:
        lambda wc: [run_path(D, wc.Wo, 1.0) for D in FIG["ustar_diff_D"]],
    output:
        figure_files("ustar_diff_Wo~{Wo}"),
    log:
        "results/logs/figures/ustar_diff_Wo~{Wo}.log",
    conda:
        "../envs/heartpump.yaml"
    threads: 1
    resources:
        runtime=15,
        mem_mb=4000,
    params:
        figure="ustar_diff",
        beats=FIG["beats_shown"],
        inset_beat=FIG["inset_beat"],
    script:
        "../scripts/figure.py"


rule fig_mean_ustar:
    input:
        table="results/tables/mean_velocity.csv",
    output:
        figure_files("mean_ustar_vs_{axis}"),
    log:
        "results/logs/figures/mean_ustar_vs_{axis}.log",
    wildcard_constraints:
        axis="stiffness|wo",
    conda:
        "../envs/heartpump.yaml"
    threads: 1
    resources:
        runtime=15,
        mem_mb=4000,
    params:
        figure="mean_ustar",
        stiffness_Wo=FIG["stiffness_Wo"],
    script:
        "../scripts/figure.py"


rule fig_pump:
    input:
        PICTURE_RUNS,
    output:
        schematic=figure_files("pump_schematic"),
        flow=figure_files("pump_flow"),
    log:
        "results/logs/figures/pump.log",
    conda:
        "../envs/heartpump.yaml"
    threads: 1
    resources:
        runtime=15,
        mem_mb=4000,
    params:
        figure="pump",
    script:
        "../scripts/figure.py"


rule movies:
    input:
        expand(
            "results/movies/{run}.{ext}",
            run=[os.path.basename(p)[:-3] for p in PICTURE_RUNS],
            ext=config["pictures"]["movie_format"],
        ),


rule movie:
    input:
        "results/runs/{run}.nc",
    output:
        "results/movies/{run}.{ext}",
    log:
        "results/logs/movies/{run}.{ext}.log",
    wildcard_constraints:
        ext="gif|mp4",
        run=r"D~[^/]+",
    conda:
        "../envs/heartpump.yaml"
    threads: 1
    resources:
        runtime=30,
        mem_mb=4000,
    shell:
        "python -m solver movie {input} --out {output} > {log} 2>&1"


rule report:
    input:
        table="results/tables/mean_velocity.csv",
        stimulus="results/tables/stimulus.csv",
        figures=FIGURES,
        regime_map=lambda wc: existing("results/regime_map.md"),
        resolved=lambda wc: existing("results/resolved.md"),
        fine=lambda wc: existing(FINE_TABLE) if VERIFICATION_FOR_REPORT else [],
        verification=VERIFICATION_FOR_REPORT,
    output:
        "results/report.md",
    log:
        "results/logs/report.log",
    conda:
        "../envs/heartpump.yaml"
    threads: 1
    resources:
        runtime=15,
        mem_mb=4000,
    params:
        figures=FIGURE_NAMES,
        config=config,
    script:
        "../scripts/report.py"
