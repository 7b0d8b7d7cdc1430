"""`python -m solver movie` on files it cannot draw: exit 2 naming what is missing, no traceback, nothing
written, the file closed. `python -m solver draw`: its axes say what is plotted."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr
import yaml

from conftest import ROOT


def movie(path, out):
    return subprocess.run([sys.executable, "-m", "solver", "movie", str(path), "--out", str(out)], cwd=ROOT,
                          capture_output=True, text=True)


def fake_run(path, scene="racetrack", time=True, markers=True, config=True):
    """A tiny file shaped like a racetrack run (2 marker frames of 4 points), with parts left out."""
    pts = 4
    ds = xr.Dataset({"u_star": ("time", np.zeros(3)), "v": (("cable_time", "station"), np.zeros((2, 2)))},
                    coords={"time": [0.0, 0.5, 1.0], "cable_time": [0.0, 1.0], "station": [0.25, 0.75]})
    if markers:
        ds["X"] = (("marker_time", "point"), np.random.default_rng(0).uniform(size=(2, pts)))
        ds["Y"] = (("marker_time", "point"), np.random.default_rng(1).uniform(size=(2, pts)))
        ds["group"] = ("point", np.array(["flexible_outer", "flexible_outer", "flexible_inner", "flexible_inner"]))
        ds = ds.assign_coords(marker_time=[0.0, 1.0])
    if not time:
        ds = ds.drop_vars(["u_star", "time"])
    if config:
        ds.attrs["config"] = json.dumps({"scene": {"type": scene}})
    ds.to_netcdf(path)
    return path


@pytest.mark.parametrize("kind,expected", [
    ("yaml", "not a NetCDF run file"),
    ("no_time", "not a solver run: it has no `time` coordinate"),
    ("no_config", "not a solver run: it has no `config` attribute"),
    ("ellipse", "a run of scene.type ellipse: the movie draws a racetrack run"),
    ("no_markers", "the run stored no markers: set output.markers: true"),
    ("missing", "no such file"),
])
def test_movie_refuses_what_it_cannot_draw(tmp_path, kind, expected):
    path = tmp_path / "run.nc"
    if kind == "yaml":
        path = tmp_path / "cfg.yaml"
        path.write_text(yaml.safe_dump({"scene": {"type": "racetrack"}}))
    elif kind == "no_time":
        fake_run(path, time=False)
    elif kind == "no_config":
        fake_run(path, config=False)
    elif kind == "ellipse":
        fake_run(path, scene="ellipse")
    elif kind == "no_markers":
        fake_run(path, markers=False)
    out = tmp_path / "m.gif"
    p = movie(path, out)
    assert p.returncode == 2 and "Traceback" not in p.stderr, p.stderr
    assert f"error: {path}: {expected}" in p.stderr, p.stderr
    assert not out.exists() and not [f for f in os.listdir(tmp_path) if f.startswith(".")]


def test_movie_of_an_ellipse_run_with_markers_exit_2(run_cli, tmp_path):
    """The reported case: a real ellipse run at N = 32 that stored markers (old: KeyError 'flexible_outer')."""
    p, out = run_cli({"scene": {"type": "ellipse"}, "grid": {"n": 32}, "time": {"t_end": 0.005},
                      "output": {"markers": True, "markers_every": 1}})
    assert p.returncode == 0, p.stderr
    m = movie(out, tmp_path / "m.gif")
    assert m.returncode == 2 and "Traceback" not in m.stderr, m.stderr
    assert "a run of scene.type ellipse" in m.stderr and not (tmp_path / "m.gif").exists()


def open_fds(path):
    """File descriptors of this process open on `path`."""
    real = os.path.realpath(path)
    fds = []
    for fd in os.listdir("/proc/self/fd"):
        try:
            if os.path.realpath(os.readlink(f"/proc/self/fd/{fd}")) == real:
                fds.append(fd)
        except OSError:
            pass
    return fds


@pytest.mark.skipif(not os.path.isdir("/proc/self/fd"), reason="needs /proc")
def test_movie_closes_the_run_file(tmp_path):
    """Refused or drawn, the movie leaves the run file closed."""
    from solver import movie as mv
    from solver.picture import NoMarkers
    bare = fake_run(tmp_path / "bare.nc", markers=False)
    with pytest.raises(NoMarkers):
        mv.make(str(bare), str(tmp_path / "b.gif"))
    assert open_fds(bare) == []
    good = fake_run(tmp_path / "good.nc")
    assert mv.make(str(good), str(tmp_path / "g.gif")) == 2
    assert open_fds(good) == [] and os.path.getsize(tmp_path / "g.gif") > 0


SCALE = 0.015                       # a box of side 0.015 (every length of the default racetrack scaled)


def test_draw_axes_are_the_config_lengths(tmp_path, monkeypatch):
    """With grid.length 0.015 the geometry spans [0, 0.015]: the axes say x and y (not x / L: nothing is
    divided by the box side), and the drawn points lie at the positions the structure has."""
    from solver.config import resolve
    import matplotlib.figure
    from solver.draw import draw
    from solver.scenes.racetrack import build_structure
    sc = {k: v * SCALE for k, v in {"diameter": 0.1, "inner_radius": 0.1, "straight_length": 0.4,
                                    "flexible_length": 0.36, "pericardium_offset": 0.05}.items()}
    cfg = resolve({"scene": {"type": "racetrack", **sc}, "grid": {"n": 64, "length": SCALE}})
    saved = []                                # the figure draw() writes
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", lambda self, *a, **k: saved.append(self))
    draw(cfg, str(tmp_path / "g.png"))
    ax = saved[0].axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("x", "y")
    assert ax.get_xlim() == pytest.approx((0, SCALE)) and ax.get_ylim() == pytest.approx((0, SCALE))
    X = build_structure(cfg)[1].X
    drawn = np.concatenate([ln.get_xdata() for ln in ax.lines if len(ln.get_xdata())])
    assert drawn.max() == pytest.approx(X[:, 0].max()) and drawn.max() < SCALE
