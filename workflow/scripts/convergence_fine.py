"""Snakemake adapter: the opt-in finest level (N = 512) of the Wo <= 1 convergence cases -> an N-path table
with an observed order and a Richardson limit from the three finest levels."""
import logging
import os
import re

from analysis.verification.convergence import table

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, force=True)
entries = []
for f in snakemake.input.runs:
    D, Wo, n = re.search(r"D~([^_]+)_Wo~([^_]+)_n~(\d+)_", os.path.basename(f)).groups()
    entries.append({"case": f"D={float(D):g}, Wo={float(Wo):g}", "D": float(D), "Wo": float(Wo), "path": "N",
                    "level": int(n), "file": f})
df = table(sorted(entries, key=lambda e: (e["case"], e["level"])))
df.to_csv(snakemake.output[0], index=False)
logging.info("fine convergence table:\n%s", df.to_string())
