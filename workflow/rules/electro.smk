# Electrophysiology alone (no fluid): the pacemaker stimulus against its firing thresholds.


rule stimulus_table:
    output:
        "results/tables/stimulus.csv",
    log:
        "results/logs/stimulus.log",
    params:
        D=config["stimulus"]["D"],
        scene=config["base"].get("scene", {}),
    threads: 1
    resources:
        runtime=15,
        mem_mb=1000,
    conda:
        "../envs/heartpump.yaml"
    script:
        "../scripts/stimulus.py"
