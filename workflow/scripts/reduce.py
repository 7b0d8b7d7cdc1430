"""Snakemake adapter: run NetCDFs -> results/tables/mean_velocity.csv and combined.nc."""
import logging

from analysis.reduce import reduce

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, force=True)
df = reduce(list(snakemake.input), snakemake.output.csv, snakemake.output.nc)
logging.info("reduced %d runs", len(df))
