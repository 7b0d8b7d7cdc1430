"""Snakemake adapter: params.solver (a raw solver config) -> solver.run -> output NetCDF (atomic)."""
import logging
import sys

from solver.config import resolve
from solver.logs import setup_logging
from solver.run import run

setup_logging(snakemake.log[0], console=False)
raw = dict(snakemake.params.solver)
raw["grid"] = {**raw.get("grid", {}), "threads": int(snakemake.threads)}     # the rule's threads: one run's cores
try:
    run(resolve(raw), snakemake.output[0], resume=True)
except Exception:
    logging.getLogger("solver").exception("run failed")
    sys.exit(1)
