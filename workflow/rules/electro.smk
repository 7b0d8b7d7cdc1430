# Electrophysiology alone (no fluid): the pacemaker stimulus against its firing thresholds.


rule stimulus_table:
    output:
        reported(
            "results/tables/stimulus.csv",
            "stimulus",
            "electro",
            "table: the stimulus against its firing thresholds (stimulus.csv)",
        ),
    log:
        "results/logs/stimulus.log",
    conda:
        "../envs/heartpump.yaml"
    threads: 1
    resources:
        runtime=15,
        mem_mb=1000,
    params:
        D=config["stimulus"]["D"],
        scene=config["base"].get("scene", {}),
    script:
        "../scripts/stimulus.py"
