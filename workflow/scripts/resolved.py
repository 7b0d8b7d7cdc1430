"""Snakemake adapter: the resolved tier's runs (the default rung is the default study's own files), the second
realisations of the `fine` points, the square-box check runs and their fitted-box counterparts, the default
table and the convergence table -> resolved.csv, resolved_runs.csv (every run's mean, for the paired
differences), results/resolved.md and the tier figure."""
import json
import logging

import pandas as pd
import xarray as xr

from analysis.figures import mean_ustar
from analysis.runs.beats import summary
from analysis.tables.reduce import run_row
from analysis.tier import estimate as resolved
from analysis.tier import paired
from analysis.verdicts import report_html
from analysis.verdicts import tier_report as resolved_report
from analysis.verification import errors


def rows_of(paths, points=None, **extra):
    """One row per run; `points` maps a path to its tier point (variant, D, Wo, stiffness): the variant is the
    point's, not the directory's. Runs of the default study (results/runs/) also get their third beat's mean."""
    out = []
    for path in paths:
        row, _ = run_row(path)
        with xr.open_dataset(path) as ds:
            row["_raw"] = json.loads(ds.attrs["config"])
            row["offset"] = str(row["_raw"].get("grid", {}).get("offset", [0.0, 0.0]))   # its sub-grid position
            if path.startswith("results/runs/"):
                row["three_beat_mean"] = resolved.third_beat_mean(summary(ds)["beat_mean_u_star"])
        if points:
            row["variant"] = points[path][0]
        out.append({**row, **extra})
    return pd.DataFrame(out)


logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, force=True)
runs = rows_of(snakemake.input.runs, snakemake.params.points)
replicates = (rows_of(snakemake.input.replicates, snakemake.params.replicate_points)
              if len(snakemake.input.replicates) else pd.DataFrame())
dt_cases = errors.dt_errors(pd.read_csv(snakemake.input.convergence))     # each point's nearest case's dt error
table = resolved.table(runs.drop(columns="_raw").to_dict("records"),
                       replicates.drop(columns="_raw", errors="ignore").to_dict("records"),
                       dt_errors=lambda D, Wo: errors.resolution_error(D, Wo, dt_cases)[0])
table.to_csv(snakemake.output.table, index=False)
paired.runs_table(runs).to_csv(snakemake.output.runs, index=False)     # every run's mean: the paired differences
default = pd.read_csv(snakemake.input.default)
square = (pd.concat([rows_of(snakemake.input.square, box="square"), rows_of(snakemake.input.fitted, box="fitted")],
                    ignore_index=True) if len(snakemake.input.square) else None)
with open(snakemake.output.section, "w") as fh:
    # the whole study config (resolved by common.smk): the report prices runs with the tier's own run configs;
    # params.config (its `resolved:` section) makes a changed tier config rerun this rule
    fh.write(resolved_report.markdown(default, table, runs, snakemake.config, square) + "\n")
report_html.write(snakemake.output.section, snakemake.output.html, "heartpump: the resolved tier")
mean_ustar.vs_wo_tiers(snakemake.input.default, snakemake.output.table, list(snakemake.output.figure))
logging.info("resolved tier: %d points from %d runs", len(table), len(runs))
