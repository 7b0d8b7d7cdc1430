"""Snakemake adapter: params.solver (a raw solver config) -> solver.run -> output NetCDF (atomic)."""
import logging
import sys

from solver.__main__ import setup_logging
from solver.config import resolve
from solver.run import run

setup_logging(snakemake.log[0], console=False)
try:
    run(resolve(snakemake.params.solver), snakemake.output[0], resume=True)
except Exception:
    logging.getLogger("solver").exception("run failed")
    sys.exit(1)
