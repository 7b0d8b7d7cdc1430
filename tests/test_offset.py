"""grid.offset: the whole structure shifted against the grid by a fraction of a cell. Every point, anchor and the
section diagnostic move by exactly the offset; offset 0 is the unshifted run bit for bit; a whole-cell offset
is an exact symmetry of the periodic grid (the same U*(t) to round-off), while a half cell is another sub-grid
position with another U*(t) (IB kernels are only nearly translation-invariant)."""
import numpy as np
import pytest
import xarray as xr

from solver.config import ConfigError, resolve
from solver.scenes.racetrack import build_model

RACETRACK = {"scene": {"type": "racetrack", "beats": {"min": 1, "average": 1, "transient": 0}},
             "grid": {"n": 64}, "time": {"dt": "auto", "t_end": 0.04}, "output": {"every": 5}}


def model(offset=None, base=RACETRACK):
    cfg = {**base, "grid": {**base["grid"], **({"offset": offset} if offset is not None else {})}}
    return build_model(resolve(cfg))


def test_every_point_anchor_and_the_section_move_by_exactly_the_offset():
    (m0, p0), (m1, p1) = model(), model([0.5, 0.25])
    h = m0.grid.h
    shift = np.array([0.5 * h, 0.25 * h])
    assert np.allclose(m1.X - m0.X, shift, rtol=0, atol=1e-14)
    assert np.allclose(p1.geo.section - p0.geo.section, shift, rtol=0, atol=1e-14)
    t0, t1 = (next(f for f in m.forces if f.name == "targets") for m in (m0, m1))
    assert np.allclose(t1.Y - t0.Y, shift, rtol=0, atol=1e-14)
    # the same structure otherwise: the same points, links and rest lengths
    s0, s1 = (next(f for f in m.forces if f.name == "outer_springs") for m in (m0, m1))
    assert np.array_equal(s0.a, s1.a) and np.allclose(s0.rest, s1.rest, rtol=1e-12)


def test_offset_zero_is_the_unshifted_structure_bit_for_bit():
    (m0, p0), (mz, pz) = model(), model([0.0, 0.0])
    assert np.array_equal(m0.X, mz.X) and np.array_equal(p0.geo.section, pz.geo.section)


def test_ellipse_moves_too_and_structureless_scenes_refuse_the_key():
    base = {"scene": {"type": "ellipse"}, "grid": {"n": 32}}
    from solver.scenes import SCENES
    X0 = SCENES["ellipse"].build(resolve(base)).model.X
    X1 = SCENES["ellipse"].build(resolve({**base, "grid": {"n": 32, "offset": [0.3, -0.7]}})).model.X
    assert np.allclose(X1 - X0, np.array([0.3, -0.7]) / 32, rtol=0, atol=1e-14)
    with pytest.raises(ConfigError, match="grid.offset: not used by scene.type taylor_green"):
        resolve({"scene": {"type": "taylor_green"}, "grid": {"offset": [0.5, 0.0]}})
    with pytest.raises(ConfigError, match="grid.offset: must be two numbers"):
        resolve({**base, "grid": {"offset": [0.5]}})


@pytest.mark.slow
def test_a_whole_cell_is_the_same_run_and_half_a_cell_is_another(run_cli):
    def ustar(offset, name):
        cfg = {**RACETRACK, "grid": {**RACETRACK["grid"], "offset": offset}}
        p, out = run_cli(cfg, name=name)
        assert p.returncode == 0, p.stderr
        with xr.open_dataset(out) as ds:
            return ds.u_star.values
    u0, u1, uh = ustar([0.0, 0.0], "o0.nc"), ustar([1.0, 1.0], "o1.nc"), ustar([0.5, 0.5], "oh.nc")
    scale = np.abs(u0).max()
    assert np.abs(u1 - u0).max() <= 1e-8 * scale          # a grid translation: round-off only
    assert np.abs(uh - u0).max() >= 1e-4 * scale           # a sub-grid position: another realisation


def test_the_offset_set_and_a_level_of_several_offsets():
    """OFFSETS: 0 first (the unshifted run), then distinct points of the cell; a level of K offsets is their mean
    with 95 % half-width √((t(0.975, K−1)·s/√K)² + rms(s_i)²/K), by hand."""
    import math
    from scipy import stats
    from analysis.tier.offsets import OFFSETS, level, offsets, spread
    assert OFFSETS[0] == (0.0, 0.0) and len(set(OFFSETS)) == len(OFFSETS)
    assert all(0 <= x < 1 and 0 <= y < 1 for x, y in OFFSETS) and offsets(4) == OFFSETS[:4]
    with pytest.raises(ValueError, match="k must be"):
        offsets(0)
    m, e = [-0.0205, -0.0244, -0.0221, -0.0261], [0.001, 0.0, 0.0005, 0.001]
    lv = level(m, e)
    s = np.std(m, ddof=1)
    assert lv["mean"] == pytest.approx(np.mean(m)) and lv["offset_sd"] == pytest.approx(s)
    assert lv["error"] == pytest.approx(math.hypot(stats.t.ppf(0.975, 3) * s / 2, math.sqrt(np.mean(np.square(e)) / 4)))
    assert level([0.1], [0.003]) == {"mean": 0.1, "offset_sd": pytest.approx(float("nan"), nan_ok=True),
                                     "error": 0.003, "offsets": 1}
    rows = [{"D": 0.1, "Wo": 1.0, "stiffness": 1.0, "N": 192, "offset": str(o), "mean_u_star": x,
             "stat_error_u_star": y} for o, x, y in zip(OFFSETS, m, e)]
    t = spread(rows).iloc[0]
    assert t.offsets == 4 and t.range == pytest.approx(0.0056) and t.level_error95 == pytest.approx(lv["error"])
