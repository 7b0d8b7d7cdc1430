"""The paper's claims at both tiers: the default table's verdicts per regime beside the resolved tier's, which
verdicts the resolution changed and why, and how far it moved each point's mean."""
import numpy as np
import pandas as pd

from analysis.tier.estimate import CHAOTIC_MIN_WO, TIER_MAX_WO
from analysis.verdicts import claims

WORDS = {claims.FOR: "for", claims.AGAINST: "against", claims.OPEN: "open"}
REGIMES = {f"Wo <= {TIER_MAX_WO:g}": lambda t: t[t.Wo <= TIER_MAX_WO + 1e-9],
           f"Wo >= {CHAOTIC_MIN_WO:g}": lambda t: t[t.Wo >= CHAOTIC_MIN_WO - 1e-9]}


def default_verdicts(default):
    """Per claim: the default table's verdict on all rows and per regime (columns claim, default, default
    <regime>, and _d <regime>, its deciding numbers)."""
    base = claims.evaluate(default)[["claim", "verdict"]].rename(columns={"verdict": "default"})
    for name, sel in REGIMES.items():
        v = claims.evaluate(sel(default))[["claim", "verdict", "deciding"]]
        base = base.merge(v.rename(columns={"verdict": f"default {name}", "deciding": f"_d {name}"}), on="claim")
    return base


def verdicts(default, resolved, paired=None):
    """Per claim: the verdict at the default tier (all Wo and per regime) and at the resolved tier (per regime
    it covers), with the resolved tier's deciding numbers. Columns: claim, default, default Wo <= 3,
    default Wo >= 10, resolved Wo <= 3, resolved_deciding, changed. paired: the tier's paired estimate
    (analysis.tier.paired.provider): the resolved tier's comparisons of means are decided on paired differences."""
    base = default_verdicts(default)
    res = claims.evaluate(REGIMES["Wo <= 3"](resolved), paired=paired)
    base = base.merge(res[["claim", "verdict", "deciding", "comparisons"]].rename(
        columns={"verdict": "resolved Wo <= 3", "deciding": "resolved_deciding",
                 "comparisons": "resolved_comparisons"}), on="claim")
    base["covered"] = [covers(c) for c in base.resolved_comparisons]
    covered = base.covered
    base["changed"] = covered & (base["default Wo <= 3"] != base["resolved Wo <= 3"])
    return base


def covers(comparisons):
    """Whether a claim's comparisons (claims.evaluate) read any run of the table."""
    return any(c["points"] for c in comparisons)


def open_points(comparisons):
    """The points (variant, D, Wo, stiffness) of the comparisons left open: where more resolution could
    decide the claim."""
    return sorted({(p["variant"], p["D"], p["Wo"], p["stiffness"]) for c in comparisons
                   if c["outcome"] == claims.OPEN for p in c["points"]})


def paired_table(v):
    """Per comparison of means at the resolved tier: its claim, the points, the difference per point (errors
    summed) and paired (analysis/tier/paired.py), each with the outcome it gives, and the one that decided."""
    rows = []
    for r in v.itertuples():
        for c in r.resolved_comparisons:
            n = c.get("numbers") or {}
            if not n:
                continue
            pts = ", ".join(f"D={p['D']:g} Wo={p['Wo']:g}" + ("" if p["stiffness"] == 1.0 else f" s={p['stiffness']:g}")
                            + ("" if p["variant"] == "base" else f" {p['variant']}") for p in c["points"])
            outcome = lambda d, e: WORDS[claims.decide(d, e)[0]]
            paired = np.isfinite(n["paired"])
            rows.append({"claim": r.claim, "points": pts,
                         "per point": f"{n['per_point']:+.4f} ± {n['per_point_error']:.4f}",
                         "per point gives": outcome(n["per_point"], n["per_point_error"]),
                         "paired": f"{n['paired']:+.4f} ± {n['paired_error']:.4f}" if paired else "—",
                         "paired gives": outcome(n["paired"], n["paired_error"]) if paired else "—",
                         "decided": WORDS[c["outcome"]]})
    return pd.DataFrame(rows)


def changed_sentence(v):
    """One computed sentence: which Wo <= 3 verdicts the resolved tier changed, and the numbers why."""
    ch = v[v.changed]
    cov = v[v.covered]
    if not len(cov):
        return "The resolved tier covers none of the claims."
    if not len(ch):
        return (f"At Wo <= 3 the resolved tier changes none of the {len(cov)} verdicts it can test "
                f"({', '.join(cov.claim)}).")
    parts = [f"{r.claim} ({r['default Wo <= 3']} -> {r['resolved Wo <= 3']}: {r.resolved_deciding})"
             for _, r in ch.iterrows()]
    return (f"At Wo <= 3 the resolved tier changes {len(ch)} of the {len(cov)} verdicts it can test: "
            + "; ".join(parts) + ".")


def moved(default, resolved):
    """Per point of the tier: default-tier mean ± error against the resolved value ± error, and whether the two
    intervals overlap (a point whose default value the resolution moved beyond both errors: overlap 0)."""
    d = default.assign(variant=default.get("variant", "base"))
    keys = ["variant", "D", "Wo", "stiffness"]
    m = resolved.merge(d[keys + ["mean_u_star", "error_u_star"]], on=keys, how="left", suffixes=("", "_default"))
    gap = (m.mean_u_star - m.mean_u_star_default).abs()
    m["overlap"] = np.where(m.error_u_star_default.notna(),
                            (gap <= m.error_u_star + m.error_u_star_default).astype(int), -1)
    m["sign_known"] = (m.mean_u_star.abs() > m.error_u_star).astype(int)
    return m
