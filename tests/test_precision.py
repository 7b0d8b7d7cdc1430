"""grid.precision float32: the Eulerian state in single precision, everything Lagrangian, the dt estimate and
every reduction in double. What single precision costs in accuracy, against float64 on the same inputs."""
import numpy as np
import pytest
import xarray as xr

from analysis.verification.stability import attempt, rubber_band
from solver import delta
from solver.config import resolve
from solver.grid import Grid
from solver.run import prepare
from test_fluid import tg_error

LAYOUTS = ["staggered", "collocated"]


def with_precision(raw, precision):
    return {**raw, "grid": {**raw.get("grid", {}), "precision": precision}}


@pytest.mark.parametrize("layout", LAYOUTS)
def test_taylor_green_second_order_in_single_precision(layout):
    e32 = [tg_error(n, layout, precision="float32") for n in (32, 64, 128)]
    e64 = [tg_error(n, layout) for n in (32, 64, 128)]
    orders = np.log2(np.array(e32[:-1]) / np.array(e32[1:]))
    assert np.all(orders >= 1.9), (e32, orders)
    assert np.allclose(e32, e64, rtol=0.02), (e32, e64)    # the discretisation error, not round-off, up to N = 128


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("kernel", ["cosine", "peskin4"])
def test_spread_interpolate_adjoint_in_single_precision(layout, kernel):
    g = Grid(32, 1.0, layout, height=0.625, precision="float32")
    rng = np.random.default_rng(3)
    X = rng.uniform(0, 1, (40, 2)) * [1.0, 0.625]
    F = rng.standard_normal((40, 2))
    f = g.real_array(2)
    u = rng.standard_normal((2,) + g.shape).astype(np.float32)
    kid = delta.kernel_id(kernel)
    delta.spread(X, F, f[0], f[1], g.h, kid, g.offsets)
    U = np.zeros((40, 2))
    delta.interpolate(u[0], u[1], X, U, kid, g.h, g.offsets)
    lhs = float(np.sum(f.astype(np.float64) * u)) * g.h**2
    rhs = float(np.sum(F * U))
    assert f.dtype == np.float32 and abs(lhs - rhs) <= 1e-5 * np.sum(np.abs(F * U)), (lhs, rhs)


def area_drift(raw):
    scene, sim = prepare(resolve(raw))
    sim.run()
    a = np.abs(np.array(scene.recorders[0].data["area_change"]))
    return a.max()


@pytest.mark.parametrize("raw", [
    {"scene": {"type": "ellipse", "a": 0.3, "b": 0.2, "stiffness": 1.0}, "grid": {"n": 128},
     "fluid": {"mu": 0.01}, "time": {"dt": "auto", "t_end": 0.4}, "output": {"every": 20}},
    {**rubber_band(64), "time": {"t_end": 0.5}}], ids=["relaxing-ellipse", "rubber-band"])
def test_membrane_area_drift_within_twice_double(raw):
    d32, d64 = area_drift(with_precision(raw, "float32")), area_drift(with_precision(raw, "float64"))
    assert d32 <= 2 * d64 and d64 <= 2 * d32, (d32, d64)


RACETRACK = {"scene": {"type": "racetrack", "D": 100.0, "womersley": 1.0,
                       "beats": {"min": 1, "average": 1, "transient": 0}},
             "grid": {"n": 64}, "time": {"t_end": 0.5}, "output": {"every": 10}}


def racetrack(precision, tmp_path, name, output=None, **time):
    from solver.run import run
    out = str(tmp_path / f"{name}.nc")
    raw = with_precision({**RACETRACK, "time": {**RACETRACK["time"], **time},
                          "output": {**RACETRACK["output"], **(output or {})}}, precision)
    run(resolve(raw), out)
    return xr.open_dataset(out)


def test_racetrack_flow_and_leakage_match_double(tmp_path):
    fields = {"fields": ["u"], "fields_every": 10, "keep_last": 0.05}     # the last few velocity fields
    a, b = racetrack("float32", tmp_path, "f32", fields), racetrack("float64", tmp_path, "f64", fields)
    assert (a.attrs["grid_precision"], b.attrs["grid_precision"]) == ("float32", "float64")
    assert a.attrs["dt"] == b.attrs["dt"]                          # the dt estimate is made in double
    assert float(np.abs(a.u_star - b.u_star).max()) < 1e-3
    from analysis.runs.beats import summary
    da, db = float(summary(a)["area_drift"]), float(summary(b)["area_drift"])
    assert abs(da - db) <= 0.1 * abs(db), (da, db)                 # leakage unchanged within 10 %
    assert a.velocity_x.shape == b.velocity_x.shape and a.velocity_x.shape[0] >= 2
    assert float(np.abs(a.velocity_x - b.velocity_x).max()) <= 1e-3 * float(np.abs(b.velocity_x).max())


@pytest.mark.parametrize("scheme", ["ab3", "midpoint"])
@pytest.mark.parametrize("layout", LAYOUTS)
def test_box_mean_is_reduced_and_built_up_in_double(scheme, layout):
    """float32 grid: the box-mean velocity is the float64 mean of the stored field, and under mean_mode free
    it builds up in double: a uniform push of Δt·f = 1e-7 per step on ū ≈ 1 (below the float32 resolution of
    ū, so a complex64 k = 0 mode loses it) gives the box mean of the same float64 run. The flow is a random
    shear u(y), v = 0, for which N = 0 exactly: the box mean grows by Δt·f per step, nothing else."""
    from solver.fluid import Fluid
    rng = np.random.default_rng(5)
    g32, g64 = Grid(32, 1.0, layout, precision="float32"), Grid(32, 1.0, layout)
    u0 = np.repeat((1.0 + 0.5 * rng.standard_normal((32, 1))), 32, axis=1).astype(np.float32)   # same in both
    v0 = np.zeros_like(u0)
    runs = []
    for g in (g32, g64):
        fl = Fluid(g, 1.0, 0.01, scheme=scheme)
        fl.set_velocity(u0, v0)
        runs.append(fl)
    a, b = runs
    assert a.box_mean_velocity.dtype == np.float64
    assert np.allclose(a.box_mean_velocity, a.u.astype(np.float64).mean(axis=(1, 2)), rtol=0, atol=1e-15)
    assert np.allclose(a.box_mean_velocity, b.box_mean_velocity, rtol=0, atol=1e-15)
    dt, push = 1e-3, 1e-4
    for _ in range(40):
        for fl in runs:
            f = fl.grid.real_array(2)
            f[0] = push
            fl.step(dt, f)
    expect = b.box_mean_velocity
    assert abs(expect[0] - u0.astype(np.float64).mean() - 40 * dt * np.float32(push)) < 1e-12
    assert np.allclose(a.box_mean_velocity, expect, rtol=0, atol=1e-8), (a.box_mean_velocity - expect)


def test_single_precision_is_deterministic():
    """Two float32 runs give the same bits (the bitwise continuation of a saved state is
    tests/test_racetrack.py::test_state_round_trip_continues_bitwise, run in both precisions)."""
    cfg = resolve(with_precision({**RACETRACK, "time": {"t_end": 0.05}}, "float32"))
    models = []
    for _ in range(2):
        scene, sim = prepare(cfg)
        for _ in range(50):
            scene.model.step(sim.dt)
        models.append(scene.model)
    a, b = models
    assert a.fluid.uh.dtype == np.complex64 and a.f.dtype == np.float32 and a.X.dtype == np.float64
    assert np.array_equal(a.X, b.X) and np.array_equal(a.fluid.uh, b.fluid.uh)


@pytest.mark.parametrize("raw", [rubber_band(64), {**RACETRACK, "scene": {**RACETRACK["scene"], "womersley": 30.0,
                                                                          "stiffness": 100.0},
                                                   "time": {"t_end": 0.25}}], ids=["rubber-band", "racetrack-stiff"])
def test_dt_auto_limits_hold_in_single_precision(raw):
    """The dt: auto matrix's criterion in float32: auto completes, 1.25 auto completes, 2 auto blows up, and
    auto is the float64 run's step."""
    raw32 = with_precision(raw, "float32")
    auto = attempt(raw32)
    assert auto["completed"] == 1, auto["reason"]
    assert auto["dt"] == attempt(raw, steps=1)["dt"]                    # the float64 step
    assert attempt({**raw32, "time": {**raw32["time"], "dt": 1.25 * auto["dt"]}})["completed"] == 1
    bad = attempt({**raw32, "time": {**raw32["time"], "dt": 2.0 * auto["dt"]}})
    assert bad["completed"] == 0 and "blow-up" in bad["reason"]
