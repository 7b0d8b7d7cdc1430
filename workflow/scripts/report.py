"""Snakemake adapter: table + figures (+ verification tables) -> results/report.md."""
import logging
import os

from analysis.verdicts.report import write

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, force=True)
ver = {os.path.splitext(os.path.basename(p))[0]: p for p in [*snakemake.input.verification,
                                                           *getattr(snakemake.input, "fine", [])] if p.endswith(".csv")}
write(snakemake.input.table, snakemake.params.figures, snakemake.output[0], ver, snakemake.input.stimulus,
      list(getattr(snakemake.input, "resolved", [])) + list(getattr(snakemake.input, "regime_map", [])))
