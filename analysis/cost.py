"""The cost model: wall seconds per beat of one racetrack run against the grid size N, measured, and the
runtime requests derived from it. The one source of every cost constant of the workflow.

SECONDS_PER_BEAT holds the medians measured by

    python -m solver.bench --sizes 64 128 256 512 --threads 1 --schemes ab3

(the default racetrack, D = 100, Wo = 1, `dt: auto`, one core, ab3; steps per beat × ms per step). Between and
beyond the measured sizes the cost is interpolated linearly in log N – log cost. The step count per beat is set
by the structure's explicit limit (it grows with N), so the cost grows faster than N²: 64 → 512 is ×700.
Runs at stiffer or more viscous settings take more steps per beat; REQUEST_MARGIN covers that and a busy
machine in a runtime request."""
import math

import numpy as np

SECONDS_PER_BEAT = {64: 0.99, 128: 4.04, 256: 33.09, 512: 706.58}
MEASURED_WITH = "python -m solver.bench --sizes 64 128 256 512 --threads 1 --schemes ab3"
REQUEST_MARGIN = 3.0          # runtime request = margin × estimate (+ MIN_REQUEST_MIN)
MIN_REQUEST_MIN = 10


def seconds_per_beat(n, table=None):
    """Estimated wall seconds per beat at grid size n (log-log interpolation of the measured table)."""
    table = table or SECONDS_PER_BEAT
    ns = np.array(sorted(table), float)
    cs = np.array([table[k] for k in sorted(table)], float)
    x = math.log(n)
    lx, ly = np.log(ns), np.log(cs)
    if x <= lx[0]:
        k = 0
    elif x >= lx[-1]:
        k = len(lx) - 2
    else:
        k = int(np.searchsorted(lx, x) - 1)
    slope = (ly[k + 1] - ly[k]) / (lx[k + 1] - lx[k])
    return float(math.exp(ly[k] + slope * (x - lx[k])))


def run_seconds(raw, table=None):
    """Upper-bound wall seconds of one racetrack run: its maximum beat count (time.t_end) × seconds per beat,
    divided by time.dt_scale (a refined step)."""
    n = raw.get("grid", {}).get("n", 128)
    beats = float(raw.get("time", {}).get("t_end", 1.0))
    return beats * seconds_per_beat(n, table) / float(raw.get("time", {}).get("dt_scale", 1.0))


def request_minutes(raw, table=None):
    """SLURM runtime request of one run, minutes."""
    return int(MIN_REQUEST_MIN + math.ceil(REQUEST_MARGIN * run_seconds(raw, table) / 60))
