"""Snakemake adapter: this machine's speed against the cost model, recorded at the start of the tier."""
import logging

from analysis.study import probe

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, force=True)
probe.record(snakemake.output[0])
logging.info(probe.sentence(snakemake.output[0]))
