"""How fast this machine is today against the cost model's calibration: a few seconds of the calibration run.

    python -m analysis.study.probe [--repeats 9]

The cost model (`analysis.study.cost.SECONDS_PER_BEAT`) holds seconds per beat measured once, by
`python -m solver.bench --threads 1 --schemes ab3`, on the default racetrack (D = 100, Wo = 1, `dt: auto`) at
N = 128. Shared machines are not equally fast from day to day: on 2026-12-24 the same tier jobs took 2.4–2.8× as
long as in the session before, and the C program of the Ciona comparison 2.1× (workflow/README.md). The probe runs that
same calibration case (the bench's own `racetrack_case`, one thread, ab3) for `repeats` blocks of steps after its
warm-up and gives the median seconds per beat over the model's: the *speed factor*. `analysis.study.budget
--probe` multiplies its estimates by it before a long target is started. It measures one core with the other one
idle; the model's measured bias per grid size (`analysis.study.ladder.BIAS_BY_N`) covers two jobs side by side."""
import argparse
import datetime
import json
import os

import numpy as np

from analysis.study.cost import SECONDS_PER_BEAT
from solver import bench                   # the solver's bench case: the exact run the model was calibrated on

PROBE_N = 128                   # the calibration size probed
PROBE_FILE = "results/resolved/machine_probe.json"   # where the resolved target records it (rule machine_probe)
BLOCK_STEPS = 500               # steps per timed block: ≈ 0.4 s at N = 128 on the calibration day


def block_seconds_per_beat(repeats=9, n=PROBE_N, steps=BLOCK_STEPS):
    """Seconds per beat of the model's calibration run at grid size n on this machine, now, once per block:
    `repeats` blocks of `steps` steps, each block's seconds per step × the case's steps per beat."""
    scene, sim = bench.racetrack_case(n, threads=1, scheme="ab3")
    per_beat = round(scene.period / sim.dt)
    return np.array([bench.time_steps(scene.model, sim.dt, steps, 1) * per_beat for _ in range(repeats)])


def seconds_per_beat(repeats=9, n=PROBE_N, steps=BLOCK_STEPS):
    """The median over `block_seconds_per_beat`'s blocks."""
    return float(np.median(block_seconds_per_beat(repeats, n, steps)))


def speed_factor(measured_seconds_per_beat, n=PROBE_N):
    """measured / the model's seconds per beat at n: 1 on the calibration day's machine, 2 on one half as fast."""
    if not np.isfinite(measured_seconds_per_beat) or measured_seconds_per_beat <= 0:
        raise ValueError(f"probe: seconds per beat must be a positive number, got {measured_seconds_per_beat!r}")
    return measured_seconds_per_beat / SECONDS_PER_BEAT[n]


def reading(repeats=9):
    """Probe now: the UTC time, the blocks' and the median seconds per beat, the model's, and the speed factor."""
    blocks = block_seconds_per_beat(repeats)
    got = float(np.median(blocks))
    return {"time_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "n": PROBE_N, "seconds_per_beat": got, "blocks_seconds_per_beat": blocks.tolist(),
            "model_seconds_per_beat": SECONDS_PER_BEAT[PROBE_N], "speed_factor": speed_factor(got)}


def record(path, repeats=9):
    """Probe now and write the `reading` to `path` as JSON (temp file, then rename). The `resolved` target's
    first job does this (rule machine_probe, PROBE_FILE), so that every tier's measured cost carries the speed
    of the machine it ran on."""
    r = reading(repeats)
    tmp = f"{path}.tmp"
    with open(tmp, "w") as fh:
        json.dump(r, fh, indent=1)
    os.replace(tmp, path)
    return r


def describe(r):
    """One line on a reading: the speed factor, the blocks' range over the model and the time."""
    lo, hi = (x / r["model_seconds_per_beat"] for x in (min(r["blocks_seconds_per_beat"]),
                                                        max(r["blocks_seconds_per_beat"])))
    return (f"machine probe at {r['time_utc']} (N = {r['n']}, default racetrack, one thread, ab3): "
            f"{r['seconds_per_beat']:.2f} s per beat, the model {r['model_seconds_per_beat']:.2f}: speed factor "
            f"{r['speed_factor']:.2f} (blocks {lo:.2f}–{hi:.2f})")


def sentence(path):
    """`describe` of the reading recorded at `path`."""
    with open(path) as fh:
        return describe(json.load(fh))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=9)
    print(describe(reading(ap.parse_args(argv).repeats)))


if __name__ == "__main__":
    main()
