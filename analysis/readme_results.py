"""Quote the study's results into README.md: the block between the `results:begin` and `results:end` markers is
replaced by the mean-U* table with its errors (from results/tables/mean_velocity.csv) and the claims table and
key lines of results/report.md. Nothing in the block is typed by hand.

    python -m analysis.readme_results [--readme README.md] [--results results]"""
import argparse
import os
import re

import numpy as np
import pandas as pd

BEGIN, END = "<!-- results:begin (python -m analysis.readme_results) -->", "<!-- results:end -->"


def subsection(report, title):
    """The body of the report subsection `### title` (up to the next heading)."""
    m = re.search(r"^### " + re.escape(title) + r"\n(.*?)(?=^##|\Z)", report, re.S | re.M)
    return m.group(1).strip() if m else ""


def mean_table(df, min_rows=2):
    """Wo rows × D columns of mean U* ± error_u_star (base runs, stiffness 1); markers: † not reproducible,
    ‡ resolution error unknown, * not periodic (batch-means interval)."""
    b = df[(df.get("variant", "base") == "base") & (df.stiffness == 1.0)]
    Ds = [D for D in sorted(b.D.unique()) if (b.D == D).sum() >= min_rows]
    lines = ["| Wo \\ D | " + " | ".join(f"{D:g}" for D in Ds) + " |", "|---|" + "---|" * len(Ds)]
    for Wo in sorted(b.Wo.unique()):
        cells = []
        for D in Ds:
            r = b[(b.D == D) & (b.Wo == Wo)]
            if not len(r):
                cells.append("")
                continue
            r = r.iloc[0]
            err = f"{r.error_u_star:.3f}" if np.isfinite(r.error_u_star) else f"{r.stat_error_u_star:.3f}‡"
            mark = ("*" if r.periodic_tolerance_met < 1 else "") + ("†" if r.reproducible == 0 else "")
            cells.append(f"{r.mean_u_star:+.3f} ± {err}{mark}")
        lines.append(f"| {Wo:g} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def section(report, title):
    """The body of the report section `## title` (up to the next `## `)."""
    m = re.search(r"^## " + re.escape(title) + r"\n(.*?)(?=^## |\Z)", report, re.S | re.M)
    return m.group(1).strip() if m else ""


def block(df, report, resolved=None):
    n = ",".join(map(str, sorted(set(df.N))))
    out = [BEGIN, "", f"Quoted from `results/report.md` and `results/tables/mean_velocity.csv` of the default study "
           f"(N = {n}, {len(df)} table rows). Mean U* ± error (resolution error of the nearest convergence case + "
           "its statistical error: the 95 % batch-means half-width of a non-periodic run, the periodicity residual "
           "of a periodic one); * not periodic (batch-means interval over 20 beats), † the two "
           "realisations disagree, ‡ resolution error unknown (no convergence case at this Wo; statistical only):",
           "", mean_table(df), ""]
    tiers = subsection(report, "The claims at both tiers")
    claims = section(report, "The paper's claims, decided from the data")
    if tiers and resolved is not None:
        ladders = sorted({str(x) for x in resolved.levels}, key=len)
        n = ladders[0] + (f" (the `fine` points {ladders[-1]})" if len(ladders) > 1 else "")
        out += [f"The resolved tier (`snakemake resolved`; each point on its own grid ladder, N = {n}, in the fitted "
                "box; the report's section *The resolved tier* gives the rule): resolved mean U* ± error:", "",
                mean_table(resolved.assign(periodic_tolerance_met=1.0, reproducible=-1), min_rows=1), "",
                "The paper's claims at both tiers (`analysis/claims.py` on each table; the full rules and deciding "
                "numbers are in `results/report.md`):", "", tiers.split("\n\nDeciding numbers")[0], ""]
    elif claims:
        out += ["The paper's claims as computed by `analysis/claims.py` (report section *The paper's claims, "
                "decided from the data*):", "", claims, ""]
    regime = section(report, "Where the bifurcation is (`snakemake regime_map`)")
    if regime:
        keep = [l for l in regime.splitlines() if l.startswith("- Wo") or l.startswith("D_reach")]
        out += ["The bifurcation map (report section *Where the bifurcation is*, `snakemake regime_map`):", ""] + keep + [""]
    stats = section(report, "Statistics where the flow is not periodic")
    last = [l for l in stats.splitlines() if "replicated points" in l]
    out += last + ([""] if last else []) + [END]
    return "\n".join(out)


def update(readme, results):
    df = pd.read_csv(os.path.join(results, "tables", "mean_velocity.csv"))
    report = open(os.path.join(results, "report.md")).read()
    res_csv = os.path.join(results, "tables", "resolved.csv")
    resolved = pd.read_csv(res_csv) if os.path.exists(res_csv) else None
    text = open(readme).read()
    if BEGIN not in text or END not in text:
        raise SystemExit(f"{readme}: markers {BEGIN!r} ... {END!r} not found")
    new = text[:text.index(BEGIN)] + block(df, report, resolved) + text[text.index(END) + len(END):]
    tmp = readme + ".tmp"
    with open(tmp, "w") as fh:
        fh.write(new)
    os.replace(tmp, readme)


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--readme", default="README.md")
    ap.add_argument("--results", default="results")
    a = ap.parse_args()
    update(a.readme, a.results)
