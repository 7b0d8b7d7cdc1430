"""The four phases of a beat that the paper's schematic draws, chosen from the data (the action potential at
the muscle stations), not at fixed times:

- `rest`: the least total activation Σ max(v, 0)⁴ over the stations (the tube relaxed);
- `firing`: the largest activation of the pacemaker-region stations (the pacemaker contracts the tube);
- `mid-tube`: the first time after the firing that the front of the newest pulse (the far end of the excited
  stretch, v > THRESHOLD, nearest the pacemaker) reaches half of its farthest reach in the beat, and at least
  the end of the pacemaker region;
- `far end`: the time of that farthest reach (the far end of the section when the pulse gets there, where it
  stops otherwise): the wave arriving or dying out, the tube behind it relaxing.

Station positions are fractions of the flexible section from its pacemaker end."""
import numpy as np

THRESHOLD = 0.5
NAMES = ("rest", "firing", "mid-tube", "far end")


def front(v, s, threshold=THRESHOLD):
    """Front of the newest pulse per time: the far end of the excited stretch (v > threshold) nearest the
    pacemaker end (NaN where no station is excited). An older pulse further along does not count."""
    on = v > threshold
    out = np.full(len(v), np.nan)
    for i, row in enumerate(on):
        first = np.argmax(row)
        if row[first]:
            off = np.nonzero(~row[first:])[0]
            out[i] = s[first + off[0] - 1] if off.size else s[-1]
    return out


def choose(t, v, s, pacemaker, period, beat=None):
    """{phase: time} in beat `beat` (0-based: t in [beat T, (beat + 1) T]; None: every sample given) from the
    station potentials v(t, station) sampled at times t; also the front position at each chosen time and its
    farthest reach."""
    k = beat
    sel = np.ones(len(t), bool) if k is None else (t >= k * period - 1e-12) & (t <= (k + 1) * period + 1e-12)
    tt, vv = t[sel], v[sel]
    act = np.clip(vv, 0, None) ** 4
    f = front(vv, s)
    pm_end = s[pacemaker].max() if pacemaker.any() else 0.0
    i_fire = int(np.argmax(act[:, pacemaker].sum(axis=1))) if pacemaker.any() else int(np.argmax(act.sum(axis=1)))
    after = np.nan_to_num(f, nan=-1.0)
    after[:i_fire] = -1.0                                 # the pulse of this beat: from its firing on
    reach = float(max(after.max(), 0.0))
    i_far = int(np.argmax(after)) if after.max() >= 0 else i_fire
    half = max(0.5 * reach, min(pm_end, reach))
    later = np.nonzero(after >= half - 1e-12)[0]
    i_mid = int(later[0]) if later.size else i_fire
    times = {"rest": float(tt[int(np.argmin(act.sum(axis=1)))]), "firing": float(tt[i_fire]),
             "mid-tube": float(tt[i_mid]), "far end": float(tt[i_far])}
    fronts = {p: float(np.nan_to_num(f, nan=0.0)[np.argmin(np.abs(tt - times[p]))]) for p in times}
    return {"times": times, "front": fronts, "reach": float(reach), "beat": k}
