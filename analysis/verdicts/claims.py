"""The paper's claims as rules on the results table -> computed verdicts with the numbers that decided them.

`evaluate(df)` takes the table of results/tables/mean_velocity.csv (one row per run) and returns one row per
claim: claim, statement (the paper's claim, with where it is said), rule (how it is decided, with thresholds),
verdict ("supported" / "contradicted" / "unresolved") and deciding (the per-Wo / per-D numbers). `markdown(x)`
renders that as a markdown table (x: the verdict table or the results table).

Rows: the finest N per (variant, D, Wo, stiffness); variant "base" and stiffness 1 unless a claim says
otherwise (no `variant` column: all rows base; no `stiffness` column: all rows stiffness 1). The error of a
mean is `error_u_star` (else resolution_error + stat_error_u_star, else unknown). A comparison of two means is
decided when the difference exceeds the summed errors (at the resolved tier, where `evaluate(paired=...)` is
given the tier's runs: when their paired difference exceeds its own error, analysis/tier/paired.py); within them, with an unknown (NaN) error, or with a
point whose `reproducible` == 0 it is open. Quantities without an error estimate (spectral fraction, backflow
fraction) are decided only beyond a stated factor. A claim made per Wo (or per D) is contradicted if any Wo is
decidedly against, supported if all are decidedly for, else unresolved.
"""
from itertools import combinations

import numpy as np
import pandas as pd

from analysis.verdicts.outcomes import (AGAINST, CONTRADICTED, FOR, OPEN, PAIRED, SUPPORTED, UNRESOLVED,  # noqa: F401
                                        WORD, Missing, blocked, compare, decide, decide_ratio, finish, pm,
                                        prepare, present_wos, row, select, value_of)

D_PERISTALTIC, D_DSP = 100.0, 0.1      # the paper's two extreme regimes
LITTLE_FRACTION = 0.25                 # (b) "little flow": |U*(0.1)| < this x |U*(100)| at the same Wo
PEAK_WO, PEAK_WO_FACTOR = 0.8, 1.5     # (c) "Wo ~ 0.8": Wo within a factor 1.5 of 0.8 (0.53 ... 1.2)
WO_MAX = 30.0                          # (c) "up to Wo = 30"
GAIN_FRACTION = 0.25                   # (d) a gain from stiffening is "considerable" above this x |U*(100)|
LINEAR_TOLERANCE = 0.1                 # (d) linear: every |residual| + error < this x the fitted change
HF_RATIO = 2.0                         # (e) "many more" high-frequency oscillation: a factor 2 either way
BACKFLOW_PRESENT, BACKFLOW_ABSENT = 0.05, 0.01   # (g) backflow fraction: present above, absent below
BACKFLOW_RATIO = 1.25                  # (g) "less backflow": smaller by this factor (larger by it: against)
WO_D_SWEEP_FIGS = (0.1, 1.0, 10.0)     # Wo of the paper's D = 0.1 / D = 100 time-series figures
WO_DIFF_FIGS = (0.1, 10.0)             # Wo of the paper's figure comparing D (Fig. HT_Electro_Wo_diff)
PEAKS = {"forward_peaks": {0.1: 2, 10.0: 1}, "backward_peaks": {0.1: 1, 10.0: 2}}   # (f)


def claim_a(t, magnitude):
    val, lab = value_of(magnitude), "|U*|" if magnitude else "U*"
    parts = []
    for Wo in sorted(select(t).Wo.unique()):
        g = select(t, Wo=Wo)
        top, others = g[np.isclose(g.D, D_PERISTALTIC)], g[~np.isclose(g.D, D_PERISTALTIC)]
        if top.empty or others.empty:
            continue
        a = top.iloc[0]
        res = [(*compare([(a, 1.0, magnitude), (b, -1.0, magnitude)], blocked(a, b)), b)
               for _, b in others.iterrows()]
        o, why, nums, b = min(res, key=lambda x: (x[0], -val(x[3])))   # the worst case decides; ties: largest other
        parts.append((o, f"Wo={Wo:g}: {lab}(100)={pm(val(a), a.err)} vs {'best other ' if o == FOR else ''}"
                         f"D={b.D:g} {pm(val(b), b.err)} [{why}]", [a, b], nums))
    return finish(parts)


def claim_b(t):
    parts = []
    for Wo in sorted(select(t).Wo.unique()):
        lo, hi = row(t, D_DSP, Wo), row(t, D_PERISTALTIC, Wo)
        if lo is None or hi is None:
            continue
        o, why, nums = compare([(hi, LITTLE_FRACTION, True), (lo, -1.0, True)], blocked(lo, hi))
        parts.append((o, f"Wo={Wo:g}: |U*(0.1)|={pm(abs(lo.mean_u_star), lo.err)} vs {LITTLE_FRACTION:g}|U*(100)|="
                         f"{pm(LITTLE_FRACTION * abs(hi.mean_u_star), LITTLE_FRACTION * hi.err)} [{why}]", [lo, hi],
                      nums))
    return finish(parts)


def claim_c(t, magnitude):
    val = value_of(magnitude)
    g = select(t, D=D_PERISTALTIC)
    g = g[g.Wo <= WO_MAX * (1 + 1e-9)]
    near = (g.Wo >= PEAK_WO / PEAK_WO_FACTOR) & (g.Wo <= PEAK_WO * PEAK_WO_FACTOR)
    if not near.any():
        raise Missing(f"no D=100 run with Wo in [{PEAK_WO / PEAK_WO_FACTOR:.2g}, {PEAK_WO * PEAK_WO_FACTOR:.2g}]")
    p = max((r for _, r in g[near].iterrows()), key=val)
    parts = [(compare([(p, 1.0, magnitude), (r, -1.0, magnitude)], blocked(p, r)), r)
             for _, r in g[~near].iterrows()]
    parts = [(o, f"Wo={r.Wo:g}: {pm(val(r), r.err)} [{why}]", [p, r], nums) for (o, why, nums), r in parts]
    v, text, comps = finish(parts)
    return v, f"peak near {PEAK_WO:g}: Wo={p.Wo:g} {pm(val(p), p.err)}; " + text, comps


def _sweep(t, variant):
    sw = t[(t.variant == variant) & ~np.isclose(t.stiffness, 1.0)]
    if sw.empty:
        raise Missing(f"no {variant} stiffness-sweep rows")
    for (D, Wo), g in sw.groupby(["D", "Wo"]):
        ref = row(t, D, Wo, 1.0, variant)
        yield D, Wo, g.sort_values("stiffness"), ref if ref is not None else row(t, D, Wo)


def claim_d_gain(t, variant, magnitude):
    val, parts = value_of(magnitude), []
    for D, Wo, g, ref in _sweep(t, variant):
        peri, up = row(t, D_PERISTALTIC, Wo), g[g.stiffness > 1]
        if ref is None or peri is None or up.empty:
            parts.append((OPEN, f"D={D:g}: no stiffness-1, D=100 or stiffness > 1 run at Wo={Wo:g}"))
            continue
        thr, e_thr = GAIN_FRACTION * abs(peri.mean_u_star), GAIN_FRACTION * peri.err
        res = [(*compare([(peri, GAIN_FRACTION, True), (r, -1.0, magnitude), (ref, 1.0, magnitude)],
                          blocked(r, ref, peri)), r) for _, r in up.iterrows()]
        o, why, nums, r = min(res, key=lambda x: (x[0], -val(x[3])))
        parts.append((o, f"D={D:g} Wo={Wo:g}: gain at s={r.stiffness:g} "
                         f"{pm(val(r) - val(ref), r.err + ref.err)} vs {GAIN_FRACTION:g}|U*(100)|={pm(thr, e_thr)}"
                         f" [{why}]", [r, ref, peri], nums))
    return finish(parts)


def _line_misfit(x, y, e):
    """Weighted Chebyshev line fit: (z, a, b) with z = min over lines max |y - a - b x| / e (x sorted, distinct).

    z > 1: no straight line passes within every error bar. The optimum is attained on a 3-point reference where
    the residuals alternate in sign (the exchange theorem), so the largest 3-point optimum is the global one."""
    best = (0.0, float(np.mean(y)), 0.0)
    for i, j, k in combinations(range(len(x)), 3):
        m = np.array([[1, x[i], e[i]], [1, x[j], -e[j]], [1, x[k], e[k]]])
        a, b, z = np.linalg.solve(m, [y[i], y[j], y[k]])
        best = max(best, (abs(z), a, b))
    return best


def claim_d_nonlinear(t, variant):
    parts = []
    for D, Wo, g, ref in _sweep(t, variant):
        pts = (pd.concat([g, ref.to_frame().T]) if ref is not None else g).sort_values("stiffness")
        x, y = np.log(pts.stiffness.astype(float).values), pts.mean_u_star.astype(float).values
        e = pts.err.astype(float).values
        ok = (pts.rep != 0).values & np.isfinite(e)
        if ok.sum() < 3:
            parts.append((OPEN, f"D={D:g} Wo={Wo:g}: fewer than 3 stiffness values with a known error"))
            continue
        z, a, b = _line_misfit(x[ok], y[ok], np.maximum(e[ok], 1e-12))
        dev, change = np.abs(y - a - b * x) + e, abs(b) * (x.max() - x.min())
        if z > 1:
            o, why = FOR, "no line within the errors"
        elif ok.all() and dev.max() < LINEAR_TOLERANCE * change:
            o, why = AGAINST, f"linear: max(|residual| + error) < {LINEAR_TOLERANCE:g} x change"
        else:
            o, why = OPEN, "a line fits within the errors" if ok.all() else "error unknown or not reproducible"
        parts.append((o, f"D={D:g} Wo={Wo:g}: best line misses by {z:.2f} x the errors; max(|residual| + "
                         f"error)={dev.max():.3f}, fitted change {change:.3f} [{why}]",
                      [r for _, r in pts.iterrows()]))
    return finish(parts)


def _more(t, col, d_more, d_less, factor, wos, name):
    """Per Wo: col(d_more) > factor x col(d_less) -> for, col(d_more) x factor < col(d_less) -> against."""
    parts = []
    for Wo in present_wos(t, wos):
        hi, lo = row(t, d_more, Wo), row(t, d_less, Wo)
        if hi is None or lo is None:
            parts.append((OPEN, f"Wo={Wo:g}: run missing"))
            continue
        o, why = decide_ratio(hi[col], lo[col], factor, blocked(hi, lo))
        parts.append((o, f"Wo={Wo:g}: {name}({d_more:g})={hi[col]:.3g} vs {name}({d_less:g})={lo[col]:.3g} [{why}]",
                      [hi, lo]))
    return finish(parts)


def claim_f(t, col):
    parts = []
    for Wo in present_wos(t, list(PEAKS[col])):
        want = PEAKS[col][Wo]
        r = row(t, D_PERISTALTIC, Wo)
        why = "run missing" if r is None else blocked(r) or (None if np.isfinite(r[col]) else "value missing")
        o = OPEN if why else FOR if int(r[col]) == want else AGAINST
        parts.append((o, f"Wo={Wo:g}: " + (why or f"{int(r[col])} peak(s), paper {want} [{WORD[o]}]"),
                      [] if r is None else [r]))
    return finish(parts)


def claim_g_remains(t):
    parts = []
    for Wo in present_wos(t, WO_DIFF_FIGS):
        r = row(t, D_PERISTALTIC, Wo)
        bf = np.nan if r is None else float(r.backflow_fraction)
        why = "run missing" if r is None else blocked(r) or (None if np.isfinite(bf) else "value missing")
        o = OPEN if why else FOR if bf >= BACKFLOW_PRESENT else AGAINST if bf < BACKFLOW_ABSENT else OPEN
        parts.append((o, f"Wo={Wo:g}: backflow(100)={bf:.3g} [{why or WORD.get(o, 'between thresholds')}]",
                      [] if r is None else [r]))
    return finish(parts)


MEAN = ["D", "Wo", "mean_u_star"]
A = ("D = 100 gives the most bulk flow at every Wo (Results: 'the most bulk flow is produced when D=100' at Wo = 0.1 "
     "and 10; Discussion: 'This result was consistent for the range of Wo considered')")
C = ("D = 100: maximum around Wo ~ 0.8, more flow than every higher Wo up to 30 (Results: 'highest bulk flow "
     "rates ... D=100 for Wo~0.8'; Discussion: 'with a maximum around Wo~0.8 than for higher Wo, up to Wo=30')")
D_GAIN = ("no considerable gain from stiffening the tube (Results: 'not a considerable amount of more bulk flow was "
          "produced from increasing these stiffness coefficients')")
D_NL = ("the flow depends non-linearly on stiffness (Results: 'a non-linear relationships between flow speed ... "
        "and stiffness'; Discussion: 'we found a non-linear relationship between flow rates and stiffness')")


def _claims():
    cmp_ = ("differences beyond the summed errors decide (reproducible = 0 or unknown error: open); per Wo: any "
            "against -> contradicted, all for -> supported")
    out = [("a-signed", A, "signed mean U*(D=100) > mean U* of every other D at each Wo (stiffness 1); " + cmp_,
            MEAN, lambda t: claim_a(t, False)),
           ("a-magnitude", A, "|mean U*(D=100)| > |mean U*| of every other D at each Wo; " + cmp_,
            MEAN, lambda t: claim_a(t, True)),
           ("b", "D = 0.1 gives little bulk flow at any Wo (Results: 'when D=0.1 there is not significant bulk flow "
                 "produced regardless of Wo'; Discussion: 'more negligible amounts')",
            f"|U*(0.1)| < {LITTLE_FRACTION:g} |U*(100)| at each Wo, error e(0.1) + {LITTLE_FRACTION:g} e(100); " + cmp_,
            MEAN, claim_b)]
    for m, name in ((False, "signed"), (True, "magnitude")):
        out.append((f"c-{name}", C, f"{name} mean U*(100) at the largest value among Wo in "
                    f"[{PEAK_WO / PEAK_WO_FACTOR:.2g}, {PEAK_WO * PEAK_WO_FACTOR:.2g}] > its value at every other "
                    f"Wo <= {WO_MAX:g}; " + cmp_,
                    MEAN, lambda t, m=m: claim_c(t, m)))
    for v in ("base", "fixed_occlusion"):
        for m, name in ((False, "signed"), (True, "magnitude")):
            out.append((f"d-gain-{name}:{v}", D_GAIN, f"{v} stiffness sweep, each D: {name} U*(s) - U*(1) < "
                        f"{GAIN_FRACTION:g} |U*(D=100, same Wo)| for every stiffness s > 1 (the paper only increased "
                        "stiffness); " + cmp_.replace("per Wo", "per D"),
                        MEAN + ["stiffness"], lambda t, v=v, m=m: claim_d_gain(t, v, m)))
        out.append((f"d-nonlinear:{v}", D_NL, f"{v} stiffness sweep, each D, all s: line U* = a + b ln s; "
                    "supported if no line passes within every point's error (weighted minimax fit), contradicted "
                    f"if the best line has every |residual| + error < {LINEAR_TOLERANCE:g} x the fitted change over "
                    "the sweep; per D aggregated",
                    MEAN + ["stiffness"], lambda t, v=v: claim_d_nonlinear(t, v)))
    out += [("e", "D = 0.1 waveforms carry more high-frequency oscillation than D = 100 (Results: 'the wave-form "
                  "produced for D=0.1 undergoes many more high frequency oscillations as compared to ... D=100')",
             f"hf_power_fraction(0.1) > {HF_RATIO:g} x hf(100) at each Wo of the paper's figures "
             f"{WO_D_SWEEP_FIGS}; below 1/{HF_RATIO:g} x: against; no error estimate, so between: open",
             ["D", "Wo", "hf_power_fraction"],
             lambda t: _more(t, "hf_power_fraction", D_DSP, D_PERISTALTIC, HF_RATIO, WO_D_SWEEP_FIGS, "hf"))]
    fw = ("D = 100 waveform: 'a single peak for the case when Wo=10 and a dual peaks for Wo=0.1 for the forward "
          "flow; however, in the backflow, the situation is reversed, where a dual-peak is observed for Wo=10 and a "
          "single peak for Wo=0.1' (Results)")
    out += [("f-forward", fw, "forward_peaks(D=100) at Wo: " + str(PEAKS["forward_peaks"]) + " (phase-averaged beat)",
             ["D", "Wo", "forward_peaks"], lambda t: claim_f(t, "forward_peaks")),
            ("f-backward", fw, "backward_peaks(D=100) at Wo: " + str(PEAKS["backward_peaks"]) + " (the reversal)",
             ["D", "Wo", "backward_peaks"], lambda t: claim_f(t, "backward_peaks")),
            ("g-remains", "backflow remains at D = 100 (Results: 'There is still backflow in the D=100 case')",
             f"backflow_fraction(100) >= {BACKFLOW_PRESENT:g} at Wo {WO_DIFF_FIGS} (below {BACKFLOW_ABSENT:g}: "
             "against; between: open)", ["D", "Wo", "backflow_fraction"], claim_g_remains),
            ("g-less-at-D10", "less backflow at D = 10 than at D = 100 (Results, same sentence: '... and less "
                              "overall backflow in the D=10 case')",
             f"backflow_fraction(100) > {BACKFLOW_RATIO:g} x backflow(10) at Wo {WO_DIFF_FIGS}; "
             f"backflow(10) > {BACKFLOW_RATIO:g} x backflow(100): against; between: open",
             ["D", "Wo", "backflow_fraction"],
             lambda t: _more(t, "backflow_fraction", D_PERISTALTIC, 10.0, BACKFLOW_RATIO, WO_DIFF_FIGS, "backflow"))]
    return out


def evaluate(df, paired=None):
    """Verdict per claim for a results table (one row per run, columns of mean_velocity.csv).

    paired: None, or a callable terms -> paired estimate (analysis.tier.paired.provider: the resolved tier's
    runs, which share grid and sub-grid offset). Given one, a claim comparing means decides on the paired
    difference where it covers the points, and says both numbers; else on the per-point errors summed.

    Returns a DataFrame with columns claim, statement, rule, verdict, deciding, comparisons. A claim whose
    columns or runs are missing is "unresolved" and its `deciding` says what is missing (comparisons: empty).
    `comparisons` holds the data behind `deciding` (`finish`): what decided, and which runs would decide
    what is open, are read from it, never from the text."""
    t, rows = prepare(df), []
    token = PAIRED.set(paired)
    try:
        for cid, statement, rule, needs, fn in _claims():
            rows.append(_one(df, t, cid, statement, rule, needs, fn))
    finally:
        PAIRED.reset(token)
    return pd.DataFrame(rows, columns=["claim", "statement", "rule", "verdict", "deciding", "comparisons"])


def _one(df, t, cid, statement, rule, needs, fn):
    """One claim's row of `evaluate`: its rule run on the prepared table t, or unresolved with what is missing."""
    miss = [c for c in needs if c not in df.columns]
    try:
        if miss:
            raise Missing("missing column " + ", ".join(miss))
        v, deciding, comps = fn(t)
    except Missing as exc:
        v, deciding, comps = UNRESOLVED, str(exc), []
    return {"claim": cid, "statement": statement, "rule": rule, "verdict": v, "deciding": deciding,
            "comparisons": comps}


def markdown(df):
    """Markdown table of `evaluate(df)` (pass either the verdict table or the results table)."""
    v = df if "verdict" in df.columns else evaluate(df)
    cols = ["claim", "statement", "rule", "verdict", "deciding"]
    esc = lambda s: str(s).replace("|", "\\|").replace("\n", " ")
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    return "\n".join(lines + ["| " + " | ".join(esc(r[c]) for c in cols) + " |" for _, r in v.iterrows()])
