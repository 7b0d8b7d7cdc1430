"""Bitwise reproducibility across processes (grid.fft_planner: estimate, the default).

FFTW_MEASURE times candidate algorithms, so fresh processes can pick different plans whose round-off differs
(measured at every study size: solver/README.md, reproducibility); FFTW_ESTIMATE must give the same plan, hence
the same bits, in every process, whatever wisdom the machine or the process already holds."""
import hashlib
import os
import subprocess
import sys

import numpy as np
import xarray as xr

FFT_HASH = """
import hashlib, sys
import numpy as np
from solver.grid import Grid, FFTPlans
if sys.argv[1] == "poison":          # a measure plan first: its wisdom must not leak into the estimate plan
    g = Grid(128, height=0.625, planner="measure")
    FFTPlans(g, g.real_array(2), g.spectral_array(2), {"u": g.real_array(2)})
g = Grid(128, height=0.625)
r, c, out = g.real_array(2), g.spectral_array(2), g.real_array(2)
plans = FFTPlans(g, r, c, {"u": out})
r[...] = np.random.default_rng(0).standard_normal(r.shape)
plans.forward_all()
spec = c.copy()
plans.inverse_all("u")
print(hashlib.md5(spec.tobytes() + out.tobytes()).hexdigest())
"""


def _env(tmp_path, name):
    return {**os.environ, "HEARTPUMP_FFTW_WISDOM": str(tmp_path / f"{name}.pkl")}


def _fft_hash(tmp_path, name, mode="plain"):
    out = subprocess.run([sys.executable, "-c", FFT_HASH, mode], env=_env(tmp_path, name), check=True,
                         capture_output=True, text=True)
    return out.stdout.strip()


def test_estimate_plans_are_the_same_in_every_process(tmp_path):
    """Three fresh processes (empty wisdom caches), one with measured wisdom in the process and one with a
    measured wisdom cache on disk give the same transform bits."""
    hashes = {_fft_hash(tmp_path, f"fresh{k}") for k in range(3)}
    hashes.add(_fft_hash(tmp_path, "poisoned", "poison"))
    hashes.add(_fft_hash(tmp_path, "poisoned"))          # its cache file now holds measured wisdom
    assert (tmp_path / "poisoned.pkl").exists()
    assert len(hashes) == 1, hashes


def test_two_processes_write_identical_ustar(tmp_path):
    """The same short racetrack run in two fresh processes writes the same U* series, bit for bit."""
    cfg = tmp_path / "rt.yaml"
    cfg.write_text("scene: {type: racetrack, D: 100.0, womersley: 3.0}\n"
                   "grid: {n: 64, height: 0.625}\ntime: {t_end: 0.15}\noutput: {every: 5}\n")
    series = []
    for k in range(2):
        out = tmp_path / f"run{k}.nc"
        subprocess.run([sys.executable, "-m", "solver", "run", str(cfg), "--out", str(out)],
                       env=_env(tmp_path, f"w{k}"), check=True, capture_output=True)
        with xr.open_dataset(out) as ds:
            assert ds.attrs["grid_fft_planner"] == "estimate"
            series.append(np.asarray(ds["u_star"].values))
    assert series[0].size > 50 and np.all(np.isfinite(series[0]))
    assert hashlib.md5(series[0].tobytes()).digest() == hashlib.md5(series[1].tobytes()).digest()
