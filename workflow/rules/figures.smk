# Every figure of the paper's Results (PNG + PDF), the geometry figure and the generated report.


rule fig_fhn_waves:
    input:
        expand("results/fhn/D~{D}.nc", D=[fmt(D) for D in config["fhn_waves"]["D"]]),
    output:
        figure_report(
            "fhn_waves", "fhn_waves", "electro", "figure: FHN travelling waves per D"
        ),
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
        figure_report(
            "geometry", "geometry", "pictures", "figure: geometry", "Pictures"
        ),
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
        figure_report(
            "ustar_time_D~{D}",
            "ustar_time",
            "sweeps",
            "figure: U*(t) at D = {D}",
            "U*(t) per D",
        ),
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
        figure_report(
            "ustar_diff_Wo~{Wo}",
            "ustar_diff",
            "sweeps",
            "figure: U*(t) at Wo = {Wo}",
            "U*(t) per Wo",
        ),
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
        figure_report(
            "mean_ustar_vs_{axis}",
            "mean_ustar",
            "sweeps",
            "figure: mean U* against {axis}",
            "Mean U*",
        ),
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
        schematic=figure_report(
            "pump_schematic",
            "pump_schematic",
            "pictures",
            "figure: pump schematic",
            "Pictures",
        ),
        flow=figure_report(
            "pump_flow", "pump_flow", "pictures", "figure: pump flow", "Pictures"
        ),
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
        MOVIES,


rule movie:
    input:
        "results/runs/{run}.nc",
    output:
        reported(
            "results/movies/{run}.{ext}", "movie", "pictures", "movie: {run}", "Movies"
        ),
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
        md="results/report.md",
        page=reported(
            "results/sections/report.html",
            "report_page",
            "verdicts",
            "report: every section of results/report.md",
        ),
        claims=reported(
            "results/sections/claims.html",
            "claims",
            "verdicts",
            "claims: the paper's claims, decided from the data",
        ),
        front="results/sections/claims_front.html",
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
