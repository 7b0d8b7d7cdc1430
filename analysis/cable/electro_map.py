"""The electrophysiology map over D, on the racetrack's own FHN cable alone (no fluid): per D the speed of the
right-going front and the √D law, how far the first beat's pulse gets, whether it spans the excitable region
within a beat, and how many pulses are on the paced cable at a beat start (pile-up when the pulses outlive a beat).

Units are FHN units (length 1000 over the flexible section, 775 for the cable; F = 128 FHN time units per beat).
Cost: the cable alone, ≈ 6 ns per cell and step plus ≈ 6 µs per step; the default grid (17 D, 20 paced beats)
takes ≈ 22 s on one core, dominated by the fine cables at D < 12.5 (8665 cells and ≈ 0.3 s per beat at
D = 0.1; 775 cells and ≈ 0.02 s per beat for D ≥ 12.5); the `seconds` column is each row's time."""
import math
import time

import numpy as np
import pandas as pd

from solver.config import resolve
from solver.scenes.fhn_cable import make_cable
from solver.scenes.racetrack_stop import active_pulses

THRESHOLD = 0.3            # v level of the front and of an active region (as Cable.front, active_pulses)
SPEED_WINDOW = (15.0, 30.0)  # FHN time units after the stimulus onset: the front is formed (7–8 √D past the
                           # pacemaker edge) and, up to D ≈ 1300, still > 2 front widths √(2D) from the end; the
                           # front decelerates through the beat (c/√D = 0.465, 0.450, 0.439 over 10–20, 15–30,
                           # 20–50), so the window fixes the number, not the √D law
DT_FHN = 0.025             # the racetrack's cable step (fhn_cable and the racetrack's accuracy limit)
PERIODIC_TOL = 0.01        # max |Δv|, |Δw| between the last two beat starts (racetrack scene.beats.fhn_tol)
D_GRID = tuple(float(f"{10 ** (k / 4):.2g}") for k in range(-4, 13))   # 0.1, 0.18, 0.32, 0.56, 1, … 1000


def racetrack_fhn(scene=None):
    """The racetrack's resolved scene.fhn block (optionally with scene overrides)."""
    return resolve({"scene": {"type": "racetrack", **(scene or {})}})["scene"]["fhn"]


def first_beat(D, fhn, dt=DT_FHN):
    """One beat from rest with the pacemaker stimulus: the front speed over SPEED_WINDOW, the reach of the
    right front and whether (and when) it gets within two cells of the far end of the cable."""
    c = make_cable(D, fhn, dt)
    centre = float(np.mean(c.s[c.stim_mask > 0]))
    downstream = c.length - centre                 # excitable section from the pacemaker centre to the far end
    end = c.s[-1] - 2 * c.dx
    steps = int(round(c.beat / c.dt))
    marks = {int(round(t / c.dt)): t for t in SPEED_WINDOW}
    pos, reach, t_end = {}, 0.0, math.nan
    for k in range(1, steps + 1):
        c.step()
        right = c.front(THRESHOLD)[1]
        if k in marks:
            pos[marks[k]] = right
        if np.isfinite(right):
            reach = max(reach, right - centre)
            if right >= end and not np.isfinite(t_end):
                t_end = c.t
    (t1, t2), width = SPEED_WINDOW, math.sqrt(2 * D)
    ok = all(np.isfinite(pos.get(t, math.nan)) for t in SPEED_WINDOW) and pos[t2] < c.length - 2 * width
    speed = (pos[t2] - pos[t1]) / (t2 - t1) if ok else math.nan
    reaches = int(np.isfinite(t_end))
    return {"pulse_speed": speed, "speed_over_sqrt_D": speed / math.sqrt(D),
            "reach": min(reach, downstream), "reach_fraction": 1.0 if reaches else min(1.0, reach / downstream),
            "reaches_end": reaches, "time_to_end_beats": t_end / c.beat, "cable_nodes": c.n, "cable_dx": c.dx}


def paced(D, fhn, beats=20, dt=DT_FHN):
    """`beats` paced beats from rest: the active-region counts at the beat starts after beats 1 … `beats` (the
    racetrack's BeatRecorder samples, before that beat's stimulus) and the change of (v, w) between the last
    two of them."""
    c = make_cable(D, fhn, dt)
    steps = int(round(c.beat / c.dt))
    counts, prev, last = [], None, None
    for _ in range(beats):
        for _ in range(steps):
            c.step()
        prev, last = last, (c.v.copy(), c.w.copy())
        counts.append(active_pulses(c.v, THRESHOLD))
    change = (float(max(np.abs(last[0] - prev[0]).max(), np.abs(last[1] - prev[1]).max()))
              if prev is not None else math.nan)
    return {"pulses_at_beat_start": counts[-1], "paced_periodic": int(change < PERIODIC_TOL),
            "paced_state_change": change, "pulses_by_beat": " ".join(map(str, counts)), "paced_beats": beats}


def map_row(D, fhn=None, beats=20):
    """All measures at one D (the racetrack's cable unless `fhn` is given); `seconds` is its run time."""
    fhn = fhn or racetrack_fhn()
    t0 = time.perf_counter()
    row = {"D": float(D), **first_beat(D, fhn), **paced(D, fhn, beats)}
    row["seconds"] = time.perf_counter() - t0
    return row


def table(D_values=D_GRID, beats=20, scene=None):
    """The map as a DataFrame, one row per D (sorted). Columns: pulse_speed (FHN length per FHN time, right
    front between SPEED_WINDOW), speed_over_sqrt_D, reach (FHN length from the pacemaker centre), reach_fraction
    (of the cable downstream of the pacemaker centre, 1 if the end is reached), reaches_end (0/1, right front
    within two cells of the far end within the first beat), time_to_end_beats (NaN if not), pulses_at_beat_start
    (after `beats` paced beats), paced_periodic (0/1, last two beat starts agree within PERIODIC_TOL),
    paced_state_change, pulses_by_beat (counts after beats 1 … `beats`), cable_nodes, cable_dx, seconds."""
    fhn = racetrack_fhn(scene)
    return pd.DataFrame([map_row(D, fhn, beats) for D in sorted(map(float, D_values))])


def D_reach(df):
    """[D_lo, D_hi]: the neighbouring D values of the table where reaches_end first becomes 1 (the pulse
    first spans the excitable region downstream of the pacemaker within one beat); None if it never does or
    already does at the smallest D."""
    df = df.sort_values("D")
    hit = np.nonzero(df["reaches_end"].to_numpy() == 1)[0]
    if hit.size == 0 or hit[0] == 0:
        return None
    D = df["D"].to_numpy()
    return [float(D[hit[0] - 1]), float(D[hit[0]])]


def sqrt_law(df, D_min=0.0, D_max=math.inf):
    """(mean of speed_over_sqrt_D, relative spread (max − min)/mean) over D_min ≤ D ≤ D_max."""
    r = df.loc[(df["D"] >= D_min) & (df["D"] <= D_max), "speed_over_sqrt_D"].dropna().to_numpy()
    return float(r.mean()), float((r.max() - r.min()) / r.mean())


if __name__ == "__main__":
    t0 = time.perf_counter()
    df = table()
    with pd.option_context("display.width", 200, "display.max_columns", 30):
        print(df.drop(columns=["cable_dx"]).to_string(index=False, float_format=lambda x: f"{x:.4g}"))
    mean, spread = sqrt_law(df)
    print(f"c/√D = {mean:.4f}, spread {100 * spread:.2f} %; D_reach = {D_reach(df)}; "
          f"{time.perf_counter() - t0:.1f} s")
