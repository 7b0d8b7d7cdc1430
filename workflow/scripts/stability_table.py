"""Snakemake adapter: stability JSONs -> tables and the largest-stable-dt figure."""
import json
import logging

import pandas as pd

from analysis.figures import stability

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, force=True)
cases = pd.DataFrame([json.load(open(f)) for f in snakemake.input.cases])
bis = pd.DataFrame([json.load(open(f)) for f in snakemake.input.bisect])
mem = pd.DataFrame([json.load(open(f)) for f in snakemake.input.membrane])
for df in (cases, bis, mem):
    for k in ("s", "Wo", "D", "sp", "n"):
        if k in df:
            df[k] = df[k].astype(float)
    df.rename(columns={"s": "stiffness", "sp": "spacing", "n": "N"}, inplace=True)
for df in (bis, mem):
    df["auto_over_largest_stable"] = df["dt"] / df["largest_stable_dt"]
    df["estimate_over_largest_stable"] = df["limit_combined"] / df["largest_stable_dt"]
cases.sort_values(["stiffness", "Wo", "D"]).to_csv(snakemake.output[0], index=False)
bis.sort_values(["stiffness", "Wo", "spacing"]).to_csv(snakemake.output[1], index=False)
mem.sort_values(["N", "layout"]).to_csv(snakemake.output[2], index=False)
stability.plot(bis[bis.spacing == 0.5], snakemake.output[3:5])
