"""The cost model: wall seconds per beat of one racetrack run against the grid size N, measured, and the
runtime requests derived from it. The one source of every cost constant of the workflow; every solver default
it needs (grid.n, time.t_end, scene.frequency, scene.beats.min, ...) is read from the solver's schema.

SECONDS_PER_BEAT holds the medians measured by

    python -m solver.bench --sizes 64 128 256 512 --threads 1 --schemes ab3

(the default racetrack, D = 100, Wo = 1, f = 1, `dt: auto`, one core, ab3; steps per beat × ms per step). Between
and beyond the measured sizes the cost is interpolated linearly in log N – log cost. The step count per beat is
set by the structure's explicit limit (it grows with N), so the cost grows faster than N²: 64 → 512 is ×700.
That limit does not depend on the beat frequency f, so a run at f takes 1/f of the f = 1 seconds per beat and
its time.t_end (a time) holds t_end · f beats. Runs at stiffer or more viscous settings take more steps per beat;
REQUEST_MARGIN covers that and a busy machine in a runtime request."""
import math

import numpy as np

from analysis.study.grid import deep_merge
from solver.config import COMMON
from solver.grid import y_cells
from solver.scenes import SCENES
from solver.schema import defaults

SECONDS_PER_BEAT = {64: 0.99, 128: 4.04, 256: 33.09, 512: 706.58}
REQUEST_MARGIN = 3.0          # runtime request = margin × estimate (+ MIN_REQUEST_MIN)
MIN_REQUEST_MIN = 10
# beats a periodic run takes beyond scene.beats.min before it stops: mean 5.6 beats at min 4 over the 55 Wo <= 3
# runs of the default study (2026-12-17); a batch-statistics run always runs to time.t_end
EXTRA_BEATS = 1.6
# steps per beat grow as stiffness^STIFF_EXPONENT above stiffness 1 with `dt: auto` (the structure's explicit limit,
# dt ∝ 1/√k, binds). Measured in the resolved tier (clean clone, 2026-12-20, steps per beat against stiffness 1):
# N = 288: s = 2 1.41×, s = 4 1.99×; N = 192: 1.35×, 1.86×; N = 128: s = 4 1.47× (√s bounds it there). Below
# stiffness 1 other limits bind (s = 0.25 and 0.5 at N = 128: 0.97×), so softer runs keep the stiffness-1 cost.
STIFF_EXPONENT = 0.5
# peak resident memory of one run: MEMORY_BASE_MB + MEMORY_PER_CELL_B per grid cell, requested with MEMORY_MARGIN;
# measured (Snakemake benchmark max_rss of the resolved tier's runs, 2026-12-17): 236 MB at 40 960 cells (N = 256,
# fitted box), 397 MB at 163 840 (N = 512, fitted box)
MEMORY_BASE_MB, MEMORY_PER_CELL_B, MEMORY_MARGIN = 185.0, 1300.0, 1.5


def filled(raw):
    """A raw racetrack config with every key it does not give taken from the solver schema's defaults (the only
    place they are written)."""
    return deep_merge({**defaults(COMMON), "scene": defaults(SCENES["racetrack"].SCHEMA)}, raw)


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
    """(cells in x, cells in y) of a raw solver config (grid.height auto = square)."""
    g = filled(raw)["grid"]
    n = int(g["n"])
    return n, n if g["height"] in (None, "auto") else y_cells(n, g["length"], g["height"])[0]


def beat_seconds(raw, table=None):
    """Seconds per beat of one run: the square-box cost at its N, scaled by the cells (ny / nx: the step count
    per beat is set by h, the work per step by the cells), by stiffness^STIFF_EXPONENT above 1 with `dt: auto`,
    divided by time.dt_scale and by scene.frequency (a beat lasts 1/f time units at the same step)."""
    c = filled(raw)
    nx, ny = cells(c)
    stiff = max(1.0, float(c["scene"]["stiffness"])) ** STIFF_EXPONENT if c["time"]["dt"] == "auto" else 1.0
    return (seconds_per_beat(nx, table) * ny / nx * stiff / float(c["time"]["dt_scale"])
            / float(c["scene"]["frequency"]))


def max_beats(raw):
    """The most beats a run can take: time.t_end (a time) × scene.frequency."""
    c = filled(raw)
    return float(c["time"]["t_end"]) * float(c["scene"]["frequency"])


def run_seconds(raw, table=None):
    """Upper-bound wall seconds of one racetrack run: its maximum beat count × seconds per beat."""
    return max_beats(raw) * beat_seconds(raw, table)


def expected_beats(raw):
    """Beats a run is expected to take: all of max_beats for batch statistics or a fixed count (beats.min >=
    max_beats), else beats.min + EXTRA_BEATS (the default study's mean), at most max_beats."""
    c = filled(raw)
    beats = c["scene"]["beats"]
    if beats["statistics"] == "batch":
        return max_beats(c)
    return min(max_beats(c), float(beats["min"]) + EXTRA_BEATS)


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
