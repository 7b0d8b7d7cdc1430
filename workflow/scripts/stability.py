"""Snakemake adapter: one stability case (dt: auto) or one bisection of the largest stable fixed dt."""
import json
import logging

from analysis.verification.stability import attempt, largest_stable_dt
from solver.logs import setup_logging

setup_logging(snakemake.log[0], console=False)
raw = snakemake.params.solver
wc = dict(snakemake.wildcards)
if snakemake.rule == "stability_case":
    out = {**wc, **attempt(raw)}
else:
    probe = attempt(raw, steps=0)                     # the auto dt and the structural estimate, no step run
    out = {**wc, **{k: v for k, v in probe.items() if k.startswith("limit_") or k in ("dt", "dt_binding")}}
    out.update(largest_stable_dt(raw, probe["dt"], snakemake.params.iterations, t_end=snakemake.params.t_end))
logging.getLogger("solver").info("result: %s", out)
with open(snakemake.output[0], "w") as fh:
    json.dump(out, fh, indent=1)
