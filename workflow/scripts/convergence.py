"""Snakemake adapter: convergence runs -> work-precision tables and figures (racetrack and FHN cable)."""
import logging

from analysis.figures import work_precision
from analysis.verification.convergence import fhn_table, table

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, force=True)
p = snakemake.params
entries = []
for c in p.cases:
    D, Wo = c["D"], c["Wo"]
    for n, dts in c["levels"]:
        f = f"results/convergence/runs/D~{D}_Wo~{Wo}_n~{n}_dts~{dts}.nc"
        case = f"D={float(D):g}, Wo={float(Wo):g}"
        if float(dts) == 1.0:
            entries.append({"case": case, "D": float(D), "Wo": float(Wo), "path": "N", "level": n, "file": f})
        if n == p.n_default:
            entries.append({"case": case, "D": float(D), "Wo": float(Wo), "path": "dt", "level": 1.0 / float(dts),
                            "file": f})
df = table(entries)
df.to_csv(snakemake.output[0], index=False)
fhn = fhn_table([100.0, 1.0], p.fhn_dx, p.fhn_dt)
fhn.to_csv(snakemake.output[1], index=False)
work_precision.plot(df, "err_mean_vs_richardson", "rel_l2_ustar_vs_finest", snakemake.output[2:4],
                    "racetrack: mean U* error (Richardson) and U*(t) error (vs finest)", x="seconds_per_beat",
                    xlabel="wall seconds per beat (threads as in the table)")
work_precision.plot(fhn, "err_vs_richardson", "err_vs_finest", snakemake.output[4:6],
                    "FHN cable: relative front-speed error")
logging.info("convergence table:\n%s", df.to_string())
