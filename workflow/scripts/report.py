"""Snakemake adapter: table + figures (+ verification tables) -> results/report.md, and its HTML pages for
`snakemake --report` (the whole report, the claims, the verdicts table of the report's front page)."""
import logging
import os

from analysis.verdicts import report_html
from analysis.verdicts.report import write

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, force=True)
out = snakemake.output
ver = {os.path.splitext(os.path.basename(p))[0]: p for p in [*snakemake.input.verification,
                                                           *getattr(snakemake.input, "fine", [])] if p.endswith(".csv")}
write(snakemake.input.table, snakemake.params.figures, out.md, ver, snakemake.input.stimulus,
      list(getattr(snakemake.input, "resolved", [])) + list(getattr(snakemake.input, "regime_map", [])))
md = open(out.md).read()
for path, text in ((out.page, report_html.page(md, "heartpump report")),
                   (out.claims, report_html.page(report_html.claims_markdown(md), "heartpump: the paper's claims")),
                   (out.front, report_html.front_table(md))):
    with open(path, "w") as fh:
        fh.write(text)
