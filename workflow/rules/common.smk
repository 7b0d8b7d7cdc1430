# Validate the config first, then turn the named sweeps into one table of unique run points.
import math
import os
import sys

import pandas as pd
from snakemake.utils import Paramspace

from analysis.study import tier_runs as tier
from analysis.study.cost import estimate_seconds, memory_mb, request_minutes
from analysis.study.grid import fmt, run_config, sweep_table, variant_table
from analysis.verification.stability import rubber_band
from analysis.study.grid import beat_period, convergence_case, default_n
from analysis.study.plan import resolve_study
from solver.schema import ConfigError


def estimated(make_config):
    """A run rule's job cost by the cost model, wildcards -> core-seconds (make_config: wildcards -> its solver
    config). Both its resource est_core_s and its priority: longest first, so the finest rungs start early instead
    of ending a target alone on one core."""
    return lambda wc: estimate_seconds(make_config(wc))


try:  # every default filled; a bad key (study or solver) fails here
    config.update(resolve_study(config))
except ConfigError as _bad:  # exit 2 naming every bad key, as the solver's CLI does
    sys.stderr.write("config error:\n  " + "\n  ".join(_bad.errors) + "\n")
    sys.exit(2)
POINTS = sweep_table(config["sweeps"])  # float columns D, Wo, stiffness, deduplicated
paramspace = Paramspace(POINTS, filename_params="*")
RUNS = expand("results/runs/{p}.nc", p=paramspace.instance_patterns)
VARIANTS = variant_table(
    config
)  # sweeps with `set` and the replicates: results/runs/<variant>/...
VARIANT_RUNS = [
    f"results/runs/{r.variant}/D~{fmt(r.D)}_Wo~{fmt(r.Wo)}_stiffness~{fmt(r.stiffness)}.nc"
    for r in VARIANTS.itertuples()
]
# The statistics of a run live in analysis/, computed from its NetCDF: the rules that compute them list that
# code as input, so a changed statistic re-runs the reduction and never a simulation.
STATS_CODE = [
    os.path.join(workflow.basedir, "analysis", f)
    for f in (
        "runs/beats.py",
        "tables/reduce.py",
        "verification/errors.py",
        "runs/waveform.py",
        "verification/convergence.py",
    )
]
FLOAT = r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?"
FIGFMT = ["png", "pdf"]


wildcard_constraints:
    variant=r"[A-Za-z][A-Za-z0-9_]*",
    D=FLOAT,
    Wo=FLOAT,
    stiffness=FLOAT,


def run_path(D, Wo, stiffness):
    return f"results/runs/D~{fmt(D)}_Wo~{fmt(Wo)}_stiffness~{fmt(stiffness)}.nc"


def runs_where(**axes):
    """Run files of the grid points matching all given axis values."""
    sel = POINTS
    for k, v in axes.items():
        sel = sel[sel[k] == float(v)]
    return [run_path(r.D, r.Wo, r.stiffness) for r in sel.itertuples()]


def figure_files(name):
    return expand("results/figures/{name}.{ext}", name=name, ext=FIGFMT)


# `snakemake --report results/report.html`: the outputs marked report() below, one caption per kind of output
# in workflow/report/ (reStructuredText, rendered with the job's wildcards and the study config). Snakemake's
# report lists the categories in alphabetical order: the number in front of each name sets that order, the
# verdicts first (their table is also the report's front page, workflow/report/workflow.rst).
REPORT_CATEGORY = {
    "verdicts": "1. Verdicts",
    "sweeps": "2. Sweeps",
    "convergence": "3. Convergence",
    "stability": "4. Stability",
    "resolved": "5. Resolved tier",
    "regime": "6. Regime map",
    "electro": "7. Electrophysiology",
    "pictures": "8. Pictures and movies",
}


def reported(path, caption, category, label, subcategory=None):
    """`path` marked for the report: caption workflow/report/<caption>.rst, category REPORT_CATEGORY[category],
    one label (a single label per entry: with two, Snakemake's report may fold entries into a toggle).
    """
    return report(
        path,
        caption=f"../report/{caption}.rst",
        category=REPORT_CATEGORY[category],
        subcategory=subcategory,
        labels={"result": label},
    )


def figure_report(name, caption, category, label, subcategory=None):
    """figure_files(name) with the PNG marked for the report (the PDF beside it stays a plain output)."""
    png, pdf = figure_files(name)
    return [reported(png, caption, category, label, subcategory), pdf]


FIG = config["figures"]
PICTURE_RUNS = [
    run_path(D, config["pictures"]["Wo"], 1.0) for D in config["pictures"]["D"]
]
MOVIES = expand(
    "results/movies/{run}.{ext}",
    run=[os.path.basename(p)[:-3] for p in PICTURE_RUNS],
    ext=config["pictures"]["movie_format"],
)


def existing_movies(wildcards):
    """The movies made so far (`snakemake movies` is opt-in): rule all keeps them current and in the report."""
    return existing(*MOVIES)


FIGURE_NAMES = (
    ["fhn_waves", "geometry", "mean_ustar_vs_stiffness", "mean_ustar_vs_wo"]
    + (["pump_schematic", "pump_flow"] if PICTURE_RUNS else [])
    + [f"ustar_time_D~{fmt(D)}" for D in FIG["ustar_time_D"]]
    + [f"ustar_diff_Wo~{fmt(Wo)}" for Wo in FIG["ustar_diff_Wo"]]
)
FIGURES = [f for n in FIGURE_NAMES for f in figure_files(n)]


def existing(*paths):
    """The paths that exist now: optional inputs produced by opt-in targets (regime_map, convergence_fine)."""
    return [p for p in paths if os.path.exists(p)]


def conv_config(wc):
    """Solver config of a convergence run (CONV_CASES: verify.smk)."""
    return run_config(
        config,
        wc.D,
        wc.Wo,
        1.0,
        {
            "grid.n": int(wc.n),
            "time.dt_scale": float(wc.dts),
            **CONV_CASES[(wc.D, wc.Wo)]["keys"],
        },
    )


# The resolved tier's run configs (resolved.smk): analysis/study/tier_runs.py builds them.
def tier_point(wc):
    return (wc.variant, float(wc.D), float(wc.Wo), float(wc.stiffness))


def tier_run_config(wc):
    return tier.config(config, tier_point(wc), int(wc.n))


def tier_offset_config(wc):
    return tier.config(config, tier_point(wc), int(wc.n), offset=int(wc.offset))


def tier_replicate_config(wc):
    return tier.config(config, tier_point(wc), int(wc.n), replicate=True)


def tier_square_config(wc):
    return tier.square_config(config, float(wc.D), float(wc.Wo))
