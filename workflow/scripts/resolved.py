"""Snakemake adapter: the resolved tier's runs + the default table -> resolved.csv, results/resolved.md and the
tier figure (+ the second realisations of the `fine` points at their finest level, and the square-box runs at
the same N and beats, for the fitted-box check)."""
import json
import logging

import pandas as pd
import xarray as xr

from analysis import errors, resolved, resolved_report
from analysis.figures import mean_ustar
from analysis.reduce import run_row


def rows_of(paths):
    out = []
    for path in paths:
        row, _ = run_row(path)
        with xr.open_dataset(path) as ds:
            row["_raw"] = json.loads(ds.attrs["config"])
        out.append(row)
    return pd.DataFrame(out)


logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, force=True)
runs = rows_of(snakemake.input.runs)
replicates = rows_of(snakemake.input.replicates) if len(snakemake.input.replicates) else pd.DataFrame()
dt_cases = errors.dt_errors(pd.read_csv(snakemake.input.convergence))     # each point's nearest case's dt error
table = resolved.table(runs.drop(columns="_raw").to_dict("records"),
                       replicates.drop(columns="_raw", errors="ignore").to_dict("records"),
                       dt_errors=lambda D, Wo: errors.resolution_error(D, Wo, dt_cases)[0])
table.to_csv(snakemake.output.table, index=False)
default = pd.read_csv(snakemake.input.default)
square = rows_of(snakemake.input.square) if len(snakemake.input.square) else None
with open(snakemake.output.section, "w") as fh:
    # the whole study config (resolved by common.smk): the report prices runs with the tier's own run configs;
    # params.config (its `resolved:` section) makes a changed tier config rerun this rule
    fh.write(resolved_report.markdown(default, table, runs, snakemake.config, square) + "\n")
mean_ustar.vs_wo_tiers(snakemake.input.default, snakemake.output.table, list(snakemake.output.figure))
logging.info("resolved tier: %d points from %d runs", len(table), len(runs))
