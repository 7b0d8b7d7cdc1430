"""Snakemake adapter: stimulus thresholds per D -> results/tables/stimulus.csv."""
import logging

from analysis.cable.stimulus import table

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, force=True)
scene = {k: v for k, v in snakemake.params.scene.items() if k in ("fhn",)}
df = table([float(D) for D in snakemake.params.D], {"type": "racetrack", **scene})
df.to_csv(snakemake.output[0], index=False)
logging.info("stimulus table:\n%s", df.to_string())
