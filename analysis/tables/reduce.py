"""Runs -> tidy table (CSV) and a combined NetCDF indexed by D × Wo × stiffness."""
import json
import os

import numpy as np
import pandas as pd
import xarray as xr

from analysis.runs.beats import summary
from analysis.runs.waveform import (
    backflow_fraction,
    count_peaks,
    hf_power_fraction,
    phase_average,
)
from analysis.verification import errors
from solver.output import UNITS_NOTE, unit_attrs, write_atomic

PHASES = 100
HARMONIC = 5
COLUMNS = {
    "mean_u_star": ("1", "mean U* over the averaging window (stimulus spike included)"),
    "stat_error_u_star": ("1", "statistical error of mean_u_star: ci95_u_star for non-periodic runs, residual_u_star "
                          "for periodic ones (stat_method says which)"),
    "ci95_u_star": ("1", "95 % batch-means half-width of mean_u_star (NaN for a periodic run)"),
    "residual_u_star": ("1", "periodicity residual |mean of last beat - mean of the one before| (NaN for batch means)"),
    "beats_in_mean": ("1", "beats in the averaging window"),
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
    "box_height": ("L", "side of the periodic box in y the run was made in (ny h; the square box: grid.length)"),
    "fhn_periodic": ("1", "1 if the FHN cable state repeated between the starts of the last two beats"),
    "fhn_state_change": ("1", "max |dv|, |dw| on the cable between the starts of the last two beats (-1: n/a)"),
    "active_pulses_last": ("1", "regions with v > 0.3 on the cable at the start of the last beat"),
    "grid_reynolds_max": ("1", "largest grid Reynolds number max|u| h / nu of the run"),
    "stokes_layer_cells": ("1", "Stokes layer thickness sqrt(2 nu / omega) in grid cells"),
    "k_m": ("M L-1 T-2", "muscle stiffness k_m used (per unit wall length)"),
    "box_mean_u_star": ("1", "box-mean fluid velocity along the top section (−x) over the averaging window, U* units"),
    "box_mean_u_star_max": ("1", "largest |box-mean velocity| of the run, U* units"),
    "net_force_max": ("M L T-2", "largest |net Lagrangian force| of the run (per unit depth)"),
    "muscle_impulse_last_beat": ("M T-1", "muscle impulse of the last beat"),
    "peak_v_pacemaker": ("1", "peak activation potential (k_e/k_m)^1/4 of the pacemaker-region muscles"),
    "peak_v_wave": ("1", "peak activation potential (k_e/k_m)^1/4 of the other muscles (propagated wave)"),
    "max_occlusion_pacemaker": ("1", "largest occlusion at the pacemaker-region stations, last beat"),
    "max_occlusion_wave": ("1", "largest occlusion at the other stations, last beat"),
    "impulse_share_pacemaker": ("1", "pacemaker-region share of the last beat's muscle impulse"),
    "occlusion_share_pacemaker": ("1", "pacemaker-region share of the last beat's occlusion integral"),
}
DERIVED = {
    "hf_power_fraction": ("1", f"share of the U* fluctuation power above harmonic {HARMONIC} of the beat"),
    "forward_peaks": ("1", "peaks of forward flow (U* > 0) in the phase-averaged beat (prominence >= 10 % of range)"),
    "backward_peaks": ("1", "peaks of backflow (U* < 0) in the phase-averaged beat (prominence >= 10 % of range)"),
    "backflow_fraction": ("1", "∫ max(-U*, 0) dt / ∫ |U*| dt over the averaging window"),
    "replicate_mean_u_star": ("1", "mean U* of the second realisation (NaN: none)"),
    "replicate_stat_error_u_star": ("1", "statistical error of the second realisation's mean"),
    "resolution_error": ("1", "resolution error of mean U* from the convergence case named in resolution_case"),
    "error_u_star": ("1", "total error of mean U*: resolution_error + stat_error_u_star (NaN: unknown)"),
    "reproducible": ("1", "1: the two realisations' 95 % intervals overlap, 0: they do not, -1: one realisation"),
}


def unit_system(df):
    """The unit system the table's runs were written in (their `unit_system` column, from each file's attribute;
    files without one are non-dimensional)."""
    systems = set(df["unit_system"]) if "unit_system" in df and len(df) else {"nondimensional"}
    if len(systems) > 1:
        raise ValueError(f"runs in several unit systems ({', '.join(sorted(systems))}): one table needs one")
    return systems.pop()


def column_attrs(formula, long_name, system):
    """units / long_name of a table column: wall-clock seconds stay "s"; a dimension formula is written in the
    runs' unit system (solver.output.unit_attrs: "1" and its physical_dimension in a non-dimensional study)."""
    if formula == "s":
        return {"units": "s", "long_name": long_name}
    return unit_attrs({"units": formula, "long_name": long_name}, system)


def run_row(path):
    """One run's table row (attributes + waveform measures over its averaging window) and its phase-averaged
    beat on PHASES points."""
    with xr.open_dataset(path) as ds:
        a = {**ds.attrs, **summary(ds)}
        cfg = json.loads(a["config"])
        variant = os.path.basename(os.path.dirname(path))
        row = {"variant": "base" if variant == "runs" else variant, "D": cfg["scene"]["D"],
               "Wo": cfg["scene"]["womersley"], "stiffness": cfg["scene"]["stiffness"], "N": cfg["grid"]["n"],
               "run": os.path.relpath(path, os.path.dirname(os.path.dirname(path)) if variant != "runs"
                                      else os.path.dirname(path))}
        row.update({k: float(a[k]) if k in a else np.nan for k in COLUMNS})
        row["stop_reason"], row["stat_method"] = a["stop_reason"], a["stat_method"]
        row["git_commit"] = a.get("git_commit", "unknown")          # the code the run was made with
        row["unit_system"] = a.get("unit_system", "nondimensional")
        t, u = ds.time.values, ds.u_star.values
        n, first = int(a["beats_used"]), int(a["mean_first_beat"])
        T = 1.0 / cfg["scene"]["frequency"]
        sel = (t > (first + 1e-9) * T) & (t <= (n + 1e-9) * T) if n >= 1 else t > 0
        wave = phase_average(t[sel], u[sel], PHASES, T) if sel.sum() > 1 else np.full(PHASES, np.nan)
        row.update({"hf_power_fraction": hf_power_fraction(u[sel], t[sel], HARMONIC, T),
                    "forward_peaks": count_peaks(wave), "backward_peaks": count_peaks(-wave),
                    "backflow_fraction": backflow_fraction(u[sel])})
    return row, wave


def reduce(runs, csv_path, nc_path, convergence=None, n_default=128, convergence_fine=None):
    """Rows of every run (base and variants), the replicates folded into their base rows, errors attached;
    the CSV has every row, the combined NetCDF the base rows on D × Wo × stiffness."""
    rows, waves = zip(*[run_row(p) for p in runs])
    df = pd.DataFrame(rows)
    wave_of = dict(zip(df.run, waves))
    rep = df[df.variant == "replicate"].set_index(["D", "Wo", "stiffness"])
    df = df[df.variant != "replicate"].sort_values(["variant", "D", "Wo", "stiffness"]).reset_index(drop=True)
    key = list(zip(df.D, df.Wo, df.stiffness))
    base = df.variant == "base"
    for col, src in (("replicate_mean_u_star", "mean_u_star"), ("replicate_stat_error_u_star", "stat_error_u_star")):
        df[col] = [rep[src].get(k, np.nan) if b else np.nan for k, b in zip(key, base)]
    df = errors.attach(df, errors.load_convergence(convergence, convergence_fine), n_default)
    os.makedirs(os.path.dirname(csv_path), exist_ok=True)
    df.to_csv(csv_path, index=False)
    b = df[df.variant == "base"]
    system = unit_system(df)
    ds = xr.Dataset(
        {k: ("run", b[k].values.astype(float), column_attrs(u, ln, system)) for k, (u, ln) in {**COLUMNS, **DERIVED}.items()},
        coords={"D": ("run", b.D.values), "Wo": ("run", b.Wo.values), "stiffness": ("run", b.stiffness.values)})
    ds["u_star_last_beat"] = (("run", "phase"), np.array([wave_of[r] for r in b.run]),
                              {"units": "1", "long_name": "U* over the averaging window against beat phase"})
    ds = ds.set_index(run=["D", "Wo", "stiffness"]).unstack("run")
    ds = ds.assign_coords(phase=("phase", np.linspace(0, 1, PHASES, endpoint=False) + 0.5 / PHASES,
                                 {"units": "1", "long_name": "phase within the beat"}))
    ds["D"].attrs = {"units": "1", "long_name": "FHN diffusivity D"}
    ds["Wo"].attrs = {"units": "1", "long_name": "Womersley number"}
    ds["stiffness"].attrs = {"units": "1", "long_name": "stiffness multiplier"}
    ds.attrs = {"title": "heartpump sweep: per-run metrics on D x Wo x stiffness (base runs; variants in the CSV)",
                "Conventions": "CF-1.10", "unit_system": system, "units_note": UNITS_NOTE[system],
                "runs": len(b), "N": ",".join(map(str, sorted(set(df.N))))}
    write_atomic(ds, nc_path)
    return df
