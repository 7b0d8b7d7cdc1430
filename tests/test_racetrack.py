"""Racetrack scene: geometry invariants, a short coarse run, kill-and-resume, determinism, refusals."""
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr
import yaml

from analysis.runs.beats import summary
from conftest import ROOT
from solver.config import resolve
from solver.scenes.racetrack import build_structure, mu_from_womersley

BASE = {"scene": {"type": "racetrack", "D": 100.0, "womersley": 1.0}, "grid": {"n": 64},
        "time": {"t_end": 0.2}, "output": {"every": 20}}


@pytest.fixture(scope="module")
def geometry():
    cfg = resolve(BASE)
    return cfg, *build_structure(cfg)


def test_walls_closed_and_evenly_spaced(geometry):
    cfg, geo, st, idx = geometry
    for wall in ("outer", "inner"):
        P = st.X[idx[wall]]
        gaps = np.linalg.norm(np.roll(P, -1, 0) - P, axis=1)       # includes the closing link
        assert gaps.max() < 1.05 * st.ds and gaps.min() > 0.5 * st.ds, (wall, gaps.min(), gaps.max())
    assert abs(st.ds - 0.5 * cfg["grid"]["length"] / cfg["grid"]["n"]) < 1e-15


def test_pericardium_offset_and_caps(geometry):
    cfg, geo, st, idx = geometry
    off, c = cfg["scene"]["pericardium_offset"], geo.c
    P = st.X[st.groups["pericardium"]]
    ys = np.unique(np.round(P[:, 1], 12))
    assert np.isclose(ys.min(), c[1] - geo.R_o - off) and np.isclose(ys.max(), c[1] - geo.R_i + off)
    xs = st.X[st.groups["flexible_outer"], 0]
    assert P[:, 0].min() < xs.min() and P[:, 0].max() > xs.max()     # caps enclose the flexible section
    caps = P[np.isclose(P[:, 0], geo.cap_x[0])]
    assert caps[:, 1].min() < c[1] - geo.R_o and caps[:, 1].max() > c[1] - geo.R_i


def test_muscles_pair_facing_points(geometry):
    cfg, geo, st, idx = geometry
    fo, fi = st.X[st.groups["flexible_outer"]], st.X[st.groups["flexible_inner"]]
    assert len(fo) == len(fi) == len(geo.stations)
    assert np.allclose(fo[:, 0], fi[:, 0])
    assert np.allclose(fi[:, 1] - fo[:, 1], cfg["scene"]["diameter"])


def test_groups_partition_points(geometry):
    cfg, geo, st, idx = geometry
    allidx = np.concatenate(list(st.groups.values()))
    assert sorted(allidx) == list(range(st.nb))
    assert set(st.groups) == {"rigid_outer", "flexible_outer", "rigid_inner", "flexible_inner", "pericardium"}


def test_mu_from_womersley_roundtrip():
    mu = mu_from_womersley(3.0, 0.1, 1.0, 1.0)
    assert np.isclose(0.05 * np.sqrt(2 * np.pi * 1.0 / mu), 3.0)


def test_short_coarse_run(run_cli):
    p, out = run_cli(BASE)
    assert p.returncode == 0, p.stderr
    ds = xr.open_dataset(out)
    for v in ("u_mean", "u_star", "flux", "diameter", "occlusion", "area", "area_change", "cfl", "dt", "v"):
        assert v in ds and np.all(np.isfinite(ds[v].values)), v
        assert ds[v].attrs["units"] and ds[v].attrs["long_name"]
    assert ds.diameter.dims == ("time", "station") and ds.v.dims == ("cable_time", "station")
    assert np.abs(ds.area_change.values).max() < 2e-3
    assert ds.occlusion.values.max() > 0.1              # the pacemaker squeezes the tube
    for a in ("scene_D", "scene_womersley", "scene_stiffness", "git_commit", "solver_version", "config", "mu",
              "k_m", "steps", "dt"):
        assert a in ds.attrs, a
    for a in ("mean_u_star", "ci95_u_star", "stat_method", "beats_used", "cells_across_tube"):
        assert a not in ds.attrs, f"{a}: statistics belong to analysis/runs/beats.py, not to the run's file"
    assert np.isclose(ds.attrs["mu"], mu_from_womersley(1.0, 0.1, 1.0, 1.0))
    s = summary(ds)
    for a in ("mean_u_star", "peak_forward_u_star", "peak_backward_u_star", "net_volume_per_beat",
              "beats_used", "last_beat_change", "periodic_tolerance_met"):
        assert np.isfinite(s[a]), a
    h, nu = 1.0 / BASE["grid"]["n"], ds.attrs["mu"]
    assert np.isclose(s["cells_across_tube"], 0.1 / h)
    assert np.isclose(s["grid_reynolds_max"], ds.cfl.values.max() * h**2 / (ds.attrs["dt"] * nu), rtol=0.05)
    assert np.isclose(s["stokes_layer_cells"], np.sqrt(nu / np.pi) / h)      # √(2ν/ω), ω = 2π
    assert ds.box_mean_velocity.dims == ("time", "component") and ds.net_force.dims == ("time", "component")
    assert np.isfinite(s["box_mean_u_star"]) and s["net_force_max"] > 0


def _cfg_file(tmp_path, raw):
    path = tmp_path / "rt.yaml"
    path.write_text(yaml.safe_dump(raw))
    return str(path)


def test_kill_and_resume_equals_uninterrupted(tmp_path):
    raw = {**BASE, "time": {"t_end": 2.0, "checkpoint_every": 0.3}}
    cfg = _cfg_file(tmp_path, raw)
    full, part = tmp_path / "full.nc", tmp_path / "part.nc"
    cmd = [sys.executable, "-m", "solver", "run", cfg]
    subprocess.run(cmd + ["--out", str(full)], check=True, cwd=ROOT, capture_output=True)
    proc = subprocess.Popen(cmd + ["--out", str(part)], cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    ckpt = tmp_path / "part.nc.ckpt.npz"
    t0 = time.time()
    while not ckpt.exists() and time.time() - t0 < 120:
        time.sleep(0.05)
    time.sleep(0.2)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert ckpt.exists()
    assert not part.exists()                                       # a killed run leaves nothing at --out
    r = subprocess.run(cmd + ["--out", str(part), "--resume"], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "resumed from" in r.stderr
    a, b = xr.open_dataset(full), xr.open_dataset(part)
    xr.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-12)
    assert not ckpt.exists()


@pytest.mark.parametrize("precision", ["float64", "float32"])
@pytest.mark.parametrize("scheme", ["midpoint", "ab2", "ab3"])
def test_state_round_trip_continues_bitwise(scheme, precision):
    """Model state saved after k steps and loaded into a fresh model continues exactly like the uninterrupted
    run (ab2: the kept −N(uⁿ⁻¹) is part of the state), and the force grid is zero between steps (the fluid
    step consumes it)."""
    from solver.config import resolve
    from solver.run import prepare
    cfg = resolve({**BASE, "grid": {**BASE.get("grid", {}), "precision": precision},
                   "time": {"t_end": 0.05, "scheme": scheme}})
    scene, sim = prepare(cfg)
    m = scene.model
    for _ in range(30):
        m.step(sim.dt)
        assert not m.f.any()
    state = m.state()
    for _ in range(20):
        m.step(sim.dt)
    scene2, sim2 = prepare(cfg)
    scene2.model.load_state(state)
    for _ in range(20):
        scene2.model.step(sim.dt)
    assert np.array_equal(scene2.model.X, m.X) and np.array_equal(scene2.model.fluid.u, m.fluid.u)


def test_checkpoint_of_another_config_is_not_resumed(tmp_path):
    """A checkpoint left by a different config (or an older state format) must not be resumed: the run
    starts from t = 0 and equals the uninterrupted one."""
    from solver.config import resolve
    from solver.run import prepare
    short = resolve({**BASE, "time": {"t_end": 0.05}})
    other = resolve({**BASE, "scene": {**BASE["scene"], "D": 1.0}, "time": {"t_end": 0.05}})
    out = str(tmp_path / "x.nc")
    scene, sim = prepare(other, out)
    for _ in range(50):
        sim.model.step(sim.dt)
    sim.checkpoint.save(sim)
    scene, sim = prepare(short, out)
    assert sim.checkpoint.exists() and not sim.checkpoint.load(sim) and sim.model.steps == 0
    scene, sim = prepare(other, out)
    assert sim.checkpoint.load(sim) and sim.model.steps == 50


def test_deterministic(run_cli, tmp_path):
    p1, o1 = run_cli(BASE, name="a.nc")
    p2, o2 = run_cli(BASE, name="b.nc")
    assert p1.returncode == 0 and p2.returncode == 0
    xr.testing.assert_equal(xr.open_dataset(o1), xr.open_dataset(o2))


@pytest.mark.parametrize("override,key", [
    ({"womersley": 0.0}, "scene.womersley"),
    ({"womersley": -1.0}, "scene.womersley"),
    ({"D": -0.5}, "scene.D"),
    ({"straight_length": 0.9}, "scene.straight_length"),
    ({"flexible_length": 0.5}, "scene.flexible_length"),
    ({"pericardium_offset": 0.4}, "scene.pericardium_offset"),
    ({"muscle": {"k_m": -3.0}}, "scene.muscle.k_m"),
    ({"fhn": {"pacemaker": [0.9, 0.95]}}, "scene.fhn.pacemaker"),
    ({"stiffness": 0}, "scene.stiffness"),
])
def test_bad_racetrack_config_refused(run_cli, override, key):
    p, out = run_cli({**BASE, "scene": {**BASE["scene"], **override}})
    assert p.returncode == 2, p.stderr
    assert key in p.stderr
    assert not out.exists()


def test_velocity_fields_and_fhn_potential_both_stored(run_cli):
    """output.fields [u, v] used to die in the NetCDF writer: y velocity `v` vs the FHN potential `v`."""
    raw = {**BASE, "time": {"t_end": 0.002}, "output": {"every": 1, "fields": ["u", "v"], "fields_every": 2}}
    p, out = run_cli(raw)
    assert p.returncode == 0, p.stderr
    ds = xr.open_dataset(out)
    for name, dims in (("velocity_x", ("field_time", "y", "x_face")), ("velocity_y", ("field_time", "y_face", "x"))):
        assert ds[name].dims == dims and ds[name].shape[1:] == (64, 64), name
        assert np.all(np.isfinite(ds[name].values)) and ds[name].attrs["units"] == "1"      # non-dimensional
        assert ds[name].attrs["physical_dimension"] == "L T-1"
    assert ds.v.dims == ("cable_time", "station") and "FHN" in ds.v.attrs["long_name"]


def test_output_name_clash_refused_before_first_step(monkeypatch):
    """The old field names again: the clash is a ConfigError from prepare, naming the name and both recorders."""
    from solver import scenes
    from solver.config import ConfigError
    from solver.run import prepare
    monkeypatch.setitem(scenes.FIELD_META, "v", ("v", "L T-1", "y velocity"))
    cfg = resolve({**BASE, "output": {"fields": ["v"]}})
    with pytest.raises(ConfigError) as e:
        prepare(cfg)
    msg = str(e.value)
    assert "NetCDF name 'v'" in msg and "recorder 'cable_time'" in msg and "recorder 'field_time'" in msg


def test_output_names_checked_without_sampling():
    """Generic check: clashing variables, a variable named like a coordinate, a dimension without coordinate."""
    from solver.config import ConfigError
    from solver.scenes import Scene, add_output_recorders
    from solver.simulation import Recorder

    def never(model):
        raise AssertionError("sampled before the check")
    recs = [Recorder("time", 1, never, {"a": ((), "1", "a"), "s": ((), "1", "s")}),
            Recorder("other_time", 1, never, {"a": (("q",), "1", "a again")})]
    scene = Scene(object(), "stub", recs, coords={"s": ([0.0], {})})
    cfg = resolve({"scene": {"type": "taylor_green"}})
    with pytest.raises(ConfigError) as e:
        add_output_recorders(scene, cfg)
    errs = e.value.errors
    assert any("'a'" in m and "recorder 'time'" in m and "recorder 'other_time'" in m for m in errs), errs
    assert any("'s'" in m and "a scene coordinate" in m for m in errs), errs
    assert any("dimension 'q'" in m for m in errs), errs


def max_target_displacement(support, t_end=0.3):
    """Largest |X − Y| / h of the rigid points over a short N = 64 run."""
    from solver.run import prepare
    from solver.simulation import Recorder
    cfg = resolve({"scene": {"type": "racetrack", "rigid_support": support}, "grid": {"n": 64},
                   "time": {"t_end": t_end}})
    scene, sim = prepare(cfg)
    tg = next(f for f in scene.model.forces if f.name == "targets")
    worst = [0.0]

    def sample(m):
        worst[0] = max(worst[0], float(np.abs(m.X[tg.idx] - tg.Y).max() / m.grid.h))
        return {}
    sim.recorders.append(Recorder("time", 10, sample, {}))
    sim.run()
    return worst[0]


def test_rigid_support_keeps_the_tethers_in_place():
    """The walls' tension no longer pulls the tether targets: the rigid parts move less (measured at N = 64 over
    0.3 beat: 0.045 h -> 0.026 h; at N = 128 over 3 beats 0.18 h -> 0.044 h)."""
    pulled, held = max_target_displacement(False), max_target_displacement(True)
    assert held < 0.7 * pulled and held < 0.05


def test_fhn_state_periodicity_is_recorded():
    """At D = 0.1 pulses outlive a beat and pile up on the cable (2, 2, 4, 4 at the starts of beats 1-4), so the
    FHN state does not repeat even when U* does; the run records both."""
    from solver.run import dataset, prepare
    from solver.scenes.racetrack_stop import active_pulses
    assert active_pulses([0, 0.5, 0.5, 0, 0.4, 0, 0, 0.9]) == 3 and active_pulses([0.5, 0, 0]) == 1
    cfg = resolve({"scene": {"type": "racetrack", "D": 0.1, "beats": {"min": 4}}, "grid": {"n": 64},
                   "time": {"t_end": 4.0}, "output": {"every": 50}})
    scene, sim = prepare(cfg)
    sim.run()
    ds = dataset(scene, sim, cfg)
    pulses = ds.active_pulses.values
    assert np.allclose(ds.beat_time.values, [0, 1, 2, 3, 4]) and pulses[0] == 0 and pulses[-1] > pulses[1] >= 1
    s = summary(ds)
    assert s["fhn_periodic"] == 0 and s["fhn_state_change"] > 0.1
    assert ds.v_cable.dims == ("beat_time", "cable_node") and ds.v_cable.attrs["units"]
    impulse = np.diff(ds.muscle_impulse.values)
    assert np.all(impulse > 0) and np.isclose(s["muscle_impulse_last_beat"], impulse[-1])


def test_muscle_region_perturbation_and_stiffness_exponent():
    """region: only the chosen muscles contract; perturbation: a seeded O(amplitude·h) wall displacement;
    stiffness_exponent 1: k_m ∝ stiffness (static occlusion unchanged, since every structural force scales)."""
    from solver.run import prepare
    def build(**scene):
        cfg = resolve({"scene": {"type": "racetrack", "D": 100.0, **scene}, "grid": {"n": 64}, "time": {"t_end": 0.05}})
        return prepare(cfg)
    scene, sim = build(muscle={"region": "pacemaker", "k_m": 1000.0})
    drv = scene.model.drivers[0]
    for _ in range(300):                                  # into the stimulus: pacemaker muscles active
        scene.model.step(sim.dt)
    k = next(f for f in scene.model.forces if f.name == "muscles").stiffness
    assert np.all(k[drv.active == 0] == 0) and np.all(k[drv.active > 0] > 0) and 0 < drv.active.sum() < len(k) / 5
    assert np.isclose(drv.impulse, drv.impulse_station.sum()) and drv.impulse > 0
    X0 = build()[0].model.X.copy()
    Xa, Xb = build(perturbation={"amplitude": 0.1, "seed": 1})[0].model.X, build(perturbation={"amplitude": 0.1, "seed": 1})[0].model.X
    h = 1.0 / 64
    moved = np.linalg.norm(Xa - X0, axis=1)
    assert np.array_equal(Xa, Xb) and 0.05 * h < moved.max() < 0.5 * h and np.count_nonzero(moved) < len(X0) / 2
    k1 = build(muscle={"k_m": 1000.0, "stiffness_exponent": 1.0}, stiffness=2.0)[0].model.drivers[0].k_m
    k0 = build(muscle={"k_m": 1000.0, "stiffness_exponent": 0.0}, stiffness=2.0)[0].model.drivers[0].k_m
    assert k1 == pytest.approx(2 * k0)


def test_box_mean_velocity_follows_the_net_force_and_the_mean_mode():
    """The box frame, recorded: with fluid.mean_mode free the box-mean velocity is the time integral of the net
    Lagrangian force over ρL² (the targets' reaction: every other force sums to zero); with zero it stays 0."""
    from solver.run import dataset, prepare
    out = {}
    for mode in ("free", "zero"):
        cfg = resolve({**BASE, "fluid": {"mean_mode": mode}, "time": {"t_end": 0.05}, "output": {"every": 1}})
        scene, sim = prepare(cfg)
        sim.run()
        out[mode] = dataset(scene, sim, cfg)
    free, zero = out["free"], out["zero"]
    dt = float(free.attrs["dt"])
    F = free.net_force.values[1:]                       # the force of step k, recorded after it
    integral = np.cumsum(F, axis=0) * dt               # ρ = 1, L = 1
    assert np.abs(F).max() > 1e-3                      # the targets react: a net force exists
    assert np.allclose(free.box_mean_velocity.values[1:], integral, rtol=1e-6, atol=1e-12)
    assert np.abs(zero.box_mean_velocity.values).max() < 1e-14
