# Many run NetCDFs -> one table and one combined NetCDF.


rule reduce:
    input:
        RUNS,
    output:
        csv="results/tables/mean_velocity.csv",
        nc="results/tables/combined.nc",
    log:
        "results/logs/reduce.log",
    threads: 1
    resources:
        runtime=15,
        mem_mb=4000,
    conda:
        "../envs/heartpump.yaml"
    script:
        "../scripts/reduce.py"
