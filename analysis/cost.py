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
# beats a periodic run takes beyond scene.beats.min before it stops: mean 5.6 beats at min 4 over the 55 Wo <= 3
# runs of the default study (2026-12-17); a batch-statistics run always runs to time.t_end
EXTRA_BEATS = 1.6
# peak resident memory of one run: MEMORY_BASE_MB + MEMORY_PER_CELL_B per grid cell, requested with MEMORY_MARGIN;
# measured (Snakemake benchmark max_rss of the resolved tier's runs, 2026-12-17): 236 MB at 40 960 cells (N = 256,
# fitted box), 397 MB at 163 840 (N = 512, fitted box)
MEMORY_BASE_MB, MEMORY_PER_CELL_B, MEMORY_MARGIN = 185.0, 1300.0, 1.5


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


def cells(raw):
    """(cells in x, cells in y) of a raw solver config (grid.height: auto or absent = square)."""
    g = raw.get("grid", {})
    n, length, height = int(g.get("n", 128)), float(g.get("length", 1.0)), g.get("height", "auto")
    return n, n if height in (None, "auto") else int(round(float(height) / (length / n)))


def beat_seconds(raw, table=None):
    """Seconds per beat of one run: the square-box cost at its N, scaled by the cells (ny / nx: the step count
    per beat is set by h, the work per step by the cells), divided by time.dt_scale."""
    nx, ny = cells(raw)
    return seconds_per_beat(nx, table) * ny / nx / float(raw.get("time", {}).get("dt_scale", 1.0))


def run_seconds(raw, table=None):
    """Upper-bound wall seconds of one racetrack run: its maximum beat count (time.t_end) × seconds per beat."""
    return float(raw.get("time", {}).get("t_end", 1.0)) * beat_seconds(raw, table)


def expected_beats(raw):
    """Beats a run is expected to take: time.t_end for batch statistics or a fixed count (beats.min >= t_end),
    else beats.min + EXTRA_BEATS (the default study's mean), at most t_end."""
    t_end = float(raw.get("time", {}).get("t_end", 1.0))
    beats = raw.get("scene", {}).get("beats", {})
    if beats.get("statistics") == "batch":
        return t_end
    return min(t_end, float(beats.get("min", 3)) + EXTRA_BEATS)


def estimate_seconds(raw, table=None):
    """Expected one-core wall seconds of one racetrack run (the budget's unit), whole seconds."""
    return int(math.ceil(expected_beats(raw) * beat_seconds(raw, table)))


def request_minutes(raw, table=None):
    """SLURM runtime request of one run, minutes."""
    return int(MIN_REQUEST_MIN + math.ceil(REQUEST_MARGIN * run_seconds(raw, table) / 60))


def memory_mb(raw):
    """SLURM memory request of one run, MB."""
    nx, ny = cells(raw)
    return int(math.ceil(MEMORY_MARGIN * (MEMORY_BASE_MB + MEMORY_PER_CELL_B * nx * ny / 1e6)))
