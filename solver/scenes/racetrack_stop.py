"""The racetrack's stop rule (stop at the end of a beat once the beat-averaged U* repeats) and its beat-start
recorder. Only what the stop rule needs lives here; every statistic of a finished run is in analysis/runs/beats.py."""
import math

import numpy as np

from ..simulation import Recorder


def per_beat(t, x, period, n_beats, exclude_phase=0.0):
    """Mean of x over each complete beat k (samples with t in (k T, (k+1) T]); NaN for empty beats."""
    t, x = np.asarray(t), np.asarray(x, dtype=float)
    out = []
    for k in range(n_beats):
        sel = (t > k * period + 1e-12) & (t <= (k + 1) * period + 1e-12)
        if exclude_phase > 0:
            sel &= (t - k * period) > exclude_phase * period
        out.append(x[sel].mean() if sel.any() else math.nan)
    return np.array(out)


def relative_change(means, floor):
    """|Ū_last − Ū_prev| / max(|Ū_last|, floor); inf with fewer than two beats."""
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
    means = per_beat(rec.t, rec.data["u_star"], period, k)[beats["transient"]:]
    change = relative_change(means, beats["floor"])
    if change < beats["tol"]:
        return f"periodic state after {k} beats (beat-to-beat change {change:.3g} < {beats['tol']})"
    return None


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
