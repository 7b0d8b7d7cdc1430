"""Beat statistics of one racetrack run, computed from its NetCDF file (the solver writes raw time series only).

A changed statistic here re-runs the reduction, never the simulations. `summary(ds)` gives every per-run
number the tables use: the averaging window, the mean U* and its statistical error, waveform extremes, the
FHN state's repeat, the stimulus/wave shares and the resolution measures.

Statistical error of the mean U* (`stat_method` says which applies):
- periodic run (the beat-to-beat change met `scene.beats.tol`): the mean over the final `average` beats and
  the periodicity residual |Ū_last − Ū_prev| (`residual_u_star`); `ci95_u_star` is NaN;
- otherwise (or `statistics: batch`) with >= 10 beats after the transient: every beat after the transient,
  and the 95 % batch-means half-width (`ci95_u_star`); `residual_u_star` is NaN;
- a run that stopped before the periodic state with too few beats for batch means: the decay of its beat means
  (`decay_error`: the distance of the window's mean to the limit they approach, NaN when they do not converge);
- `stat_error_u_star` is whichever applies (the error the tables carry)."""
import json
import math

import numpy as np
from scipy import stats

from solver.scenes.racetrack_stop import per_beat, relative_change

BATCHES = 5


def t975(dof):
    """Two-sided 95 % Student-t quantile."""
    return float(stats.t.ppf(0.975, dof))


def batch_means(x, batches=BATCHES):
    """Mean of the beat means x and its 95 % half-width from `batches` batch means (the earliest beats are
    dropped so that the batches tile the end of the run): t(0.975, batches − 1)·s/√batches. Few, long batches
    are the robust choice for short runs: with 20 beats the measured coverage is 0.96 / 0.93 / 0.88 / 0.80 for
    AR(1) beat means of lag-1 correlation 0 / 0.3 / 0.6 / 0.8 (tests/test_statistics.py). Returns (mean,
    half_width, batch size, batches)."""
    x = np.asarray(x, float)
    nb = min(batches, len(x))
    b = max(1, len(x) // max(nb, 1))
    y = x[len(x) - nb * b:].reshape(nb, b).mean(axis=1) if nb else x
    if len(y) < 2:
        return float(y.mean()), math.nan, b, len(y)
    return float(y.mean()), t975(len(y) - 1) * float(y.std(ddof=1)) / math.sqrt(len(y)), b, len(y)


def complete_beats(t_end, period):
    return int(math.floor(t_end / period + 1e-9))


def window(t, first, n, period):
    """Samples with t in (first T, n T]; everything after t = 0 when the run is shorter than a beat."""
    sel = (t > first * period + 1e-12) & (t <= n * period + 1e-12)
    if n == 0 or not sel.any():
        return t > 0, 0
    return sel, first


def decay_error(means, window):
    """The error of the mean of the last `window` beat means of a run that stopped before the periodic state:
    the beat means taken as geometric, φ_k = φ∞ + A q^k, φ∞ by Aitken's Δ² from the last three, and the error
    the larger of |window mean − φ∞| and the last beat-to-beat change. NaN (unknown: the point stays open) with
    fewer than three beat means or when they do not converge (|q| >= 1)."""
    m = np.asarray(means, float)
    if len(m) < 3:
        return math.nan
    d1, d2 = m[-2] - m[-3], m[-1] - m[-2]
    last = abs(d2)
    if d1 == 0:
        return last
    q = d2 / d1
    if not abs(q) < 1:
        return math.nan
    limit = m[-1] + d2 * q / (1 - q)
    return max(abs(float(np.mean(m[-max(window, 1):])) - limit), last)


def beat_means(t, u, flux, beats, period, t_end):
    """The averaging window, the mean U* and its statistical error (module docstring), extremes, volume."""
    n = complete_beats(t_end, period)
    means = per_beat(t, u, period, n)
    change = relative_change(means[beats["transient"]:], beats["floor"]) if n else math.inf
    periodic = change < beats["tol"]
    after = means[beats["transient"]:] if n > beats["transient"] else means
    ci95 = residual = math.nan
    if (beats["statistics"] == "batch" or not periodic) and len(after) >= 2 * BATCHES:
        _, ci95, b, nb = batch_means(after)
        method, first = f"batch_means (batch {b} beats, {nb} batches)", n - nb * b
    else:
        first = min(max(beats["transient"], n - beats["average"]), max(n - 1, 0))
        residual = abs(means[-1] - means[-2]) if n >= 2 else math.nan
        method = "periodic residual"
        if not periodic:          # still decaying: the window's distance to the limit its beat means approach
            residual, method = decay_error(means[beats["transient"]:], n - first), "decay of the beat means (Aitken)"
    sel, first = window(t, first, n, period)
    us, fs = u[sel], flux[sel]
    keep = (t[sel] / period) % 1.0 > beats["spike"]
    return {"mean_u_star": float(us.mean()) if us.size else math.nan,
            "ci95_u_star": float(ci95), "residual_u_star": float(residual),
            "stat_error_u_star": float(ci95 if math.isfinite(ci95) else residual), "stat_method": method,
            "beats_in_mean": n - first, "beats_used": n, "mean_first_beat": first,
            "std_u_star": float(us.std()) if us.size else math.nan,
            "peak_forward_u_star": float(us.max()) if us.size else math.nan,
            "peak_backward_u_star": float(us.min()) if us.size else math.nan,
            "mean_u_star_no_spike": float(us[keep].mean()) if keep.any() else math.nan,
            "net_volume_per_beat": float(fs.mean() * period) if fs.size else math.nan,
            "beat_mean_u_star": means if n else np.array([math.nan]),
            "last_beat_change": float(change) if math.isfinite(change) else -1.0,
            "periodic_tolerance_met": int(periodic)}


def fhn_repeats(v, w, tol):
    """(max |Δv|, |Δw| between the last two beat starts, 1 if below tol); (-1, 0) with fewer than two beats."""
    if len(v) < 3:                          # t = 0 and at least two completed beats
        return -1.0, 0
    change = float(max(np.abs(v[-1] - v[-2]).max(), np.abs(w[-1] - w[-2]).max()))
    return change, int(change < tol)


def regions(t, diameter, impulse, impulse_pm, peak_stiffness, pm, d, k_station, period, t_end):
    """Stimulus against wave: peak activation potential (k_e/k_m)^¼, the last beat's muscle impulse and the
    occlusion of the pacemaker-region muscles and of the others (the propagated wave), and the pacemaker's
    shares of the impulse and of the occlusion integral ∫ Σ_k max(0, 1 − diameter_k/d) dt over the last beat."""
    out = {}
    peak = (peak_stiffness / k_station) ** 0.25
    n = complete_beats(t_end, period)
    sel = (t > (n - 1) * period + 1e-12) & (t <= n * period + 1e-12) if n >= 1 else t >= 0
    squeeze = np.clip(1 - diameter[sel] / d, 0, None) if sel.any() else np.zeros((1, len(pm)))
    total_imp = impulse[-1] - impulse[-2] if len(impulse) > 1 else math.nan
    pm_imp = impulse_pm[-1] - impulse_pm[-2] if len(impulse) > 1 else math.nan
    for name, m in (("pacemaker", pm), ("wave", ~pm)):
        out[f"peak_v_{name}"] = float(peak[m].max()) if m.any() else 0.0
        out[f"max_occlusion_{name}"] = float(squeeze[:, m].max()) if m.any() else 0.0
    out["muscle_impulse_last_beat_pacemaker"] = float(pm_imp)
    out["muscle_impulse_last_beat_wave"] = float(total_imp - pm_imp)
    out["impulse_share_pacemaker"] = float(pm_imp / total_imp) if total_imp > 0 else math.nan
    tot = squeeze.sum()
    out["occlusion_share_pacemaker"] = float(squeeze[:, pm].sum() / tot) if tot > 0 else math.nan
    return out


def resolution(a, cfg):
    """How well the run resolves its flow: cells across the tube d/h, the largest grid Reynolds number
    max|u|·h/ν (max|u| from the run's largest CFL number) and the Stokes layer √(2ν/ω) in cells."""
    sc, g = cfg["scene"], cfg["grid"]
    h = g["length"] / g["n"]
    nu = float(a["mu"]) / cfg["fluid"]["rho"]
    max_u = float(a["max_cfl"]) * h / float(a["dt"])
    return {"cells_across_tube": sc["diameter"] / h, "max_velocity": max_u, "grid_reynolds_max": max_u * h / nu,
            "stokes_layer_cells": math.sqrt(2 * nu / (2 * math.pi * sc["frequency"])) / h}


def frame(ds, sc, period, first, n):
    """The box frame: the box-mean velocity in U* units (its mean over the averaging window along the tube's
    top section, i.e. −x, and its largest magnitude over the run) and the largest net Lagrangian force."""
    if "box_mean_velocity" not in ds:
        return {}
    t = ds.time.values
    sel, _ = window(t, first, n, period)
    ub = ds.box_mean_velocity.values / (sc["diameter"] * sc["frequency"])
    return {"box_mean_u_star": float(-ub[sel, 0].mean()) if sel.any() else math.nan,
            "box_mean_u_star_max": float(np.hypot(ub[:, 0], ub[:, 1]).max()),
            "net_force_max": float(np.hypot(*ds.net_force.values.T).max())}


def summary(ds):
    """Every derived per-run number of a racetrack run (an open xarray Dataset), as a flat dict."""
    a = ds.attrs
    cfg = json.loads(a["config"])
    sc = cfg["scene"]
    period = 1.0 / sc["frequency"]
    t_end = int(a["steps"]) * float(a["dt"])
    t = ds.time.values
    out = beat_means(t, ds.u_star.values, ds.flux.values, sc["beats"], period, t_end)
    out["means_include_stimulus_spike"] = 1
    out["spike_fraction_excluded_by_no_spike"] = sc["beats"]["spike"]
    occ = ds.occlusion.values
    out["max_occlusion"] = float(occ.max()) if occ.size else 0.0
    out["area_drift"] = float(ds.area_change.values[-1]) if ds.area_change.size else 0.0
    out.update(resolution(a, cfg))
    out.update(frame(ds, sc, period, out["mean_first_beat"], out["beats_used"]))
    change, repeats = fhn_repeats(ds.v_cable.values, ds.w_cable.values, sc["beats"]["fhn_tol"])
    impulse = ds.muscle_impulse.values
    out.update({"fhn_state_change": change, "fhn_periodic": repeats,
                "active_pulses_last": int(ds.active_pulses.values[-1]) if ds.active_pulses.size else 0,
                "muscle_impulse_last_beat": float(np.diff(impulse)[-1]) if len(impulse) > 1 else -1.0})
    out.update(regions(t, ds.diameter.values, impulse, ds.muscle_impulse_pacemaker.values,
                       ds.muscle_peak_stiffness.values, ds.pacemaker_region.values.astype(bool), sc["diameter"],
                       float(a["muscle_node_stiffness_max"]), period, t_end))
    return out


def scalars(d):
    """The scalar entries of a summary (what a table row or a NetCDF attribute can hold)."""
    return {k: v for k, v in d.items() if np.ndim(v) == 0}
