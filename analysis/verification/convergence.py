"""Error against run time: refinement in N and dt of the racetrack, and in dx and dt of the FHN cable.
Errors are measured against the finest run and against a Richardson extrapolation of the three finest."""
import json
import math
import time

import numpy as np
import pandas as pd
import xarray as xr

from analysis.runs.beats import summary
from analysis.verification.gci import observed_order
from solver.fhn import Cable, FHNParams, auto_dx

PHASES = 400
MAX_ORDER = 4.0      # an observed order above this (or <= 0) is not trusted for Richardson extrapolation


def last_beat(path):
    """(the run's mean U* (its averaging window: the last beat, or batch means for statistics cases) and 95 %
    half-width, U* on a phase grid over the last beat, wall time without compilation, N, dt, wall seconds per
    beat, threads, the interval's method: 'periodic residual' or 'batch_means ...')."""
    with xr.open_dataset(path) as ds:
        a = {**ds.attrs, **summary(ds)}
        n = int(a["beats_used"])
        t, u = ds.time.values, ds.u_star.values
        sel = (t > n - 1) & (t <= n + 1e-12)
        phase = (np.arange(PHASES) + 0.5) / PHASES
        wave = np.interp(phase, t[sel] - (n - 1), u[sel])
        cfg = json.loads(a["config"])
        wall = float(a["seconds_per_step"]) * int(a["steps"])
        per_beat = float(a["seconds_per_step"]) * round(1.0 / (float(a["dt"]) * cfg["scene"]["frequency"]))
        return ((float(a["mean_u_star"]), float(a["stat_error_u_star"])), wave, wall, cfg["grid"]["n"],
                float(a["dt"]), per_beat, int(cfg["grid"]["threads"]), str(a["stat_method"]))


def richardson(values, levels):
    """Observed order and extrapolated limit from the last three values of a sequence on refinement `levels`
    (grid sizes, or 1/dt: increasing with refinement; any ratios, Celik's q(p) term: analysis.verification.gci).
    Outside the asymptotic range (not monotone and converging, or an order above MAX_ORDER) no extrapolation:
    the finest value stands."""
    if len(values) < 3:
        return math.nan, values[-1]
    (a, b, c), n = values[-3:], [float(x) for x in levels[-3:]]
    p, s = observed_order((a, b, c), n)
    if not (s > 0 and abs(c - b) < abs(b - a) and 0 < p <= MAX_ORDER):
        return math.nan, c
    r = n[2] / n[1]
    return p, c + (c - b) / (r**p - 1)


def table(entries):
    """entries: dicts with case (its label), D, Wo, path ('N' or 'dt'), level, file. Returns the
    work-precision table (one row per run, with the case's D and Wo as columns)."""
    rows = []
    for e in entries:
        (m, ci), wave, wall, n, dt, per_beat, threads, method = last_beat(e["file"])
        rows.append({**{k: v for k, v in e.items() if k != "file"}, "N": n, "dt": dt, "wall_time_s": wall,
                     "seconds_per_beat": per_beat, "threads": threads, "mean_u_star": m, "stat_error_u_star": ci,
                     "stat_method": method, "_wave": wave})
    df = pd.DataFrame(rows)
    out = []
    for (case, path), g in df.groupby(["case", "path"], sort=False):
        g = g.sort_values("level")
        means = list(g.mean_u_star)
        p, ext = richardson(means, list(g.level))
        fine = g.iloc[-1]
        for _, r in g.iterrows():
            l2 = np.linalg.norm(r["_wave"] - fine["_wave"]) / max(np.linalg.norm(fine["_wave"]), 1e-30)
            out.append({"case": case, "D": r["D"], "Wo": r["Wo"], "path": path, "level": r["level"], "N": r["N"], "dt": r["dt"],
                        "wall_time_s": r["wall_time_s"], "seconds_per_beat": r["seconds_per_beat"],
                        "threads": r["threads"], "mean_u_star": r["mean_u_star"], "stat_error_u_star": r["stat_error_u_star"],
                        "stat_method": r["stat_method"], "err_mean_vs_finest": abs(r["mean_u_star"] - fine["mean_u_star"]),
                        "err_mean_vs_richardson": abs(r["mean_u_star"] - ext),
                        "rel_l2_ustar_vs_finest": l2, "observed_order": p, "richardson_mean": ext})
    return pd.DataFrame(out)


def _front_speed(D, dx, dt, t1=20.0, t2=60.0):
    L = 400.0 if D >= 10 else 60.0
    c = Cable(FHNParams(D, stimulus=0.0), L, int(round(L / dx)), (0.0, 0.01), dt)
    c.v[c.s < 5 * math.sqrt(D)] = 1.0
    pos = {}
    t0 = time.perf_counter()
    for target in (t1, t2):
        while c.t < target - 1e-9:
            c.step()
        on = np.nonzero(c.v > 0.5)[0]
        if on.size == 0 or on[-1] >= c.n - 1:      # propagation failure (pinned / decayed) or hit the end
            return math.nan, time.perf_counter() - t0
        i = on[-1]
        pos[target] = c.s[i] + (c.v[i] - 0.5) / (c.v[i] - c.v[i + 1]) * c.dx
    return (pos[t2] - pos[t1]) / (t2 - t1), time.perf_counter() - t0


def fhn_table(D_values, dx_values, dt_values, dt_ref=0.025):
    """Front-speed error against cable spacing (at dt_ref) and step (at dx_ref), with wall times."""
    rows = []
    for D in D_values:
        for path, values in (("dx", sorted(dx_values, reverse=True)), ("dt", sorted(dt_values, reverse=True))):
            speeds = []
            for level, v in enumerate(values):
                dx, dt = (v, dt_ref) if path == "dx" else (auto_dx(D), v)
                s, wall = _front_speed(D, dx, dt)
                speeds.append(s)
                rows.append({"case": f"fhn D={D:g}", "path": path, "level": level, "dx": dx, "dt": dt,
                             "wall_time_s": wall, "front_speed": s})
            ok = [(1.0 / v, x) for v, x in zip(values, speeds) if np.isfinite(x)]     # refinement: 1/dx, 1/dt
            p, ext = richardson([x for _, x in ok], [lv for lv, _ in ok])
            for r in rows[-len(values):]:
                r.update(err_vs_finest=abs(r["front_speed"] - speeds[-1]) / abs(speeds[-1]),
                         err_vs_richardson=abs(r["front_speed"] - ext) / abs(ext), observed_order=p)
    return pd.DataFrame(rows)
