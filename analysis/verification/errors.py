"""The error of every tabulated mean: the resolution error of the nearest convergence case, the statistical
95 % interval of the run, and the agreement of two realisations where there are two."""
import math
import os

import numpy as np
import pandas as pd


def case_errors(conv, n_default):
    """Per convergence case (D, Wo): resolution error of the mean U* at the default N and dt, the sum of the N
    path's and the dt path's |mean − Richardson limit| (the finest run when no order could be observed).
    Where the levels are statistical estimates (batch means of a non-periodic flow: stat_method 'batch...'),
    the difference of two means is itself uncertain, so its 95 % half-width √(c_N² + c_ref²) is added (an
    upper bound at 95 %, not the measured difference alone, which may be small by chance)."""
    out = []
    for case, g in conv.groupby("case", sort=False):
        n_row = g[(g.path == "N") & (g.N == n_default)]
        dt_row = g[(g.path == "dt") & (g.level == 1.0)]
        if not len(n_row):
            continue
        e = float(n_row.err_mean_vs_richardson.iloc[0])
        finer = g[(g.path == "N") & (g.N > n_default)].sort_values("N")
        coarser = g[(g.path == "N") & (g.N < n_default)].sort_values("N")
        ref = finer.iloc[-1] if len(finer) else (coarser.iloc[-1] if len(coarser) else None)
        if not len(finer):               # the default N is the finest level: the next coarser one bounds it
            e = abs(float(n_row.mean_u_star.iloc[0]) - float(ref.mean_u_star)) if ref is not None else math.nan
        if ref is not None and _statistical(n_row.iloc[0]) and _statistical(ref):
            e += math.hypot(float(n_row.stat_error_u_star.iloc[0]), float(ref.stat_error_u_star))
        e += float(dt_row.err_mean_vs_richardson.iloc[0]) if len(dt_row) else 0.0
        levels = sorted(g[g.path == "N"].N)
        out.append({"D": float(g.D.iloc[0]), "Wo": float(g.Wo.iloc[0]), "case": case, "error": e,
                    "levels": "N=" + "/".join(map(str, levels))})
    return pd.DataFrame(out)


def _statistical(row):
    return str(row.get("stat_method", "")).startswith("batch")


def dt_errors(conv):
    """Per convergence case (D, Wo): the dt path's error of the mean U* at the auto dt (|mean − Richardson
    limit| of the dt refinement at the default N; NaN without a dt path)."""
    rows = []
    for case, g in conv.groupby("case", sort=False):
        dt_row = g[(g.path == "dt") & (g.level == 1.0)]
        rows.append({"D": float(g.D.iloc[0]), "Wo": float(g.Wo.iloc[0]), "case": case,
                     "error": float(dt_row.err_mean_vs_richardson.iloc[0]) if len(dt_row) else math.nan})
    return pd.DataFrame(rows)


def resolution_error(D, Wo, cases):
    """(error, case) for a point: the cases with the smallest Wo >= the point's Wo (the flow is harder to resolve
    at higher Wo: thinner Stokes layer, larger grid Reynolds number, so a case at higher Wo bounds it), among
    those the nearest D (in log D). NaN when the point's Wo is above every case's."""
    ok = cases[cases.Wo >= Wo * (1 - 1e-9)] if len(cases) else cases
    if not len(ok):
        return math.nan, "none (Wo above every convergence case)"
    ok = ok[ok.Wo == ok.Wo.min()]
    best = ok.iloc[int(np.argmin(np.abs(np.log(ok.D.values) - math.log(D))))]
    return float(best.error), best.case


def with_fine(conv, fine):
    """The convergence table with the N path of every case in `fine` (the opt-in N = 512 table) replaced by the
    longer sequence there, so the errors use the finest data available."""
    if fine is None or not len(fine):
        return conv
    fine = fine.assign(path="N")
    keep = conv[~((conv.path == "N") & conv.case.isin(set(fine.case)))]
    return pd.concat([keep, fine[[c for c in fine.columns if c in conv.columns]]], ignore_index=True)


def load_convergence(convergence_csv=None, fine_csv=None):
    """The convergence table (None without one), with the opt-in N = 512 table folded in when given."""
    if not convergence_csv or not os.path.exists(convergence_csv):
        return None
    conv = pd.read_csv(convergence_csv)
    return with_fine(conv, pd.read_csv(fine_csv)) if fine_csv and os.path.exists(fine_csv) else conv


def attach(df, conv=None, n_default=128):
    """Add resolution_error, resolution_case, error_u_star (= resolution_error + stat_error_u_star) and, where the
    table has a replicate, reproducible: 1 if the two 95 % intervals overlap, 0 if not, -1 with one realisation
    (or an interval unknown)."""
    df = df.copy()
    cases = case_errors(conv, n_default) if conv is not None and len(conv) else pd.DataFrame()
    res = [resolution_error(r.D, r.Wo, cases) if len(cases) else (math.nan, "none (no convergence study)")
           for r in df.itertuples()]
    df["resolution_error"] = [e for e, _ in res]
    df["resolution_case"] = [c for _, c in res]
    df["error_u_star"] = df.resolution_error + df.stat_error_u_star
    if "replicate_mean_u_star" in df:
        gap = (df.mean_u_star - df.replicate_mean_u_star).abs()
        known = df[["mean_u_star", "stat_error_u_star", "replicate_mean_u_star", "replicate_stat_error_u_star"]].notna().all(axis=1)
        df["reproducible"] = np.where(known, (gap <= df.stat_error_u_star + df.replicate_stat_error_u_star).astype(int), -1)
    else:
        df["reproducible"] = -1
    return df
