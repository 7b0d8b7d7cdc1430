"""Snakemake adapter: the map's runs -> tables, transition brackets, figures and its report section."""
import logging

from analysis.cable import electro_map
from analysis.figures import regime_map as fig
from analysis.tables import regime_map
from analysis.verdicts import report_html

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, force=True)
out = snakemake.output
fine = list(snakemake.input.fine)
df = regime_map.table(list(snakemake.input.runs), snakemake.input.convergence, snakemake.params.n_default,
                      fine[0] if fine else None)
tr = regime_map.transitions(df)
D_e = sorted(set(map(float, snakemake.params.electro_D)) | set(df.D))
el = electro_map.table(D_e)
reach = electro_map.D_reach(el)
for frame, path in ((df, out[0]), (tr, out[1]), (el, out[2])):
    frame.to_csv(path, index=False)
with open(out[3], "w") as fh:
    fh.write(regime_map.section(df, tr, el, reach) + "\n")
report_html.write(out[3], out.section, "heartpump: where the bifurcation is")
fig.lines(df, tr, out[4:6])
fig.grid(df, out[6:8])
fig.electro(el, out[8:10])
logging.info("transitions:\n%s", tr.to_string())
