"""Beat statistics of the racetrack: beat-averaged U*, the periodic-state stop rule, the derived means."""
import math

import numpy as np

from ..simulation import Recorder


def per_beat(rec, period, n_beats, key="u_star", exclude_phase=0.0):
    """Mean of `key` over each complete beat k (samples with t in (k T, (k+1) T]); NaN for empty beats."""
    t = np.asarray(rec.t)
    x = np.asarray(rec.data[key], dtype=float)
    out = []
    for k in range(n_beats):
        sel = (t > k * period + 1e-12) & (t <= (k + 1) * period + 1e-12)
        if exclude_phase > 0:
            sel &= (t - k * period) > exclude_phase * period
        out.append(x[sel].mean() if sel.any() else math.nan)
    return np.array(out)


def relative_change(means, floor):
    if len(means) < 2:
        return math.inf
    return abs(means[-1] - means[-2]) / max(abs(means[-1]), floor)


def periodic_stop(sim, rec, beats, period):
    """Stop at the end of a beat once beats >= min and the beat-averaged U* changed by < tol."""
    m = sim.model
    per_beat_steps = int(round(period / sim.dt))
    if m.steps % per_beat_steps:
        return None
    k = int(round(m.t / period))
    if k < max(beats["min"], beats["transient"] + 2):
        return None
    means = per_beat(rec, period, k)[beats["transient"]:]
    change = relative_change(means, beats["floor"])
    if change < beats["tol"]:
        return f"periodic state after {k} beats (beat-to-beat change {change:.3g} < {beats['tol']})"
    return None


T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262, 10: 2.228,
        12: 2.179, 15: 2.131, 20: 2.086, 30: 2.042}


def t975(dof):
    """Two-sided 95 % Student-t quantile (table, the next smaller tabulated dof: conservative)."""
    return T975[max(k for k in T975 if k <= dof)] if dof < 30 else 1.96 + 2.5 / dof


def batch_means(x, batches=5):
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


def beat_means(rec, beats, period, t_end):
    """Derived attributes: the mean U* and its 95 % statistical half-width over a window of whole beats after
    the transient (the stimulus spike included; *_no_spike drop the first `spike` fraction of each beat).

    Window: the final `average` beats when the run met the periodic-state tolerance (half-width = the last
    beat-to-beat change of the beat mean, the periodicity residual); otherwise, or with `statistics: batch`,
    every beat after the transient, with a batch-means interval (autocorrelation-aware)."""
    n = int(math.floor(t_end / period + 1e-9))
    means = per_beat(rec, period, n)
    change = relative_change(means[beats["transient"]:], beats["floor"]) if n else math.inf
    periodic = change < beats["tol"]
    after = means[beats["transient"]:] if n > beats["transient"] else means
    if (beats["statistics"] == "batch" or not periodic) and len(after) >= 2 * 5:
        _, half, b, nb = batch_means(after)
        method, first = f"batch_means (batch {b} beats, {nb} batches)", n - nb * b
    else:
        first = min(max(beats["transient"], n - beats["average"]), max(n - 1, 0))
        half = abs(means[-1] - means[-2]) if n >= 2 else math.nan
        method = "periodic residual" if periodic else "residual (too few beats for batch means)"
    t = np.asarray(rec.t)
    sel = (t > first * period + 1e-12) & (t <= n * period + 1e-12)
    if n == 0 or not sel.any():        # shorter than a beat: everything after t = 0
        sel = t > 0
        first = 0
    u = np.asarray(rec.data["u_star"])[sel]
    flux = np.asarray(rec.data["flux"])[sel]
    phase = (t[sel] / period) % 1.0
    keep = phase > beats["spike"]
    return {"mean_u_star": float(u.mean()) if u.size else math.nan,
            "ci95_u_star": float(half), "stat_method": method,
            "beats_in_mean": n - first,
            "std_u_star": float(u.std()) if u.size else math.nan,
            "peak_forward_u_star": float(u.max()) if u.size else math.nan,
            "peak_backward_u_star": float(u.min()) if u.size else math.nan,
            "mean_u_star_no_spike": float(u[keep].mean()) if keep.any() else math.nan,
            "net_volume_per_beat": float(flux.mean() * period) if flux.size else math.nan,
            "beats_used": n, "mean_first_beat": first, "beat_mean_u_star": means if n else np.array([math.nan]),
            "last_beat_change": float(change) if math.isfinite(change) else -1.0,
            "periodic_tolerance_met": int(periodic),
            "means_include_stimulus_spike": 1, "spike_fraction_excluded_by_no_spike": beats["spike"]}


class BeatRecorder(Recorder):
    """Samples at the start of every beat: `every` = steps per beat, read from the model's dt once it is set."""

    def __init__(self, model, period, sample, meta, dim="beat_time"):
        super().__init__(dim, 1, sample, meta)
        self._model, self._period = model, period

    @property
    def every(self):
        dt = self._model.dt
        return max(1, int(round(self._period / dt))) if dt else 1

    @every.setter
    def every(self, value):
        pass


def active_pulses(v, threshold=0.3):
    """Number of separate regions of the cable with v > threshold."""
    on = np.asarray(v) > threshold
    return int(on[0]) + int(np.count_nonzero(on[1:] & ~on[:-1]))


def fhn_repeats(rec, tol):
    """(max |Δv|, |Δw| between the last two beat starts, 1 if below tol) from a BeatRecorder; (-1, 0) if fewer
    than two beat starts were recorded."""
    if len(rec.t) < 3:                          # t = 0 and at least two completed beats
        return -1.0, 0
    v, w = np.asarray(rec.data["v_cable"]), np.asarray(rec.data["w_cable"])
    change = float(max(np.abs(v[-1] - v[-2]).max(), np.abs(w[-1] - w[-2]).max()))
    return change, int(change < tol)
