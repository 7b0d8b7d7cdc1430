"""Immersed-boundary verification: Laplace jump, relaxing ellipse, dt policy and the blow-up guard."""
import numpy as np
import pytest
import xarray as xr

from solver.config import resolve
from solver.run import prepare

ELLIPSE = {"scene": {"type": "ellipse", "a": 0.3, "b": 0.2, "stiffness": 1.0}, "grid": {"n": 128},
           "fluid": {"rho": 1.0, "mu": 0.01}, "time": {"dt": "auto", "t_end": 0.4}, "output": {"every": 20}}


def run(raw):
    scene, sim = prepare(resolve(raw))
    sim.run()
    return scene, sim


@pytest.mark.parametrize("kernel", ["cosine", "peskin4"])
def test_laplace_jump_pressurised_circle(kernel):
    raw = {**ELLIPSE, "scene": {"type": "ellipse", "a": 0.2, "b": 0.2, "stiffness": 1.0},
           "fluid": {"mu": 0.01, "kernel": kernel}, "time": {"dt": "auto", "t_end": 0.02}}
    scene, sim = run(raw)
    rec = scene.recorders[0]
    rec(scene.model)
    dp = rec.data["pressure_jump"][-1]
    nb = scene.model.structure.nb
    k = scene.model.forces[0].stiffness[0]
    ref = 2 * k * np.sin(np.pi / nb)
    assert abs(dp / ref - 1) < 0.01, (dp, ref)


def test_relaxing_ellipse():
    scene, sim = run({**ELLIPSE, "time": {"dt": "auto", "t_end": 1.5}})
    rec = scene.recorders[0]
    area = np.array(rec.data["area_change"])
    xe = np.array(rec.data["x_extent"])
    t = np.array(rec.t)
    # required: < 0.5 % at N = 128 over the reference interval t <= 0.4 (numerics.md: -2.8e-3 at t = 0.4);
    # the constant-tension circle keeps leaking slowly afterwards (about 1 % per time unit)
    assert np.abs(area[t <= 0.4 + 1e-9]).max() < 5e-3
    assert np.abs(area).max() < 0.02
    R = np.sqrt(0.3 * 0.2)
    assert abs(xe[-1] / (2 * R) - 1) < 0.03                # relaxed towards the circle of radius √(ab)
    assert rec.data["radius_spread"][-1] < 0.1 * rec.data["radius_spread"][0]
    # the semi-axis first undershoots (damped mode-2 oscillation) with a period near 0.51 (numerics.md)
    i_min = np.argmin(xe[t < 0.6])
    assert 0.2 < t[i_min] < 0.32 and xe[i_min] < 2 * R


def test_dt_auto_stable_at_100x_stiffness():
    scene, sim = run({**ELLIPSE, "scene": {**ELLIPSE["scene"], "stiffness": 100.0},
                      "grid": {"n": 64}, "time": {"dt": "auto", "t_end": 0.05}})
    assert sim.stop_reason == "t_end reached"
    assert np.all(np.isfinite(scene.model.X))
    area = np.array(scene.recorders[0].data["area_change"])
    assert np.abs(area).max() < 0.05     # 100x tension leaks faster, but stays a membrane
    assert "membrane_springs" in sim.binding


def test_too_large_fixed_dt_is_caught(run_cli):
    raw = {**ELLIPSE, "scene": {**ELLIPSE["scene"], "stiffness": 100.0}, "grid": {"n": 64},
           "time": {"dt": 0.01, "t_end": 0.5}}
    p, out = run_cli(raw)
    assert p.returncode != 0
    assert "blow-up at step" in p.stderr and "CFL" in p.stderr and "max |u|" in p.stderr
    assert "stability limit" in p.stderr and "t = " in p.stderr
    assert not out.exists() and not list(out.parent.glob("*.nc*"))


def test_run_writes_complete_netcdf(run_cli):
    raw = {**ELLIPSE, "grid": {"n": 32}, "time": {"dt": "auto", "t_end": 0.05},
           "output": {"every": 5, "fields": ["u", "v", "p", "omega"], "fields_every": 20, "markers": True,
                      "markers_every": 20}}
    p, out = run_cli(raw)
    assert p.returncode == 0, p.stderr
    ds = xr.open_dataset(out)
    for v in ds.variables.values():
        assert "units" in v.attrs and "long_name" in v.attrs, v.name
    dims = {"velocity_x": ("y", "x_face"), "velocity_y": ("y_face", "x"), "pressure": ("y", "x"),
            "vorticity": ("y_face", "x_face")}          # where each lives on the (default) MAC grid
    for name, d in dims.items():
        assert ds[name].dims == ("field_time",) + d, name
    assert ds.X.dims == ("marker_time", "point")
    assert set(ds.group.values) == {"membrane"}
    for key in ("config", "solver_version", "git_commit", "wall_time_s", "steps", "seconds_per_step"):
        assert key in ds.attrs
    assert np.all(np.isfinite(ds.area.values))


def test_staggered_grid_conserves_membrane_volume_better():
    """The reason the MAC layout is the default: a pressurised membrane leaks far less through the IB."""
    drift = {}
    for layout in ("staggered", "collocated"):
        raw = {**ELLIPSE, "grid": {"n": 64, "layout": layout}, "time": {"dt": "auto", "t_end": 0.5}}
        scene, sim = run(raw)
        drift[layout] = abs(scene.recorders[0].data["area_change"][-1])
    assert drift["staggered"] < 2e-3
    assert drift["collocated"] > 5 * drift["staggered"], drift


def test_progress_lines_name_step_time_rate_and_eta(run_cli):
    raw = {**ELLIPSE, "grid": {"n": 32}, "time": {"dt": "auto", "t_end": 2.0, "log_every": 0.01}}
    p, out = run_cli(raw)
    assert p.returncode == 0, p.stderr
    lines = [l for l in p.stderr.splitlines() if "steps/s" in l]
    assert lines, p.stderr
    assert all("step " in l and "t = " in l and "ETA" in l for l in lines)


@pytest.mark.parametrize("scheme,lo,hi", [("euler", 0.8, 1.3), ("ab3", 1.7, 3.0)])
def test_the_coupled_step_has_its_schemes_order_in_time(scheme, lo, hi):
    """The relaxing ellipse (N = 32, fixed Δt, t = 0.1): the markers' error against Δt/16 falls at order 1 with
    the first-order step (forces at Xⁿ, markers moved with uⁿ⁺¹: the Ciona C code's) and at order 2 with ab3."""
    def X(dt):
        raw = {**ELLIPSE, "grid": {"n": 32}, "fluid": {"rho": 1.0, "mu": 0.05},
               "time": {"dt": dt, "t_end": 0.1, "scheme": scheme}}
        return run(raw)[0].model.X.copy()
    ref = X(0.1 / 1600)
    errs = np.array([np.abs(X(0.1 / k) - ref).max() for k in (100, 200, 400)])
    orders = np.log2(errs[:-1] / errs[1:])
    assert np.all((orders > lo) & (orders < hi)), (errs, orders)
