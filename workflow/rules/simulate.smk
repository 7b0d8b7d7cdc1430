# One racetrack simulation per grid point; one FHN cable run per D of the wave figure.


rule simulate:
    output:
        f"results/runs/{paramspace.wildcard_pattern}.nc",
    log:
        f"results/logs/simulate/{paramspace.wildcard_pattern}.log",
    benchmark:
        f"results/benchmarks/simulate/{paramspace.wildcard_pattern}.tsv"
    priority: estimated(lambda wc: run_config(config, wc.D, wc.Wo, wc.stiffness))
    group:
        "simulate"
    conda:
        "../envs/heartpump.yaml"
    threads: 1
    resources:
        runtime=lambda wc: request_minutes(
            run_config(config, wc.D, wc.Wo, wc.stiffness)
        ),
        est_core_s=estimated(lambda wc: run_config(config, wc.D, wc.Wo, wc.stiffness)),
        mem_mb=lambda wc: memory_mb(run_config(config, wc.D, wc.Wo, wc.stiffness)),
    params:
        solver=lambda wc: run_config(config, wc.D, wc.Wo, wc.stiffness),
    script:
        "../scripts/simulate.py"


rule simulate_variant:
    output:
        "results/runs/{variant}/D~{D}_Wo~{Wo}_stiffness~{stiffness}.nc",
    log:
        "results/logs/simulate/{variant}/D~{D}_Wo~{Wo}_stiffness~{stiffness}.log",
    benchmark:
        "results/benchmarks/simulate/{variant}/D~{D}_Wo~{Wo}_stiffness~{stiffness}.tsv"
    priority: estimated(lambda wc: run_config(config, wc.D, wc.Wo, wc.stiffness, variant=wc.variant))
    group:
        "simulate"
    conda:
        "../envs/heartpump.yaml"
    threads: 1
    resources:
        runtime=lambda wc: request_minutes(
            run_config(config, wc.D, wc.Wo, wc.stiffness, variant=wc.variant)
        ),
        est_core_s=estimated(
            lambda wc: run_config(
                config, wc.D, wc.Wo, wc.stiffness, variant=wc.variant
            )
        ),
        mem_mb=lambda wc: memory_mb(
            run_config(config, wc.D, wc.Wo, wc.stiffness, variant=wc.variant)
        ),
    params:
        solver=lambda wc: run_config(
            config, wc.D, wc.Wo, wc.stiffness, variant=wc.variant
        ),
    script:
        "../scripts/simulate.py"


rule fhn_cable:
    output:
        "results/fhn/D~{D}.nc",
    log:
        "results/logs/fhn/D~{D}.log",
    conda:
        "../envs/heartpump.yaml"
    threads: 1
    resources:
        runtime=10,
        mem_mb=1000,
    params:
        solver=lambda wc: {
            "scene": {"type": "fhn_cable", "D": float(wc.D)},
            "time": {"t_end": float(config["fhn_waves"]["beats"])},
            "output": {"every": 16},
        },
    script:
        "../scripts/simulate.py"
