# Many run NetCDFs -> one table and one combined NetCDF.


rule reduce:
    input:
        runs=RUNS,
        variants=VARIANT_RUNS,
        convergence=CONV_OUT[:1] if VERIFICATION_FOR_REPORT else [],
        fine=lambda wc: existing(FINE_TABLE) if VERIFICATION_FOR_REPORT else [],
        code=STATS_CODE,
    output:
        csv=reported(
            "results/tables/mean_velocity.csv",
            "mean_velocity",
            "sweeps",
            "table: mean U* and its errors per run (mean_velocity.csv)",
            "Mean U*",
        ),
        nc=reported(
            "results/tables/combined.nc",
            "combined",
            "sweeps",
            "table: the same as a NetCDF cube (combined.nc)",
            "Mean U*",
        ),
    log:
        "results/logs/reduce.log",
    conda:
        "../envs/heartpump.yaml"
    threads: 1
    resources:
        runtime=15,
        mem_mb=4000,
    params:
        n_default=N_DEFAULT,
    script:
        "../scripts/reduce.py"
