"""Quote the study's results into README.md: the block between the `results:begin` and `results:end` markers is
replaced by the mean-U* tables with their errors (from results/tables/mean_velocity.csv and, after `snakemake
resolved`, results/tables/resolved.csv), the claims' verdicts evaluated afresh from those tables
(analysis/verdicts/claims.py; results/report.md must agree with them, else it is stale and nothing is written), the
commit the quoted runs were made with, and key lines of the report. Nothing in the block is typed by hand: every
number and every word about the study (beats, box, commit) comes from the tables.

    python -m analysis.verdicts.readme_results [--readme README.md] [--results results]"""
import argparse
import os
import re

import numpy as np
import pandas as pd

from analysis.tier import paired
from analysis.verdicts import claims, tiers
from analysis.verdicts.report import replicated_sentence
from analysis.verdicts.tier_report import tiers_table

BEGIN, END = "<!-- results:begin (python -m analysis.verdicts.readme_results) -->", "<!-- results:end -->"


def subsection(report, title):
    """The body of the report subsection `### title` (up to the next heading)."""
    m = re.search(r"^### " + re.escape(title) + r"\n(.*?)(?=^##|\Z)", report, re.S | re.M)
    return m.group(1).strip() if m else ""


def shown(df, min_rows=2):
    """The rows a mean table shows (base runs, stiffness 1) and its D columns (D values with >= min_rows rows)."""
    b = df[(df.get("variant", "base") == "base") & (df.stiffness == 1.0)]
    return b, [D for D in sorted(b.D.unique()) if (b.D == D).sum() >= min_rows]


def mean_table(df, min_rows=2):
    """Wo rows × D columns of mean U* ± error_u_star (base runs, stiffness 1); markers: † not reproducible,
    ‡ resolution error unknown (the default tier: the statistical error shown), ?§ error unknown at the resolved
    tier (`open_sentence`), * not periodic (periodic_tolerance_met 0)."""
    b, Ds = shown(df, min_rows)
    lines = ["| Wo \\ D | " + " | ".join(f"{D:g}" for D in Ds) + " |", "|---|" + "---|" * len(Ds)]
    for Wo in sorted(b.Wo.unique()):
        cells = []
        for D in Ds:
            r = b[(b.D == D) & (b.Wo == Wo)]
            if not len(r):
                cells.append("")
                continue
            r = r.iloc[0]
            if np.isfinite(r.error_u_star):
                err = f"{r.error_u_star:.3f}"
            elif "levels" in r:          # a resolved point: a level's error is unknown, the point is open
                err = "?§"
            else:
                err = f"{r.stat_error_u_star:.3f}‡"
            mark = ("*" if r.periodic_tolerance_met < 1 else "") + ("†" if r.reproducible == 0 else "")
            cells.append(f"{r.mean_u_star:+.3f} ± {err}{mark}")
        lines.append(f"| {Wo:g} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def open_sentence(df, min_rows=1):
    """What the ?§ of a resolved table means, naming its open points and the runs that leave them open; None when
    no shown point is open."""
    b, Ds = shown(df, min_rows)
    b = b[b.D.isin(Ds) & ~np.isfinite(b.error_u_star.astype(float))]
    if not len(b):
        return None
    pts = "; ".join(f"D={r.D:g} Wo={r.Wo:g}" + (f" ({r.unknown_runs})" if isinstance(getattr(r, "unknown_runs", None), str)
                                                 and r.unknown_runs else "") for r in b.itertuples())
    return ("§ open, error unknown: a run of the ladder stopped before the periodic state and its beat means "
            f"neither settle nor decay geometrically (analysis/runs/beats.decay_error): {pts}")


def not_periodic(df, min_rows=2):
    """What the * of a mean table means, from its marked rows: their statistics (stat_method) and the beats in
    their means (beats_in_mean); None when no shown row is marked."""
    b, Ds = shown(df, min_rows)
    b = b[b.D.isin(Ds) & (b.periodic_tolerance_met < 1)]
    if not len(b):
        return None
    parts = []
    for method, g in b.groupby(b.stat_method.str.replace("batch_means", "batch-means interval")):
        beats = " or ".join(f"{x:g}" for x in sorted(g.beats_in_mean.unique()))
        parts.append(f"{method} over {beats} beat{'' if (g.beats_in_mean == 1).all() else 's'}")
    return "* not periodic (" + "; ".join(parts) + ")"


def box_text(df):
    """The box the table's runs were made in, from their recorded box_height."""
    if "box_height" not in df or df.box_height.isna().all():
        return "box height not recorded in the table"
    h = sorted(set(df.box_height.dropna().round(10)))
    return "box height " + " and ".join(f"{x:g}" for x in h) + " (grid.height)"


def commit_text(tables):
    """The commit the quoted runs were made with (their git_commit), or what the runs disagree on."""
    commits = pd.concat([t["git_commit"] if "git_commit" in t else pd.Series(["not recorded"] * len(t))
                         for t in tables], ignore_index=True).fillna("not recorded")
    counts = commits.value_counts()
    if len(counts) == 1:
        return f"Every quoted run ({len(commits)} table rows) was made at commit `{counts.index[0]}`."
    return (f"The quoted runs disagree on the commit they were made at: " +
            ", ".join(f"`{c}` ({k} rows)" for c, k in counts.items()) + ".")


def section(report, title):
    """The body of the report section `## title` (up to the next `## `)."""
    m = re.search(r"^## " + re.escape(title) + r"\n(.*?)(?=^## |\Z)", report, re.S | re.M)
    return m.group(1).strip() if m else ""


def stale(report, fresh, where):
    """SystemExit when the report holds a claims table that is not the fresh one (a report older than its tables)."""
    if report and fresh not in report:
        raise SystemExit(f"results/report.md: its {where} differ from claims.evaluate on the tables (a stale "
                         "report: rerun snakemake before quoting it)")


def block(df, report, resolved=None, resolved_runs=None):
    n = ",".join(map(str, sorted(set(df.N))))
    legend = "; ".join(x for x in [not_periodic(df), "† the two realisations disagree", "‡ resolution error unknown "
                                   "(no convergence case at this Wo; statistical only)"] if x)
    out = [BEGIN, "", f"Quoted from `results/report.md` and `results/tables/mean_velocity.csv` of the default study "
           f"(N = {n}, {box_text(df)}, {len(df)} table rows). Mean U* ± error (resolution error of the nearest "
           "convergence case + its statistical error: the 95 % batch-means half-width of a non-periodic run, the "
           f"periodicity residual of a periodic one); {legend}:", "", mean_table(df), ""]
    if "reproducible" in df and (df.reproducible >= 0).any():
        out += [replicated_sentence(df), ""]
    stale(section(report, "The paper's claims, decided from the data"), claims.markdown(df), "claims")
    if resolved is not None and len(resolved):
        v = tiers.verdicts(df, resolved, None if resolved_runs is None else paired.provider(resolved_runs, resolved))
        table = tiers_table(v)
        stale(subsection(report, "The claims at both tiers"), table, "claims at both tiers")
        ladders = sorted({str(x) for x in resolved.levels}, key=len)
        n = ladders[0] + (f" (the `fine` points {ladders[-1]})" if len(ladders) > 1 else "")
        mark = "; ".join(x for x in (not_periodic(resolved, min_rows=1), open_sentence(resolved)) if x)
        out += [f"The resolved tier (`snakemake resolved`; each point on its own grid ladder, N = {n}, "
                f"{box_text(resolved)}; the report's section *The resolved tier* gives the rule): resolved mean U* "
                f"± error{'; ' + mark if mark else ''}:", "",
                mean_table(resolved, min_rows=1), "",
                "The paper's claims at both tiers (`analysis/verdicts/claims.py` on each table; the full rules and deciding "
                "numbers are in `results/report.md`):", "", table, "", tiers.changed_sentence(v), ""]
    else:
        out += ["The paper's claims as computed by `analysis/verdicts/claims.py`, on all rows and per regime (the rules "
                "and deciding numbers: report section *The paper's claims, decided from the data*; no resolved "
                "tier in these results):", "",
                tiers.default_verdicts(df).filter(regex="^(claim|default)").to_markdown(index=False), ""]
    regime = section(report, "Where the bifurcation is (`snakemake regime_map`)")
    if regime:
        keep = [l for l in regime.splitlines() if l.startswith("- Wo") or l.startswith("D_reach")]
        out += ["The bifurcation map (report section *Where the bifurcation is*, `snakemake regime_map`):", ""] + keep + [""]
    out += [commit_text([df] + ([resolved] if resolved is not None else [])), "", END]
    return "\n".join(out)


def update(readme, results):
    df = pd.read_csv(os.path.join(results, "tables", "mean_velocity.csv"))
    report = open(os.path.join(results, "report.md")).read()
    res_csv = os.path.join(results, "tables", "resolved.csv")
    resolved = pd.read_csv(res_csv) if os.path.exists(res_csv) else None
    runs_csv = os.path.join(results, "tables", "resolved_runs.csv")
    resolved_runs = pd.read_csv(runs_csv) if os.path.exists(runs_csv) else None
    text = open(readme).read()
    if BEGIN not in text or END not in text:
        raise SystemExit(f"{readme}: markers {BEGIN!r} ... {END!r} not found")
    new = text[:text.index(BEGIN)] + block(df, report, resolved, resolved_runs) + text[text.index(END) + len(END):]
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
