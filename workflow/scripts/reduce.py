"""Snakemake adapter: run NetCDFs -> results/tables/mean_velocity.csv and combined.nc."""
import logging

from analysis.tables.reduce import reduce

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, force=True)
conv = list(snakemake.input.convergence)
df = reduce(list(snakemake.input.runs) + list(snakemake.input.variants), snakemake.output.csv, snakemake.output.nc,
            conv[0] if conv else None, snakemake.params.n_default,
            next(iter(getattr(snakemake.input, "fine", [])), None))
logging.info("reduced %d runs", len(df))
