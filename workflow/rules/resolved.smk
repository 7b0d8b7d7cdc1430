# The resolved tier (`snakemake resolved`, opt-in): the claims' points at Wo <= 3 on a grid ladder, a resolved
# value per point from its own levels (analysis/resolved.py), the claims decided from them beside the default tier.
from analysis.study import resolved_levels, resolved_replicates

RES = config["resolved"]
RES_LEVELS = resolved_levels(RES)
RES_RUNS = [f"results/resolved/runs/D~{fmt(D)}_Wo~{fmt(Wo)}_n~{n}.nc" for (D, Wo), ns in RES_LEVELS.items()
            for n in ns]
# second realisations (perturbed initial wall) of the `fine` points at their finest level
RES_REPLICATES = [f"results/resolved/replicate/D~{fmt(D)}_Wo~{fmt(Wo)}_n~{n}.nc"
                  for (D, Wo), n in resolved_replicates(RES).items()]
# the same points, N and beats in the square box: the fitted box is checked against them
RES_SQUARE = [f"results/resolved/square/D~{fmt(p['D'])}_Wo~{fmt(p['Wo'])}_n~{n}.nc" for p in RES["square_check"]
              for n in RES["n"]]
RES_OUT = ["results/tables/resolved.csv", "results/resolved.md", *figure_files("mean_ustar_vs_wo_resolved")]


rule resolved:
    input:
        RES_OUT,


rule resolved_run:
    output:
        "results/resolved/runs/D~{D}_Wo~{Wo}_n~{n}.nc",
    log:
        "results/logs/resolved/D~{D}_Wo~{Wo}_n~{n}.log",
    benchmark:
        "results/benchmarks/resolved/D~{D}_Wo~{Wo}_n~{n}.tsv"
    wildcard_constraints:
        n=r"\d+",
    params:
        solver=res_config,
    threads: RES["threads"]
    resources:
        runtime=lambda wc: request_minutes(res_config(wc)),
        est_core_s=lambda wc: estimate_seconds(res_config(wc)),
        mem_mb=lambda wc: memory_mb(res_config(wc)),
    conda:
        "../envs/heartpump.yaml"
    script:
        "../scripts/simulate.py"


rule resolved_replicate_run:
    output:
        "results/resolved/replicate/D~{D}_Wo~{Wo}_n~{n}.nc",
    log:
        "results/logs/resolved/replicate_D~{D}_Wo~{Wo}_n~{n}.log",
    benchmark:
        "results/benchmarks/resolved/replicate_D~{D}_Wo~{Wo}_n~{n}.tsv"
    wildcard_constraints:
        n=r"\d+",
    params:
        solver=res_replicate_config,
    threads: RES["threads"]
    resources:
        runtime=lambda wc: request_minutes(res_replicate_config(wc)),
        est_core_s=lambda wc: estimate_seconds(res_replicate_config(wc)),
        mem_mb=lambda wc: memory_mb(res_replicate_config(wc)),
    conda:
        "../envs/heartpump.yaml"
    script:
        "../scripts/simulate.py"


rule resolved_square_run:
    output:
        "results/resolved/square/D~{D}_Wo~{Wo}_n~{n}.nc",
    log:
        "results/logs/resolved/square_D~{D}_Wo~{Wo}_n~{n}.log",
    benchmark:
        "results/benchmarks/resolved/square_D~{D}_Wo~{Wo}_n~{n}.tsv"
    wildcard_constraints:
        n=r"\d+",
    params:
        solver=res_square_config,
    threads: RES["threads"]
    resources:
        runtime=lambda wc: request_minutes(res_square_config(wc)),
        est_core_s=lambda wc: estimate_seconds(res_square_config(wc)),
        mem_mb=lambda wc: memory_mb(res_square_config(wc)),
    conda:
        "../envs/heartpump.yaml"
    script:
        "../scripts/simulate.py"


rule resolved_table:
    input:
        runs=RES_RUNS,
        replicates=RES_REPLICATES,
        default="results/tables/mean_velocity.csv",
        convergence="results/tables/convergence.csv",
        square=RES_SQUARE,
        code=STATS_CODE + [os.path.join(workflow.basedir, "analysis", f) for f in ("resolved.py", "resolved_report.py", "claims.py", "gci.py")],
    output:
        table="results/tables/resolved.csv",
        section="results/resolved.md",
        figure=figure_files("mean_ustar_vs_wo_resolved"),
    log:
        "results/logs/resolved/table.log",
    params:
        config=RES,
    threads: 1
    resources:
        runtime=15,
        mem_mb=4000,
    conda:
        "../envs/heartpump.yaml"
    script:
        "../scripts/resolved.py"
