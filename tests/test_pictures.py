"""Pictures of the pump: phases chosen from a synthetic travelling pulse; the movie command on a small run."""
import os
import subprocess
import sys

import numpy as np
import pytest
import yaml
from PIL import Image

from analysis.runs.phases import choose, front
from conftest import ROOT

S = np.linspace(0, 1, 41)                       # stations
PM = S <= 0.1                                   # pacemaker region


def pulse(t, speed, t0=0.05, width=0.04, life=10.0):
    """v(t, s): a pulse fired at the pacemaker at t0 (beat phase) that travels at `speed` (sections per beat)
    and dies after `life` beats of travel: v ≈ 1 on its support, -0.1 behind it."""
    ph = t % 1.0
    pos = speed * np.clip(ph - t0, 0, None)
    alive = (ph >= t0) & (ph - t0 <= life)
    on = np.abs(S[None, :] - np.minimum(pos, 1.0)[:, None]) < width
    return np.where(on & alive[:, None], 1.0, -0.1) * (ph[:, None] < 0.95)


@pytest.mark.parametrize("speed, reach", [(2.0, 1.0), (0.5, 0.45)])
def test_phases_follow_the_pulse(speed, reach):
    """A fast pulse (crosses the section in half a beat) and a slow one that stops (it dies after 0.9 beat at
    0.45 of the section): firing at the pacemaker, mid-tube at half the reach, far end at the reach, rest when
    nothing is active."""
    t = np.linspace(0, 2, 2001)
    life = 0.9 if speed < 1 else 10.0
    v = pulse(t, speed, life=life)
    ph = choose(t, v, S, PM, 1.0, beat=1)
    T = ph["times"]
    assert all(1.0 - 1e-9 <= x <= 2.0 + 1e-9 for x in T.values())
    assert ph["reach"] == pytest.approx(min(reach + 0.04, 1.0), abs=0.03)
    assert T["firing"] - 1.0 <= 0.05 + 0.1 / speed + 1e-3              # the pulse is in the pacemaker region
    assert ph["front"]["mid-tube"] == pytest.approx(max(ph["reach"] / 2, 0.1 + 0.04), abs=0.05)
    assert ph["front"]["far end"] == pytest.approx(ph["reach"], abs=1e-9)
    assert T["firing"] <= T["mid-tube"] <= T["far end"]
    assert (v[np.argmin(np.abs(t - T["rest"]))] <= 0).all()           # at rest: no muscle active


def test_front_is_the_newest_pulse():
    """The front is the far end of the excited stretch nearest the pacemaker: an older pulse further along (the
    previous beat's, still travelling) does not count."""
    v = np.full((4, len(S)), -0.1)
    v[1, 5:9] = 1.0
    v[2, [3, 30]] = 0.8
    v[3, 38:] = 1.0
    f = front(v, S)
    assert np.isnan(f[0]) and f[1] == pytest.approx(S[8]) and f[2] == pytest.approx(S[3]) and f[3] == S[-1]


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("pic")
    cfg = {"scene": {"type": "racetrack", "D": 100.0, "beats": {"min": 1, "average": 1, "transient": 0}},
           "grid": {"n": 64}, "time": {"t_end": 0.06},
           "output": {"every": 10, "markers": True, "markers_every": 40, "fields": ["u", "v", "omega"],
                      "fields_every": 40, "keep_last": 0.04}}
    (d / "c.yaml").write_text(yaml.safe_dump(cfg))
    p = subprocess.run([sys.executable, "-m", "solver", "run", str(d / "c.yaml"), "--out", str(d / "r.nc")],
                       cwd=ROOT, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return d / "r.nc"


def test_keep_last_keeps_the_final_window(small_run):
    import xarray as xr
    ds = xr.open_dataset(small_run)
    tm = ds.marker_time.values
    assert tm[-1] - tm[0] <= 0.04 + 1e-9 and tm[-1] > 0.05 and len(tm) >= 3
    assert np.array_equal(tm, ds.field_time.values) and ds.vorticity.dims == ("field_time", "y_face", "x_face")


def test_movie_writes_one_frame_per_marker_frame(small_run, tmp_path):
    import xarray as xr
    out = tmp_path / "beat.gif"
    p = subprocess.run([sys.executable, "-m", "solver", "movie", str(small_run), "--out", str(out)], cwd=ROOT,
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert Image.open(out).n_frames == len(xr.open_dataset(small_run).marker_time)
    assert not any(f.name.startswith(".") for f in tmp_path.iterdir())          # no partial file left


def test_movie_refuses_a_run_without_markers(small_run, tmp_path):
    import xarray as xr
    bare = tmp_path / "bare.nc"
    xr.open_dataset(small_run).drop_vars(["X", "Y", "group"]).to_netcdf(bare)
    p = subprocess.run([sys.executable, "-m", "solver", "movie", str(bare), "--out", str(tmp_path / "b.gif")],
                       cwd=ROOT, capture_output=True, text=True)
    assert p.returncode == 2 and "output.markers" in p.stderr
    assert not os.path.exists(tmp_path / "b.gif")


def test_schematic_and_flow_figures_from_runs(small_run, tmp_path):
    from analysis.figures import pump
    outs = [str(tmp_path / "s.png")]
    fig, chosen = pump.schematic([small_run], outs)
    assert os.path.getsize(outs[0]) > 10000 and set(chosen[0]["times"]) == {"rest", "firing", "mid-tube", "far end"}
    pump.flow([small_run], [str(tmp_path / "f.png")])
    assert os.path.getsize(tmp_path / "f.png") > 10000
