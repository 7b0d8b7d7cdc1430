# The resolved tier (`snakemake resolved`, opt-in): the claims' points at Wo <= 3 on a grid ladder, each run to
# the study's own periodic-state rule (at K sub-grid offsets per level: resolved.offsets), a least-squares
# uncertainty per point (analysis/tier/estimate.py), the claims
# decided from them beside the default tier. The rung at the default N in the study's box is the default
# study's own run (analysis/study/tier_runs.py: one simulation, one file).
from analysis.study import tier_runs as tier
from analysis.study.probe import PROBE_FILE

RES = config["resolved"]
RES_LEVELS = tier.levels(RES)
# every tier run: each point at each grid size and each of its sub-grid offsets (resolved.offsets)
RES_RUNS = {tier.path(config, p, n, i): list(p) for p, n, i in tier.runs(RES)}
RES_REPLICATES = {
    tier.replicate_path(p, n): list(p) for p, n in tier.replicates(RES).items()
}
# study points at the default N in the square box: the fitted box is checked against them at equal N
RES_SQUARE = {
    tier.square_path(config, D, Wo): [D, Wo] for D, Wo in tier.square_points(config)
}
RES_OUT = [
    PROBE_FILE,
    "results/tables/resolved.csv",
    "results/tables/resolved_runs.csv",
    "results/resolved.md",
    *figure_files("mean_ustar_vs_wo_resolved"),
]


rule resolved:
    input:
        RES_OUT,


# the machine's speed against the cost model (analysis/study/probe.py), first of all jobs: a tier's measured cost
# is quoted with the speed of the machine it ran on
rule machine_probe:
    output:
        PROBE_FILE,
    log:
        "results/logs/resolved/machine_probe.log",
    priority: 1000000000
    conda:
        "../envs/heartpump.yaml"
    threads: 1
    resources:
        runtime=5,
    script:
        "../scripts/probe.py"


rule resolved_run:
    output:
        "results/resolved/runs/{variant}/D~{D}_Wo~{Wo}_stiffness~{stiffness}_n~{n}.nc",
    log:
        "results/logs/resolved/{variant}/D~{D}_Wo~{Wo}_stiffness~{stiffness}_n~{n}.log",
    benchmark:
        "results/benchmarks/resolved/{variant}/D~{D}_Wo~{Wo}_stiffness~{stiffness}_n~{n}.tsv"
    wildcard_constraints:
        n=r"\d+",
    priority: estimated(tier_run_config)
    conda:
        "../envs/heartpump.yaml"
    threads: RES["threads"]
    resources:
        runtime=lambda wc: request_minutes(tier_run_config(wc)),
        est_core_s=estimated(tier_run_config),
        mem_mb=lambda wc: memory_mb(tier_run_config(wc)),
    params:
        solver=tier_run_config,
    script:
        "../scripts/simulate.py"


rule resolved_offset_run:
    output:
        "results/resolved/runs/{variant}/D~{D}_Wo~{Wo}_stiffness~{stiffness}_n~{n}_offset~{offset}.nc",
    log:
        "results/logs/resolved/{variant}/D~{D}_Wo~{Wo}_stiffness~{stiffness}_n~{n}_offset~{offset}.log",
    benchmark:
        "results/benchmarks/resolved/{variant}/D~{D}_Wo~{Wo}_stiffness~{stiffness}_n~{n}_offset~{offset}.tsv"
    wildcard_constraints:
        n=r"\d+",
        offset=r"[1-9]\d*",
    priority: estimated(tier_offset_config)
    conda:
        "../envs/heartpump.yaml"
    threads: RES["threads"]
    resources:
        runtime=lambda wc: request_minutes(tier_offset_config(wc)),
        est_core_s=estimated(tier_offset_config),
        mem_mb=lambda wc: memory_mb(tier_offset_config(wc)),
    params:
        solver=tier_offset_config,
    script:
        "../scripts/simulate.py"


rule resolved_replicate_run:
    output:
        "results/resolved/replicate/{variant}/D~{D}_Wo~{Wo}_stiffness~{stiffness}_n~{n}.nc",
    log:
        "results/logs/resolved/replicate/{variant}/D~{D}_Wo~{Wo}_stiffness~{stiffness}_n~{n}.log",
    benchmark:
        "results/benchmarks/resolved/replicate/{variant}/D~{D}_Wo~{Wo}_stiffness~{stiffness}_n~{n}.tsv"
    wildcard_constraints:
        n=r"\d+",
    priority: estimated(tier_replicate_config)
    conda:
        "../envs/heartpump.yaml"
    threads: RES["threads"]
    resources:
        runtime=lambda wc: request_minutes(tier_replicate_config(wc)),
        est_core_s=estimated(tier_replicate_config),
        mem_mb=lambda wc: memory_mb(tier_replicate_config(wc)),
    params:
        solver=tier_replicate_config,
    script:
        "../scripts/simulate.py"


rule resolved_square_run:
    output:
        "results/resolved/square/D~{D}_Wo~{Wo}_n~{n}.nc",
    log:
        "results/logs/resolved/square/D~{D}_Wo~{Wo}_n~{n}.log",
    benchmark:
        "results/benchmarks/resolved/square/D~{D}_Wo~{Wo}_n~{n}.tsv"
    wildcard_constraints:
        n=r"\d+",
    priority: estimated(tier_square_config)
    conda:
        "../envs/heartpump.yaml"
    threads: RES["threads"]
    resources:
        runtime=lambda wc: request_minutes(tier_square_config(wc)),
        est_core_s=estimated(tier_square_config),
        mem_mb=lambda wc: memory_mb(tier_square_config(wc)),
    params:
        solver=tier_square_config,
    script:
        "../scripts/simulate.py"


rule resolved_table:
    input:
        runs=list(RES_RUNS),
        replicates=list(RES_REPLICATES),
        square=list(RES_SQUARE),
        fitted=[run_path(D, Wo, 1.0) for D, Wo in RES_SQUARE.values()],
        default="results/tables/mean_velocity.csv",
        convergence="results/tables/convergence.csv",
        code=STATS_CODE
        + [
            os.path.join(workflow.basedir, "analysis", f)
            for f in (
                "tier/estimate.py",
                "tier/offsets.py",
                "tier/paired.py",
                "verdicts/tier_report.py",
                "verdicts/tiers.py",
                "verdicts/claims.py",
                "verdicts/outcomes.py",
                "verification/uncertainty.py",
                "study/tier_runs.py",
            )
        ],
    output:
        table=reported(
            "results/tables/resolved.csv",
            "resolved_table",
            "resolved",
            "table: resolved value and error per point (resolved.csv)",
        ),
        runs=reported(
            "results/tables/resolved_runs.csv",
            "resolved_runs",
            "resolved",
            "table: every tier run's mean (resolved_runs.csv)",
        ),
        section="results/resolved.md",
        figure=figure_report(
            "mean_ustar_vs_wo_resolved",
            "mean_ustar_vs_wo_resolved",
            "resolved",
            "figure: mean U* against Wo at both tiers",
        ),
        html=reported(
            "results/sections/resolved.html",
            "resolved_section",
            "resolved",
            "section: the resolved tier (results/resolved.md)",
        ),
    log:
        "results/logs/resolved/table.log",
    conda:
        "../envs/heartpump.yaml"
    threads: 1
    resources:
        runtime=15,
        mem_mb=4000,
    params:
        config=RES,
        points=RES_RUNS,
        replicate_points=RES_REPLICATES,
    script:
        "../scripts/resolved.py"
