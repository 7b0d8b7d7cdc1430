"""`python -m solver movie RUN.nc --out beat.gif|beat.mp4`: one frame per stored marker frame: the tube with
its muscles coloured by activation, the vorticity behind it when the run stored fields, and the U*(t) trace
with a moving cursor. GIF through Pillow (a matplotlib dependency); MP4 through ffmpeg from the optional extra
`movie` (imageio-ffmpeg, which ships an ffmpeg binary in its wheel)."""
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402
from matplotlib import animation  # noqa: E402

from . import picture  # noqa: E402


class MissingExtra(RuntimeError):
    """A writer needs an optional dependency."""


class NotARun(ValueError):
    """The file is not a racetrack run the movie can draw; the message names what is missing."""


RACETRACK_VARS = ("u_star", "cable_time", "v")       # U*(t) and the station potentials the frames draw


def check_run(ds):
    """NotARun unless `ds` is a solver run (a `time` coordinate and the `config` attribute) of scene.type
    racetrack with its series; picture.NoMarkers unless it stored markers."""
    if "time" not in ds or "config" not in ds.attrs:
        missing = " and no ".join(m for m, ok in (("`time` coordinate", "time" in ds),
                                                  ("`config` attribute", "config" in ds.attrs)) if not ok)
        raise NotARun(f"not a solver run: it has no {missing} (python -m solver run writes both)")
    try:
        stype = json.loads(ds.attrs["config"])["scene"]["type"]
    except (ValueError, TypeError, KeyError):
        raise NotARun("not a solver run: its `config` attribute is not a solver config") from None
    if stype != "racetrack":
        raise NotARun(f"a run of scene.type {stype}: the movie draws a racetrack run (its flexible walls, "
                      "muscles and U*)")
    missing = [v for v in RACETRACK_VARS if v not in ds]
    if missing:
        raise NotARun(f"not a complete racetrack run: no variable {', '.join(missing)}")
    picture.groups(ds)                      # NoMarkers unless the run stored markers
    absent = [w for w in picture.WALLS if w not in set(ds.group.values.astype(str))]
    if absent:
        raise NotARun(f"its markers have no structure group {', '.join(absent)}")


def open_run(path):
    """The run file as an xarray Dataset (close it: a context manager); NotARun when it is no NetCDF file."""
    if not os.path.isfile(path):
        raise NotARun("no such file")
    try:
        return xr.open_dataset(path)
    except (ValueError, OSError) as e:
        raise NotARun(f"not a NetCDF run file ({type(e).__name__}: {e})") from None


def writer(out, fps):
    ext = os.path.splitext(out)[1].lower()
    if ext == ".gif":
        return animation.PillowWriter(fps=fps)
    if ext == ".mp4":
        try:
            import imageio_ffmpeg
        except ImportError:
            raise MissingExtra("an .mp4 movie needs ffmpeg from the optional extra `movie`: "
                               "pip install -e '.[movie]' (imageio-ffmpeg); or write a .gif") from None
        plt.rcParams["animation.ffmpeg_path"] = imageio_ffmpeg.get_ffmpeg_exe()
        return animation.FFMpegWriter(fps=fps, bitrate=2400)
    raise ValueError(f"--out {out}: the movie format must be .gif or .mp4")


def make(run, out, fps=12, dpi=90):
    """Write the movie of `run` (a NetCDF path) to `out`; returns the number of frames. NotARun or
    picture.NoMarkers (nothing written) when the file is not a racetrack run that stored markers."""
    w = writer(out, fps)                    # a bad --out or a missing extra before the file is read
    with open_run(run) as ds:
        check_run(ds)
        return _make(ds, out, w, dpi)


def _make(ds, out, w, dpi):
    frame = picture.box(ds)
    tm = ds.marker_time.values
    fields = "vorticity" in ds
    tf = ds.field_time.values if fields else None
    vmax = picture.vorticity_scale(ds, range(len(tf)), frame) if fields else None
    speed = picture.speed_scale(ds, range(len(tf)), frame) if fields and "velocity_x" in ds else None
    fig = plt.figure(figsize=(8, 5.6))
    ax = fig.add_axes([0.07, 0.36, 0.86, 0.6])
    tr = fig.add_axes([0.1, 0.08, 0.82, 0.2])
    t, u = ds.time.values, ds.u_star.values
    keep = (t >= tm[0] - 1e-12) & (t <= tm[-1] + 1e-12)
    tr.plot(t[keep], u[keep], lw=0.8, color="C0")
    tr.set_xlabel("t / T")
    tr.set_ylabel("U*")
    cursor = tr.axvline(tm[0], color="C3")
    title = (f"D = {float(ds.attrs.get('scene_D', np.nan)):g}, Wo = {float(ds.attrs.get('scene_womersley', np.nan)):g}"
             f", N = {int(ds.attrs.get('grid_n', 0))}")

    def draw(k):
        ax.clear()
        if fields:
            picture.draw_flow(ax, ds, picture.nearest_index(tf, tm[k]), frame, vmax, speed)
        picture.draw_tube(ax, ds, k, picture.activation(picture.station_potential(ds, tm[k])), frame=frame)
        ax.set_title(f"{title}: t = {tm[k]:.3f} T, U* = {np.interp(tm[k], t, u):+.3f}", fontsize=9)
        cursor.set_xdata([tm[k], tm[k]])
        return []
    anim = animation.FuncAnimation(fig, draw, frames=len(tm), blit=False)
    tmp = os.path.join(os.path.dirname(os.path.abspath(out)), "." + os.path.basename(out) + ".part"
                       + os.path.splitext(out)[1])
    try:
        anim.save(tmp, writer=w, dpi=dpi)
        os.replace(tmp, out)
    finally:
        plt.close(fig)
        if os.path.exists(tmp):
            os.remove(tmp)
    return len(tm)
