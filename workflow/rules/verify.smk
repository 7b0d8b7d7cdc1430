# Verification targets: `snakemake convergence` (error against run time) and `snakemake stability`.
CONV = config["convergence"]
STAB = config["stability"]
N_DEFAULT = default_n(config)
CONV_CASE_LIST = CONV["cases"]
CONV_CASES = {
    (fmt(c["D"]), fmt(c["Wo"])): convergence_case(config, c, N_DEFAULT)
    for c in CONV_CASE_LIST
}
if len(CONV_CASES) < len(CONV_CASE_LIST):
    raise ValueError(
        "convergence.cases: two cases with the same (D, Wo); merge them into one"
    )
CONV_RUNS = [
    f"results/convergence/runs/D~{D}_Wo~{Wo}_n~{n}_dts~{s}.nc"
    for (D, Wo), c in CONV_CASES.items()
    for n, s in c["levels"]
]
STAB_CASES = expand(
    "results/stability/cases/stiffness~{s}_Wo~{Wo}_D~{D}.json",
    s=[fmt(x) for x in STAB["stiffness"]],
    Wo=[fmt(x) for x in STAB["Wo"]],
    D=[fmt(x) for x in STAB["D"]],
)
STAB_BISECT = sorted(
    set(
        expand(
            "results/stability/bisect/stiffness~{s}_Wo~{Wo}_spacing~{sp}.json",
            s=[fmt(x) for x in STAB["stiffness"]],
            Wo=[fmt(x) for x in STAB["Wo"]],
            sp=fmt(0.5),
        )
        + expand(
            "results/stability/bisect/stiffness~{s}_Wo~{Wo}_spacing~{sp}.json",
            s=fmt(1.0),
            Wo=[fmt(x) for x in STAB["Wo"]],
            sp=[fmt(x) for x in STAB["spacing"]],
        )
    )
)
MEMBRANE = STAB["membrane"]
STAB_MEMBRANE = expand(
    "results/stability/membrane/n~{n}_layout~{layout}.json",
    n=MEMBRANE["n"],
    layout=MEMBRANE["layout"],
)


CONV_OUT = [
    "results/tables/convergence.csv",
    "results/tables/convergence_fhn.csv",
    *figure_files("work_precision"),
    *figure_files("work_precision_fhn"),
]
STAB_OUT = [
    "results/tables/stability.csv",
    "results/tables/stability_bisection.csv",
    "results/tables/stability_membrane.csv",
    *figure_files("stability"),
]
# the report includes the verification sections when report.verification is true (the default)
VERIFICATION_FOR_REPORT = (
    CONV_OUT + STAB_OUT if config["report"]["verification"] else []
)


FINE_N = CONV["fine_n"]
FINE_TABLE = "results/tables/convergence_fine.csv"
FINE_CASES = [
    (D, Wo) for (D, Wo), c in CONV_CASES.items() if float(Wo) <= CONV["fine_max_wo"]
]
FINE_RUNS = [
    f"results/convergence/runs/D~{D}_Wo~{Wo}_n~{n}_dts~{fmt(1.0)}.nc"
    for D, Wo in FINE_CASES
    for n in sorted(
        {*(n for n, s in CONV_CASES[(D, Wo)]["levels"] if float(s) == 1.0), *FINE_N}
    )
]


rule convergence:
    input:
        CONV_OUT,


rule convergence_fine:
    input:
        FINE_TABLE,


rule convergence_fine_table:
    input:
        runs=FINE_RUNS,
        code=STATS_CODE,
    output:
        reported(
            FINE_TABLE,
            "convergence_fine",
            "convergence",
            "table: N = 512 added to the Wo <= 1 cases (convergence_fine.csv)",
        ),
    log:
        "results/logs/convergence/fine_table.log",
    conda:
        "../envs/heartpump.yaml"
    threads: 1
    resources:
        runtime=15,
        mem_mb=4000,
    script:
        "../scripts/convergence_fine.py"


rule stability:
    input:
        STAB_OUT,


rule convergence_run:
    output:
        "results/convergence/runs/D~{D}_Wo~{Wo}_n~{n}_dts~{dts}.nc",
    log:
        "results/logs/convergence/D~{D}_Wo~{Wo}_n~{n}_dts~{dts}.log",
    benchmark:
        "results/benchmarks/convergence/D~{D}_Wo~{Wo}_n~{n}_dts~{dts}.tsv"
    wildcard_constraints:
        n=r"\d+",
        dts=FLOAT,
    priority: estimated(conv_config)
    conda:
        "../envs/heartpump.yaml"
    threads: lambda wc: CONV["threads"] if int(wc.n) >= CONV["threads_from_n"] else 1
    resources:
        runtime=lambda wc: request_minutes(conv_config(wc)),
        est_core_s=estimated(conv_config),
        mem_mb=lambda wc: memory_mb(conv_config(wc)),
    params:
        solver=conv_config,
    script:
        "../scripts/simulate.py"


rule convergence_table:
    input:
        runs=CONV_RUNS,
        code=STATS_CODE,
    output:  # the order of CONV_OUT (workflow/scripts/convergence.py writes them by position)
        reported(
            CONV_OUT[0],
            "convergence",
            "convergence",
            "table: racetrack, N and dt refinement (convergence.csv)",
        ),
        reported(
            CONV_OUT[1],
            "convergence_fhn",
            "convergence",
            "table: FHN cable, dx and dt refinement (convergence_fhn.csv)",
        ),
        figure_report(
            "work_precision",
            "work_precision",
            "convergence",
            "figure: work precision, racetrack",
        ),
        figure_report(
            "work_precision_fhn",
            "work_precision_fhn",
            "convergence",
            "figure: work precision, FHN cable",
        ),
    log:
        "results/logs/convergence/table.log",
    conda:
        "../envs/heartpump.yaml"
    threads: 1
    resources:
        runtime=15,
        mem_mb=4000,
    params:
        cases=[
            {"D": D, "Wo": Wo, "levels": c["levels"]}
            for (D, Wo), c in CONV_CASES.items()
        ],
        n_default=N_DEFAULT,
        fhn_dx=CONV["fhn_dx"],
        fhn_dt=CONV["fhn_dt"],
    script:
        "../scripts/convergence.py"


rule stability_case:
    output:
        "results/stability/cases/stiffness~{s}_Wo~{Wo}_D~{D}.json",
    log:
        "results/logs/stability/stiffness~{s}_Wo~{Wo}_D~{D}.log",
    group:
        "stability"
    conda:
        "../envs/heartpump.yaml"
    threads: 1
    resources:
        runtime=60,
        mem_mb=2000,
    params:
        solver=lambda wc: run_config(
            config,
            wc.D,
            wc.Wo,
            wc.s,
            {
                "time.t_end": float(STAB["beats"]) * beat_period(config),
                "scene.beats.min": 1000,
            },
        ),
    script:
        "../scripts/stability.py"


rule stability_bisect:
    output:
        "results/stability/bisect/stiffness~{s}_Wo~{Wo}_spacing~{sp}.json",
    log:
        "results/logs/stability/bisect_stiffness~{s}_Wo~{Wo}_spacing~{sp}.log",
    group:
        "stability"
    conda:
        "../envs/heartpump.yaml"
    threads: 1
    resources:
        runtime=60,
        mem_mb=2000,
    params:
        solver=lambda wc: run_config(
            config,
            STAB["bisection_D"],
            wc.Wo,
            wc.s,
            {"scene.beats.min": 1000, "scene.spacing": float(wc.sp)},
        ),
        iterations=STAB["bisection_steps"],
        t_end=None,
    script:
        "../scripts/stability.py"


rule stability_membrane:
    output:
        "results/stability/membrane/n~{n}_layout~{layout}.json",
    log:
        "results/logs/stability/membrane_n~{n}_layout~{layout}.log",
    wildcard_constraints:
        n=r"\d+",
    group:
        "stability"
    conda:
        "../envs/heartpump.yaml"
    threads: 1
    resources:
        runtime=60,
        mem_mb=2000,
    params:
        solver=lambda wc: rubber_band(int(wc.n), wc.layout),
        iterations=STAB["bisection_steps"],
        t_end=1.5,
    script:
        "../scripts/stability.py"


rule stability_table:
    input:
        cases=STAB_CASES,
        bisect=STAB_BISECT,
        membrane=STAB_MEMBRANE,
    output:  # the order of STAB_OUT (workflow/scripts/stability_table.py writes them by position)
        reported(
            STAB_OUT[0],
            "stability",
            "stability",
            "table: the extreme cases with dt auto (stability.csv)",
        ),
        reported(
            STAB_OUT[1],
            "stability_bisection",
            "stability",
            "table: largest stable fixed dt, racetrack (stability_bisection.csv)",
        ),
        reported(
            STAB_OUT[2],
            "stability_membrane",
            "stability",
            "table: largest stable fixed dt, membrane (stability_membrane.csv)",
        ),
        figure_report(
            "stability",
            "stability_figure",
            "stability",
            "figure: largest stable dt against stiffness",
        ),
    log:
        "results/logs/stability/table.log",
    conda:
        "../envs/heartpump.yaml"
    threads: 1
    resources:
        runtime=15,
        mem_mb=4000,
    script:
        "../scripts/stability_table.py"
