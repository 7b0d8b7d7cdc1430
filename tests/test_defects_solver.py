"""Regression tests of solver defects: the NaN guard, the k = 0 Fourier mode, the FHN clock and the checkpoint
tag, whole steps per beat, CF time and MAC coordinates in the NetCDF output."""
import logging
import math
import re
import subprocess
import sys
import warnings

import numpy as np
import pytest
import xarray as xr
import yaml

from conftest import ROOT
from solver.config import ConfigError, resolve
from solver.run import prepare
from solver.timestep import BlowUp

LAYOUTS = ["staggered", "collocated"]


def tg_cfg(n=32, layout="staggered", scheme="ab3", **time):
    return resolve({"scene": {"type": "taylor_green"}, "grid": {"n": n, "layout": layout},
                    "fluid": {"mu": 0.01}, "time": {"dt": 0.005, "t_end": 1.0, "scheme": scheme, **time},
                    "output": {"every": 1000}})


ELLIPSE = {"scene": {"type": "ellipse", "a": 0.3, "b": 0.2}, "grid": {"n": 32}, "time": {"t_end": 1.0},
           "output": {"every": 1000}}


# ---------------------------------------------------------------- 1. the guard sees NaN / Inf in the fluid

def test_abs_max_row_propagates_nan_and_inf():
    """The row maximum of the fastmath advection kernels: one NaN (or Inf) in a row makes it non-finite."""
    from solver.advection import abs_max_row
    a, b = np.full(64, 0.5), np.full(64, -0.25)
    assert abs_max_row(a, b) == 0.5
    for bad in (np.nan, np.inf, -np.inf):
        for arr in ("a", "b"):
            x, y = a.copy(), b.copy()
            (x if arr == "a" else y)[17] = bad
            m = abs_max_row(x, y)
            assert (math.isnan(m) if np.isnan(bad) else m == math.inf), (bad, arr, m)


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("scheme", ["ab3", "midpoint"])
@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_nan_in_fluid_velocity_is_caught_taylor_green(layout, scheme, bad):
    scene, sim = prepare(tg_cfg(layout=layout, scheme=scheme))
    m = scene.model
    sim.n_steps = 3
    sim.run()
    m.fluid.u[0, 5, 7] = bad            # one entry of the physical velocity of a running model
    sim.n_steps, sim.stop_reason = 50, None
    with pytest.raises(BlowUp, match=r"blow-up at step 4, t = 0\.02\b.*non-finite") as e:
        sim.run()
    assert f"max |u| = {bad}" in str(e.value)


@pytest.mark.parametrize("layout", LAYOUTS)
def test_nan_in_fluid_velocity_is_caught_ib(layout):
    """Far from the membrane (the structure does not see it in the step): the fluid guard must."""
    scene, sim = prepare(resolve({**ELLIPSE, "grid": {"n": 32, "layout": layout}}))
    sim.n_steps = 2
    sim.run()
    scene.model.fluid.u[1, 1, 1] = np.nan
    sim.n_steps, sim.stop_reason = 50, None
    with pytest.raises(BlowUp, match=r"blow-up at step 3, t = .*non-finite"):
        sim.run()


def test_nan_in_cable_is_caught_by_the_ib_guard():
    """The muscle transfer skips NaN (NaN > 0 is false): the driver reports a non-finite cable to the guard."""
    from solver.fhn import Cable, FHNParams, MuscleDriver
    from solver.forces import Springs
    cable = Cable(FHNParams(1.0), 20.0, 40, (0.4, 0.6), 0.05)
    drv = MuscleDriver(cable, Springs(np.arange(3), np.arange(3) + 3, 0.0, 0.0), [2.0, 10.0, 18.0], 1.0, 1.0)
    assert drv.finite()
    cable.v[5] = np.nan
    assert not drv.finite()


def test_cli_run_with_nan_exits_3(tmp_path):
    """A Taylor-Green run whose velocity holds one NaN exits 3 with the blow-up message, not 't_end reached'."""
    cfg = tmp_path / "tg.yaml"
    cfg.write_text(yaml.safe_dump({"scene": {"type": "taylor_green"}, "grid": {"n": 32},
                                   "time": {"dt": 0.005, "t_end": 0.1}, "output": {"every": 5}}))
    out = tmp_path / "tg.nc"
    script = ("import sys, numpy as np\n"
              "from solver.scenes import taylor_green as tg\n"
              "build = tg.build\n"
              "def poisoned(cfg):\n"
              "    scene = build(cfg)\n"
              "    scene.model.fluid.u[0, 3, 4] = np.nan\n"
              "    return scene\n"
              "tg.build = poisoned\n"
              "from solver.__main__ import main\n"
              f"sys.exit(main(['run', {str(cfg)!r}, '--out', {str(out)!r}]))\n")
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert p.returncode == 3, p.stderr[-2000:]
    assert "blow-up at step 1" in p.stderr and "non-finite" in p.stderr
    assert "t_end reached" not in p.stderr
    assert not out.exists()


# ---------------------------------------------------------------- 2. the k = 0 (mean) Fourier mode

class ConstantForce:
    """Force model: a constant force on each of its points."""
    kind, support = "constant", False

    def __init__(self, F):
        self.F0 = np.asarray(F, float)

    def add(self, X, t, F):
        F += self.F0


def point_model(layout, mean_mode, n=32, rho=1.3, length=1.0):
    from solver.grid import Grid
    from solver.model import IBModel
    from solver.structure import Structure
    rng = np.random.default_rng(1)
    st = Structure(ds=0.01)
    st.add_group("points", 0.3 + 0.4 * rng.random((5, 2)))
    st.finalize()
    F = rng.standard_normal((5, 2)) * 1e-3
    m = IBModel(Grid(n, length, layout), rho, 0.05, st, [ConstantForce(F)], mean_mode=mean_mode)
    m.set_dt(0.002)
    return m, F


@pytest.mark.parametrize("layout", LAYOUTS)
def test_net_force_accelerates_the_box_mean_when_free(layout):
    """mean_mode free (the default): dū/dt = ΣF/(ρ L²), exactly (the delta kernels sum to one)."""
    m, F = point_model(layout, "free")
    assert m.fluid.mean_mode == "free"
    L, rho = m.grid.length, m.fluid.rho
    for k in range(1, 21):
        m.step(0.002)
        assert np.allclose(m.net_force, F.sum(0), rtol=1e-14, atol=0)
        expect = F.sum(0) * m.t / (rho * L * L)
        assert np.allclose(m.box_mean_velocity, expect, rtol=1e-11, atol=1e-18), k
        assert np.allclose(m.fluid.u.mean(axis=(1, 2)), expect, rtol=1e-10, atol=1e-17)


@pytest.mark.parametrize("layout", LAYOUTS)
def test_zero_mean_mode_keeps_the_box_mean(layout):
    m, F = point_model(layout, "zero")
    for k in range(20):
        m.step(0.002)
        assert np.allclose(m.net_force, F.sum(0), rtol=1e-14, atol=0)    # still recorded
        assert np.abs(m.box_mean_velocity).max() < 1e-18
        assert np.abs(m.fluid.u.mean(axis=(1, 2))).max() < 1e-17
    assert np.abs(m.fluid.u).max() > 1e-6                                 # the flow itself is there


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("scheme", ["ab3", "midpoint"])
def test_zero_mean_mode_removes_only_the_uniform_part(layout, scheme):
    """A shear force f = (f0 + A sin 2πy, 0) drives u = (U(y, t), 0), for which N = 0 exactly (linear): zero
    equals free minus its box mean to round-off, and the free box mean grows at f0/ρ."""
    from solver.fluid import Fluid
    from solver.grid import Grid
    g = Grid(32, 1.0, layout)
    y = g.component_coords(0)[1]
    runs = {}
    for mode in ("free", "zero"):
        fl = Fluid(g, 2.0, 0.05, scheme=scheme, mean_mode=mode)
        f = g.real_array(2)
        for _ in range(15):
            f[0] = (0.3 + np.sin(2 * np.pi * y))[:, None]
            fl.step(0.01, f)
        runs[mode] = fl
    free, zero = runs["free"], runs["zero"]
    assert np.allclose(free.box_mean_velocity, [0.3 * 0.15 / 2.0, 0.0], rtol=1e-12, atol=1e-17)
    assert np.abs(zero.box_mean_velocity).max() < 1e-17
    shifted = free.u - free.box_mean_velocity[:, None, None]
    assert np.abs(zero.u - shifted).max() < 1e-14 * np.abs(free.u).max()
    assert np.abs(zero.u).max() > 0.01


def test_mean_mode_config_key():
    assert resolve(dict(ELLIPSE))["fluid"]["mean_mode"] == "free"
    scene, sim = prepare(resolve({**ELLIPSE, "fluid": {"mean_mode": "zero"}}))
    assert scene.model.fluid.mean_mode == "zero"
    with pytest.raises(ConfigError, match="fluid.mean_mode"):
        resolve({**ELLIPSE, "fluid": {"mean_mode": "drift"}})


# ---------------------------------------------------------------- 3. FHN clock, checkpoint tag

def test_cable_clock_and_stimulus_phase_across_set_dt():
    from solver.fhn import Cable, FHNParams
    beat = 8.0
    cable = Cable(FHNParams(1.0, stimulus_duration=1.0), 20.0, 40, (0.4, 0.6), 0.05, beat=beat)
    t = 0.0
    for k in range(300):
        if k == 100:
            cable.set_dt(0.03)
        if k == 220:
            cable.set_dt(0.0625)
        assert cable.stimulus_on(cable.t) == ((t % beat) < 1.0), k      # the pacing phase follows true time
        cable.step()
        t += cable.dt
        assert cable.t == pytest.approx(t, rel=1e-12, abs=1e-12), k


def test_muscle_driver_cable_follows_model_time_after_set_dt():
    """MuscleDriver.set_dt mid-run: the cable's clock is model time × F/T, so the pacing stays in phase."""
    from solver.fhn import Cable, FHNParams, MuscleDriver
    from solver.forces import Springs
    period, beat = 0.5, 128.0
    cable = Cable(FHNParams(1.0), 20.0, 40, (0.4, 0.6), 0.025, beat=beat)
    drv = MuscleDriver(cable, Springs(np.arange(3), np.arange(3) + 3, 0.0, 0.0), [2.0, 10.0, 18.0], 1.0, period)
    t = 0.0
    for dt, steps in ((period / 400, 150), (period / 250, 200), (period / 400, 100)):
        drv.set_dt(dt)
        for _ in range(steps):
            drv(None, t + 0.5 * dt, dt)
            t += dt
            assert cable.t == pytest.approx(t * beat / period, rel=1e-12)
    # the stimulus of the next beat switches on at the beat start, not at the wrong phase
    next_beat = math.ceil(t / period) * period          # after 1.425 periods: the beat at 2 periods
    on_steps = []
    dt = period / 400
    while t < next_beat + 0.5 * period:
        on_steps.append((t, cable.stimulus_on(cable.t)))
        drv(None, t + 0.5 * dt, dt)
        t += dt
    assert not on_steps[0][1]
    first_on = min(tt for tt, on in on_steps if on)
    assert first_on == pytest.approx(next_beat, abs=1e-9)


def test_cable_scene_clock_after_dt_change():
    from solver.scenes.fhn_cable import CableModel
    from solver.fhn import Cable, FHNParams
    m = CableModel(Cable(FHNParams(1.0), 20.0, 40, (0.4, 0.6), 0.025, beat=128.0))
    for _ in range(10):
        m.step(0.001)
    for _ in range(10):
        m.step(0.002)
    assert m.t == pytest.approx(0.03, rel=1e-12)
    s = m.state()
    m2 = CableModel(Cable(FHNParams(1.0), 20.0, 40, (0.4, 0.6), 0.025, beat=128.0))
    m2.load_state(s)
    m.step(0.002)
    m2.step(0.002)
    assert m2.t == m.t


def test_cable_state_keeps_the_clock():
    from solver.fhn import Cable, FHNParams
    c = Cable(FHNParams(1.0), 20.0, 40, (0.4, 0.6), 0.05)
    for _ in range(7):
        c.step()
    c.set_dt(0.03)
    for _ in range(5):
        c.step()
    c2 = Cable(FHNParams(1.0), 20.0, 40, (0.4, 0.6), 0.03)
    c2.load_state(c.state())
    c.step()
    c2.step()
    assert c2.t == c.t == pytest.approx(7 * 0.05 + 6 * 0.03, rel=1e-12)


def _ckpt_run(cfg, out):
    scene, sim = prepare(cfg, out)
    for _ in range(5):
        sim.model.step(sim.dt)
    sim.checkpoint.save(sim)
    return sim


def test_checkpoint_with_another_dt_is_not_resumed(tmp_path, monkeypatch, caplog):
    """dt: auto comes from a power iteration: another machine may pick another dt for the same config."""
    import solver.run
    cfg = resolve(dict(ELLIPSE))
    out = str(tmp_path / "e.nc")
    _ckpt_run(cfg, out)
    scene, sim = prepare(cfg, out)
    assert sim.checkpoint.load(sim) and sim.model.steps == 5            # same run: resumed
    choose = solver.run.choose_dt
    monkeypatch.setattr(solver.run, "choose_dt", lambda *a: (choose(*a)[0] * 0.9,) + choose(*a)[1:])
    scene, sim = prepare(cfg, out)
    with caplog.at_level(logging.WARNING, logger="solver"):
        assert not sim.checkpoint.load(sim)
    assert sim.model.steps == 0
    assert "time step dt" in sim.checkpoint.mismatch
    assert "time step dt" in caplog.text
    assert "config" not in sim.checkpoint.mismatch and "solver version" not in sim.checkpoint.mismatch


def test_checkpoint_of_another_solver_version_is_not_resumed(tmp_path, monkeypatch, caplog):
    import solver.run
    cfg = resolve(dict(ELLIPSE))
    out = str(tmp_path / "e.nc")
    _ckpt_run(cfg, out)
    monkeypatch.setattr(solver.run, "__version__", "99.0")        # the version the tag is built from
    scene, sim = prepare(cfg, out)
    with caplog.at_level(logging.WARNING, logger="solver"):
        assert not sim.checkpoint.load(sim)
    assert sim.model.steps == 0
    assert "solver version" in caplog.text and "'99.0'" in caplog.text
    assert "time step" not in sim.checkpoint.mismatch


# ---------------------------------------------------------------- 4. whole steps per beat

def test_steps_for_keeps_whole_steps_per_beat():
    from solver.run import steps_for
    dt, n = steps_for(1 / 333.3, 2.5, period=1.0)
    assert dt == 1.0 / 334 and n == math.ceil(2.5 * 334)
    assert 2.5 <= n * dt < 2.5 + dt
    dt, n = steps_for(1 / 333.3, 3.0, period=1.0)         # whole beats: exactly
    assert dt == 1.0 / 334 and n == 3 * 334
    dt, n = steps_for(0.3, 1.0)                            # no period: dt lowered to hit t_end
    assert n == 4 and dt == 0.25


def test_period_scene_t_end_off_the_step_grid_keeps_whole_steps_per_beat():
    """fhn_cable has a period (one beat = one time unit): t_end = 2.5 beats at dt = 1/333 is 832.5 steps."""
    cfg = resolve({"scene": {"type": "fhn_cable"}, "time": {"dt": 1 / 333, "t_end": 2.5}})
    scene, sim = prepare(cfg)
    per_beat = scene.period / sim.dt
    assert per_beat == pytest.approx(round(per_beat), abs=1e-9) and round(per_beat) == 333
    assert 2.5 <= sim.n_steps * sim.dt < 2.5 + sim.dt
    assert sim.t_end == sim.n_steps * sim.dt


def test_racetrack_t_end_off_the_step_grid_keeps_whole_steps_per_beat():
    cfg = resolve({"scene": {"type": "racetrack"}, "grid": {"n": 64}, "time": {"dt": 1 / 1001, "t_end": 2.5}})
    scene, sim = prepare(cfg)
    per_beat = scene.period / sim.dt
    assert per_beat == pytest.approx(1001, abs=1e-9)
    assert 2.5 <= sim.n_steps * sim.dt < 2.5 + sim.dt


def test_run_records_the_t_end_reached(tmp_path):
    from solver.run import run
    cfg = resolve({"scene": {"type": "fhn_cable"}, "time": {"dt": 1 / 333, "t_end": 0.05}, "output": {"every": 5}})
    ds = run(cfg, str(tmp_path / "c.nc"))
    assert ds.attrs["steps"] == 17 and ds.attrs["t_end_requested"] == 0.05
    assert ds.attrs["t_end_reached"] == pytest.approx(17 / 333, rel=1e-12)
    assert ds.attrs["dt"] == 1 / 333


# ---------------------------------------------------------------- 5. NetCDF: CF time, MAC coordinates

def _tg_file(run_cli, layout, fields=("u", "v", "p", "omega"), n=64):
    raw = {"scene": {"type": "taylor_green"}, "grid": {"n": n, "layout": layout}, "fluid": {"mu": 0.01},
           "time": {"dt": 0.002, "t_end": 0.02}, "output": {"every": 5, "fields": list(fields), "fields_every": 5}}
    p, out = run_cli(raw, name=f"tg_{layout}.nc")
    assert p.returncode == 0, p.stderr
    return out


@pytest.mark.parametrize("layout", LAYOUTS)
def test_fields_stored_on_their_own_grid_points(run_cli, layout):
    """Each stored field equals the exact Taylor-Green field at the coordinates the file gives it."""
    out = _tg_file(run_cli, layout)
    ds = xr.open_dataset(out)
    k, nu = 2 * np.pi, 0.01
    stag = layout == "staggered"
    expect_dims = {"velocity_x": ("y", "x_face" if stag else "x"), "velocity_y": ("y_face" if stag else "y", "x"),
                   "pressure": ("y", "x"), "vorticity": ("y_face", "x_face") if stag else ("y", "x")}
    h = 1.0 / 64
    for name, dims in expect_dims.items():
        assert ds[name].dims == ("field_time",) + dims, name
    for d in ("x_face", "y_face") if stag else ():
        assert np.allclose(ds[d].values, np.arange(64) * h + h / 2), d
    for t_idx in (1, -1):
        t = float(ds.field_time[t_idx])
        F = np.exp(-2 * nu * k * k * t)

        def grid(name):
            da = ds[name].isel(field_time=t_idx)
            Y, X = np.meshgrid(da[da.dims[0]].values, da[da.dims[1]].values, indexing="ij")
            return da.values, X, Y
        u, X, Y = grid("velocity_x")
        assert np.abs(u - np.sin(k * X) * np.cos(k * Y) * F).max() < 1e-3
        v, X, Y = grid("velocity_y")
        assert np.abs(v + np.cos(k * X) * np.sin(k * Y) * F).max() < 1e-3
        w, X, Y = grid("vorticity")
        w_exact = 2 * k * np.sin(k * X) * np.sin(k * Y) * F
        assert np.abs(w - w_exact).max() < 1e-2 * np.abs(w_exact).max()
        p, X, Y = grid("pressure")
        p_exact = 0.25 * (np.cos(2 * k * X) + np.cos(2 * k * Y)) * F * F     # rho = 1
        assert np.abs(p - p_exact).max() < 1e-2 * np.abs(p_exact).max()


def test_time_coordinates_are_cf_valid_and_decode_quietly(run_cli):
    out = _tg_file(run_cli, "staggered", fields=("u",), n=32)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ds = xr.open_dataset(out)               # default decode_times / decode_cf
        ds.load()
    # CF-1.10 but for the clocks (no epoch, so no "<unit> since <date>"): not claimed (solver/README.md)
    assert ds.attrs["Conventions"] == "heartpump-1" and "CF-1.10 except" in ds.attrs["conventions_note"]
    for name in ("time", "field_time"):
        attrs = ds[name].attrs
        # not a CF time coordinate: CF gives standard_name time and axis T only with units "<unit> since <epoch>"
        assert "standard_name" not in attrs and "axis" not in attrs and not re.search(r"\bsince\b", attrs["units"])
        assert ds[name].dtype.kind == "f" and "long_name" in attrs, attrs
        assert attrs["units"] == "1" and attrs["physical_dimension"] == "T", attrs
        assert "_FillValue" not in ds[name].encoding           # CF 2.5.1: none on a coordinate
