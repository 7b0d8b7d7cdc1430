"""Outcomes of the claims' comparisons, and how they make a verdict (used by analysis/verdicts/claims.py).

A comparison's outcome is FOR, OPEN or AGAINST. `decide(diff, err)`: a difference decides when it exceeds its
error; `compare(terms)`: a weighted sum of means, with the per-point errors summed or, where `PAIRED` holds the
resolved tier's paired estimate (analysis/tier/paired.py), on the paired difference and its own error;
`decide_ratio`: quantities without an error, beyond a factor. `verdict`: any against -> contradicted, all for ->
supported, else unresolved. `prepare`, `select`, `row`: the table's rows a rule reads (finest N per point).
"""
import contextvars
import math

import numpy as np

SUPPORTED, CONTRADICTED, UNRESOLVED = "supported", "contradicted", "unresolved"
FOR, OPEN, AGAINST = 1, 0, -1
WORD = {FOR: "for", AGAINST: "against"}


PAIRED = contextvars.ContextVar("paired", default=None)   # evaluate(paired=...): terms -> paired estimate


class Missing(Exception):
    """Data a rule needs is absent: the claim is unresolved with this reason."""


def prepare(df):
    t = df.copy()
    if "variant" not in t:
        t["variant"] = "base"
    if "stiffness" not in t:
        t["stiffness"] = 1.0
    err = t.get("error_u_star")
    if err is None and {"resolution_error", "stat_error_u_star"} <= set(t.columns):
        err = t.resolution_error + t.stat_error_u_star
    t["err"] = np.nan if err is None else err.astype(float)
    t["rep"] = t["reproducible"] if "reproducible" in t else -1
    t = t.sort_values("N") if "N" in t else t
    return t.drop_duplicates(["variant", "D", "Wo", "stiffness"], keep="last").reset_index(drop=True)


def select(t, D=None, Wo=None, stiffness=1.0, variant="base"):
    m = (t.variant == variant) & np.isclose(t.stiffness, stiffness)
    if D is not None:
        m &= np.isclose(t.D, D)
    if Wo is not None:
        m &= np.isclose(t.Wo, Wo)
    return t[m].sort_values(["Wo", "D", "stiffness"])


def row(t, D, Wo, stiffness=1.0, variant="base"):
    g = select(t, D, Wo, stiffness, variant)
    return g.iloc[0] if len(g) else None


def present_wos(t, wos):
    """The Wo values of a claim's fixed list within the table's Wo span: a table restricted to a regime (e.g.
    Wo <= 3) leaves the others out of the claim instead of counting them as open, while a Wo inside the span
    without its run stays open ("run missing"); none: Missing."""
    lo, hi = (t.Wo.min(), t.Wo.max()) if len(t) else (np.nan, np.nan)
    have = [Wo for Wo in wos if lo * (1 - 1e-9) <= Wo <= hi * (1 + 1e-9)]
    if not have:
        raise Missing(f"no runs at Wo {', '.join(f'{w:g}' for w in wos)}")
    return have


def blocked(*points):
    bad = [f"D={r.D:g} Wo={r.Wo:g} s={r.stiffness:g}" for r in points if r.rep == 0]
    return "not reproducible: " + ", ".join(bad) if bad else None


def decide(diff, err, blocked=None):
    """Outcome of "diff > 0" given its error: FOR / AGAINST when |diff| > err, else OPEN with the reason."""
    why = blocked or ("value missing" if not np.isfinite(diff) else "error unknown" if not np.isfinite(err) else None)
    if why:
        return OPEN, why
    return (FOR, "for") if diff > err else (AGAINST, "against") if -diff > err else (OPEN, "within errors")


def compare(terms, blocked=None):
    """Outcome of "Σ w·f(U*) > 0" over terms (row, weight, magnitude; f = |·| where magnitude). Per point: the
    sum with the errors summed, Σ |w|·err. Where evaluate was given a paired estimate (the resolved tier's runs
    share grid and sub-grid offset, analysis/tier/paired.py) and it covers the rows, the paired difference and
    its own error decide. Returns (outcome, reason, numbers: per_point, per_point_error, paired, paired_error)."""
    f = lambda r, mag: abs(float(r.mean_u_star)) if mag else float(r.mean_u_star)
    diff = sum(w * f(r, mag) for r, w, mag in terms)
    err = sum(abs(w) * float(r.err) for r, w, _ in terms)
    pair = PAIRED.get()
    p = pair([((r.variant, float(r.D), float(r.Wo), float(r.stiffness)), w, mag) for r, w, mag in terms]) \
        if pair else None
    nums = {"per_point": diff, "per_point_error": err, "paired": math.nan, "paired_error": math.nan}
    if p is None:
        return (*decide(diff, err, blocked), nums)
    nums.update(paired=p["value"], paired_error=p["error"])
    o, why = decide(p["value"], p["error"], blocked)
    return o, f"{why}; paired Δ={pm(p['value'], p['error'])} vs per point {pm(diff, err)}", nums


def decide_ratio(x, y, factor, blocked=None):
    """Outcome of "x > y" for non-negative quantities without errors: decided beyond a factor either way."""
    why = blocked or (None if np.isfinite(x) and np.isfinite(y) else "value missing")
    if why:
        return OPEN, why
    return (FOR, "for") if x > factor * y else (AGAINST, "against") if factor * x < y else \
        (OPEN, f"within a factor {factor:g}")


def verdict(outcomes):
    if any(o == AGAINST for o in outcomes):
        return CONTRADICTED
    return SUPPORTED if outcomes and all(o == FOR for o in outcomes) else UNRESOLVED


def pm(v, e):
    return f"{v:+.3f}±{e:.3f}" if np.isfinite(e) else f"{v:+.3f}±?"


def value_of(magnitude):
    return (lambda r: abs(r.mean_u_star)) if magnitude else (lambda r: r.mean_u_star)


def point(r):
    return {"variant": r.variant, "D": float(r.D), "Wo": float(r.Wo), "stiffness": float(r.stiffness),
            "value": float(r.mean_u_star) if "mean_u_star" in r else math.nan, "error": float(r.err)}


def finish(parts):
    """parts: (outcome, text), (outcome, text, rows the comparison read) or (..., rows, numbers of `compare`).
    Returns the verdict, the deciding text and the comparisons: one dict per part with its outcome (FOR / OPEN /
    AGAINST), text, points (the rows it read: variant, D, Wo, stiffness, value, error; empty when a run was
    missing) and, for a difference of means, its numbers per point and paired (`compare`; else empty)."""
    if not parts:
        raise Missing("no runs the rule can use")
    comps = [{"outcome": p[0], "text": p[1], "points": [point(r) for r in (p[2] if len(p) > 2 else [])],
              "numbers": p[3] if len(p) > 3 else {}} for p in parts]
    return verdict([p[0] for p in parts]), "; ".join(p[1] for p in parts), comps
