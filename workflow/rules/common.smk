# Validate the config first, then turn the named sweeps into one table of unique run points.
import math
import os

import pandas as pd
from snakemake.utils import Paramspace, validate

validate(config, "../schemas/config.schema.yaml")

from analysis.cost import request_minutes  # noqa: E402
from analysis.grid import check_base, fmt, run_config, sweep_table, variant_table  # noqa: E402

check_base(config)                       # solver-level validation of `base` before any job starts
POINTS = sweep_table(config["sweeps"])   # float columns D, Wo, stiffness, deduplicated
paramspace = Paramspace(POINTS, filename_params="*")
RUNS = expand("results/runs/{p}.nc", p=paramspace.instance_patterns)
VARIANTS = variant_table(config)         # sweeps with `set` and the replicates: results/runs/<variant>/...
VARIANT_RUNS = [f"results/runs/{r.variant}/D~{fmt(r.D)}_Wo~{fmt(r.Wo)}_stiffness~{fmt(r.stiffness)}.nc"
                for r in VARIANTS.itertuples()]
# The statistics of a run live in analysis/, computed from its NetCDF: the rules that compute them list that
# code as input, so a changed statistic re-runs the reduction and never a simulation.
STATS_CODE = [os.path.join(workflow.basedir, "analysis", f)
              for f in ("beats.py", "reduce.py", "errors.py", "waveform.py", "convergence.py")]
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


FIG = config.get("figures", {})
FIGURE_NAMES = (["fhn_waves", "geometry", "mean_ustar_vs_stiffness", "mean_ustar_vs_wo"]
                + [f"ustar_time_D~{fmt(D)}" for D in FIG.get("ustar_time_D", [0.1, 100.0])]
                + [f"ustar_diff_Wo~{fmt(Wo)}" for Wo in FIG.get("ustar_diff_Wo", [0.1, 10.0])])
FIGURES = [f for n in FIGURE_NAMES for f in figure_files(n)]


def membrane_config(n):
    """The rubber band: a 0.2 × 0.4 ellipse of 2N zero-rest-length springs (spacing 0.969 h), per-link constant
    195 at N = 64 (stiffness 2.957·(64/N)²), μ = 0.01, 1.5 time units."""
    return {"scene": {"type": "ellipse", "a": 0.2, "b": 0.4, "rest_length": 0.0, "spacing": 0.969,
                      "stiffness": 2.957 * (64 / n) ** 2},
            "grid": {"n": n}, "fluid": {"mu": 0.01}, "time": {"t_end": 1.5}, "output": {"every": 50}}


def existing(*paths):
    """The paths that exist now: optional inputs produced by opt-in targets (regime_map, convergence_fine)."""
    return [p for p in paths if os.path.exists(p)]


def conv_case(conv, case, n_default):
    """One convergence case: its (N, dt factor) levels and the solver keys of its runs (per-case n,
    dt_factors, beats and statistics replace the global ones)."""
    beats = float(case.get("beats", conv.get("beats", 3)))
    levels = sorted({(n, fmt(1.0)) for n in case.get("n", conv.get("n", [64, 128, 256]))}
                    | {(n_default, fmt(f)) for f in case.get("dt_factors", conv.get("dt_factors", [1.0, 0.5, 0.25]))})
    keys = {"time.t_end": beats, "scene.beats.min": int(math.ceil(beats)), "scene.beats.average": 1}
    if case.get("statistics", conv.get("statistics")):
        keys["scene.beats.statistics"] = case.get("statistics", conv.get("statistics"))
    return {"levels": levels, "keys": keys, "beats": beats}
