"""The pacemaker stimulus, measured: the smallest amplitude (at the configured duration) and the shortest
duration (at the configured amplitude) that start a pulse which leaves the pacemaker region, per D, on the
racetrack's own cable; and the peak potential the configured stimulus drives at the pacemaker."""
import math

import numpy as np
import pandas as pd

from solver.config import resolve
from solver.scenes.fhn_cable import make_cable

ESCAPE = 3.0          # a pulse has escaped when v > 0.3 at ESCAPE diffusion lengths √(D·duration) (+ 2 cells)
                      # beyond the pacemaker's edge, where diffusion alone of the stimulus cannot lift v


def _fires(D, fhn, amplitude, duration):
    """(pulse escaped the pacemaker region within one beat, peak v in the pacemaker region)."""
    f = {**fhn, "stimulus": amplitude, "stimulus_duration": duration}
    c = make_cable(D, f, 0.025)
    pm = c.stim_mask > 0
    edge = c.s[pm].max() + ESCAPE * math.sqrt(D * duration) + 2 * c.dx
    probe = np.argmin(np.abs(c.s - min(edge, c.s[-1])))
    peak, fired = 0.0, False
    for _ in range(int(round(c.beat / c.dt))):
        c.step()
        peak = max(peak, float(c.v[pm].max()))
        if c.v[probe] > 0.3:
            fired = True
            if c.t > duration:
                break
    return fired, peak


def _bisect(fires, lo, hi, iterations=12):
    """Smallest x in [lo, hi] with fires(x) (assumed monotone); NaN if hi does not fire."""
    if not fires(hi):
        return math.nan
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if fires(mid) else (mid, hi)
    return hi


def table(D_values, scene=None):
    """Per D: the amplitude and duration thresholds, the configured stimulus' margin over them, and the peak
    pacemaker potential with the configured stimulus (against the travelling pulse's ≈ 0.9–1.0)."""
    fhn = resolve({"scene": {"type": "racetrack", **(scene or {})}})["scene"]["fhn"]
    amp, dur = fhn["stimulus"], fhn["stimulus_duration"]
    rows = []
    for D in D_values:
        a_min = _bisect(lambda a: _fires(D, fhn, a, dur)[0], 0.0, 4 * amp)
        d_min = _bisect(lambda d: _fires(D, fhn, amp, d)[0], 0.0, 4 * dur)
        fired, peak = _fires(D, fhn, amp, dur)
        rows.append({"D": D, "stimulus": amp, "duration": dur, "fires": int(fired), "threshold_amplitude": a_min,
                     "amplitude_margin": amp / a_min if a_min > 0 else math.nan, "threshold_duration": d_min,
                     "duration_margin": dur / d_min if d_min > 0 else math.nan, "peak_v_pacemaker": peak})
    return pd.DataFrame(rows)
