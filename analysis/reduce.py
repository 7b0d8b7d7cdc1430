"""Runs -> tidy table (CSV) and a combined NetCDF indexed by D × Wo × stiffness."""
import json
import os

import numpy as np
import pandas as pd
import xarray as xr

from solver.output import write_atomic

COLUMNS = {
    "mean_u_star": ("1", "mean U* over the final beats (stimulus spike included)"),
    "std_u_star": ("1", "standard deviation of U*(t) over the final beats"),
    "peak_forward_u_star": ("1", "peak forward U* over the final beats"),
    "peak_backward_u_star": ("1", "peak backward U* over the final beats"),
    "mean_u_star_no_spike": ("1", "mean U* without the first part of each beat"),
    "net_volume_per_beat": ("L2", "net volume through the section per beat (per unit depth)"),
    "beats_used": ("1", "beats simulated"),
    "periodic_tolerance_met": ("1", "1 if the beat-to-beat change met the tolerance"),
    "last_beat_change": ("1", "last relative beat-to-beat change of the beat-averaged U*"),
    "max_occlusion": ("1", "maximum occlusion 1 - min diameter / d"),
    "area_drift": ("1", "relative change of the enclosed tube area over the run"),
    "max_cfl": ("1", "maximum advective CFL number"),
    "wall_time_s": ("s", "wall time of the time loop (includes the first step's numba compilation)"),
    "seconds_per_step": ("s", "wall time per step without the first step (no compilation)"),
    "first_step_s": ("s", "wall time of the first step (numba compilation when the cache is cold)"),
    "dt": ("T", "time step"),
    "cells_across_tube": ("1", "grid cells across the tube diameter d/h"),
    "fhn_periodic": ("1", "1 if the FHN cable state repeated between the starts of the last two beats"),
    "fhn_state_change": ("1", "max |dv|, |dw| on the cable between the starts of the last two beats (-1: n/a)"),
    "active_pulses_last": ("1", "regions with v > 0.3 on the cable at the start of the last beat"),
    "grid_reynolds_max": ("1", "largest grid Reynolds number max|u| h / nu of the run"),
    "stokes_layer_cells": ("1", "Stokes layer thickness sqrt(2 nu / omega) in grid cells"),
    "k_m": ("M T-2", "muscle stiffness k_m used"),
}
PHASES = 100


def run_row(path):
    with xr.open_dataset(path) as ds:
        a = ds.attrs
        cfg = json.loads(a["config"])
        row = {"D": cfg["scene"]["D"], "Wo": cfg["scene"]["womersley"], "stiffness": cfg["scene"]["stiffness"],
               "N": cfg["grid"]["n"], "run": os.path.basename(path)}
        row.update({k: float(a[k]) for k in COLUMNS})
        row["stop_reason"] = a["stop_reason"]
        t, u = ds.time.values, ds.u_star.values
        n = int(a["beats_used"])
        last = (t > n - 1) & (t <= n) if n >= 1 else t >= 0
        phase = np.linspace(0, 1, PHASES, endpoint=False) + 0.5 / PHASES
        wave = np.interp(phase, (t[last] - (n - 1 if n >= 1 else 0)), u[last]) if last.sum() > 1 else \
            np.full(PHASES, np.nan)
    return row, wave


def reduce(runs, csv_path, nc_path):
    rows, waves = zip(*[run_row(p) for p in runs])
    df = pd.DataFrame(rows).sort_values(["D", "Wo", "stiffness"]).reset_index(drop=True)
    os.makedirs(os.path.dirname(csv_path), exist_ok=True)
    tmp = csv_path + ".tmp"
    df.to_csv(tmp, index=False)
    os.replace(tmp, csv_path)
    order = {r["run"]: i for i, r in enumerate(rows)}
    ds = xr.Dataset(
        {k: ("run", df[k].values, {"units": u, "long_name": ln}) for k, (u, ln) in COLUMNS.items()},
        coords={"D": ("run", df.D.values), "Wo": ("run", df.Wo.values), "stiffness": ("run", df.stiffness.values)})
    ds["u_star_last_beat"] = (("run", "phase"), np.array([waves[order[r]] for r in df.run]),
                              {"units": "1", "long_name": "U* over the final beat against beat phase"})
    ds = ds.set_index(run=["D", "Wo", "stiffness"]).unstack("run")
    ds = ds.assign_coords(phase=("phase", np.linspace(0, 1, PHASES, endpoint=False) + 0.5 / PHASES,
                                 {"units": "1", "long_name": "phase within the beat"}))
    ds["D"].attrs = {"units": "1", "long_name": "FHN diffusivity D"}
    ds["Wo"].attrs = {"units": "1", "long_name": "Womersley number"}
    ds["stiffness"].attrs = {"units": "1", "long_name": "stiffness multiplier"}
    ds.attrs = {"title": "heartpump sweep: per-run metrics on D x Wo x stiffness", "Conventions": "CF-1.10",
                "runs": len(df), "N": ",".join(map(str, sorted(set(df.N))))}
    write_atomic(ds, nc_path)
    return df
