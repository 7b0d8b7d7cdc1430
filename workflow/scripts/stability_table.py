"""Snakemake adapter: stability JSONs -> tables and the largest-stable-dt figure."""
import json
import logging

import pandas as pd

from analysis.figures import stability

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, force=True)
cases = pd.DataFrame([json.load(open(f)) for f in snakemake.input.cases])
bis = pd.DataFrame([json.load(open(f)) for f in snakemake.input.bisect])
for df in (cases, bis):
    for k in ("s", "Wo", "D"):
        if k in df:
            df[k] = df[k].astype(float)
    df.rename(columns={"s": "stiffness"}, inplace=True)
bis["auto_over_largest_stable"] = bis["dt"] / bis["largest_stable_dt"]
bis["formula_over_largest_stable"] = bis["limit_combined"] / bis["largest_stable_dt"]
cases.sort_values(["stiffness", "Wo", "D"]).to_csv(snakemake.output[0], index=False)
bis.sort_values(["stiffness", "Wo"]).to_csv(snakemake.output[1], index=False)
stability.plot(bis, snakemake.output[2:4])
