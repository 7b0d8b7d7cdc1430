"""Figures from synthetic runs and tables: what is drawn, not the physics."""
import math

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from analysis.figures import mean_ustar, ustar_time


def write_run(path, beats, **attrs):
    """A run NetCDF with `beats` beats of a sine U*(t) at f = 1 and the given attributes."""
    t = np.linspace(0.0, beats, 40 * beats, endpoint=False)
    a = {"scene_D": 1.0, "scene_womersley": 1.0, "scene_frequency": 1.0, "beats_used": beats,
         "mean_u_star": 0.1, "periodic_tolerance_met": 1, "stokes_layer_cells": 3.0, **attrs}
    a = {k: v for k, v in a.items() if v is not None}
    xr.Dataset({"u_star": ("time", 0.1 + np.sin(2 * np.pi * t))}, coords={"time": t}, attrs=a).to_netcdf(path)
    return str(path)


def outputs(tmp_path, name):
    return [str(tmp_path / "fig" / f"{name}.png"), str(tmp_path / "fig" / f"{name}.pdf")]


def assert_written(outs):
    for o in outs:
        with open(o, "rb") as fh:
            assert len(fh.read()) > 1000, o


def test_ustar_time_whole_run_and_inset_on_last_beat_of_shortest(tmp_path):
    runs = [write_run(tmp_path / "a.nc", 3, scene_womersley=0.1), write_run(tmp_path / "b.nc", 6, scene_womersley=10.0)]
    outs = outputs(tmp_path, "ustar_time")
    fig = ustar_time.plot(runs, "scene_womersley", "test", outs, beats_shown=1)
    assert_written(outs)
    ax = fig.axes[0]
    x0, x1 = ax.get_xlim()
    assert x0 == 0.0 and x1 >= 6.0 - 1 / 40 - 1e-12           # from t* = 0 to the end of the longest run
    assert min(line.get_xdata()[0] for line in ax.lines if len(line.get_xdata()) > 2) == 0.0
    assert len(ax.child_axes) == 1
    assert ax.child_axes[0].get_xlim() == pytest.approx((2.0, 3.0))   # last complete beat of the 3-beat run


def test_ustar_time_inset_chosen_beats(tmp_path):
    runs = [write_run(tmp_path / "a.nc", 4), write_run(tmp_path / "b.nc", 5, scene_D=10.0)]
    fig = ustar_time.plot(runs, "scene_D", "test", outputs(tmp_path, "diff"), beats_shown=2, inset_beat=2)
    assert fig.axes[0].child_axes[0].get_xlim() == pytest.approx((1.0, 3.0))
    fig = ustar_time.plot(runs, "scene_D", "test", outputs(tmp_path, "diff"), beats_shown=2)
    assert fig.axes[0].child_axes[0].get_xlim() == pytest.approx((2.0, 4.0))
    assert fig.axes[0].child_axes[0].get_title() == "beats 3–4 (last complete of the shortest run)"
    short = ustar_time.load([write_run(tmp_path / "c.nc", 1, beats_used=0)])     # no complete beat (smoke runs)
    t0, t1 = ustar_time.inset_window(short)
    assert t0 == 0.0 and t1 == pytest.approx(float(short[0].time.values[-1]))


def test_ustar_time_flags_in_legend_and_dashed(tmp_path):
    old = dict(stokes_layer_cells=None, fluid_mu=0.0157, fluid_rho=1.0, grid_length=1.0, grid_n=128)
    runs = [write_run(tmp_path / "ok.nc", 3, scene_womersley=0.1, stat_error_u_star=0.012),
            write_run(tmp_path / "np.nc", 3, scene_womersley=1.0, periodic_tolerance_met=0),
            write_run(tmp_path / "un.nc", 3, scene_womersley=10.0, stokes_layer_cells=0.3),
            write_run(tmp_path / "old.nc", 3, scene_womersley=20.0, **old),
            write_run(tmp_path / "none.nc", 3, scene_womersley=30.0, stokes_layer_cells=None)]
    fig = ustar_time.plot(runs, "scene_womersley", "test", outputs(tmp_path, "flags"))
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    styles = {line.get_label(): line.get_linestyle() for line in ax.lines if not line.get_label().startswith("_")}
    assert len(labels) == 5
    ok, nonper, unres, older, unknown = labels
    assert "±0.012" in ok and "not periodic" not in ok and "unresolved" not in ok and styles[ok] == "-"
    assert "not periodic" in nonper and "±" not in nonper and styles[nonper] == "--"
    assert "unresolved: Stokes layer 0.3 h" in unres and styles[unres] == "--"
    s = math.sqrt(2 * 0.0157 / (2 * math.pi)) * 128          # computed from the old file's fluid and grid
    assert ustar_time.stokes_cells(xr.open_dataset(runs[3]).attrs) == pytest.approx(s)
    assert (s >= 1) == ("unresolved" not in older)
    assert "Stokes layer unknown" in unknown and styles[unknown] == "--"


def table(tmp_path, rows, name="mean_velocity.csv"):
    path = tmp_path / name
    pd.DataFrame(rows).to_csv(path, index=False)
    return str(path)


def row(D, Wo, stiffness=1.0, mean=0.1, ci=0.01, res=0.02, reproducible=-1, replicate=math.nan, periodic=1,
        variant="base"):
    return {"D": D, "Wo": Wo, "stiffness": stiffness, "variant": variant, "mean_u_star": mean, "stat_error_u_star": ci,
            "resolution_error": res, "error_u_star": res + ci, "reproducible": reproducible,
            "replicate_mean_u_star": replicate, "periodic_tolerance_met": periodic, "stokes_layer_cells": 2.0}


def bars(ax):
    """{(x, y): error-bar half-width} of every error bar drawn (NaN bars left out)."""
    out = {}
    for c in ax.containers:
        data, _, cols = c.lines
        if not cols:
            continue
        for x, y, seg in zip(data.get_xdata(), data.get_ydata(), cols[0].get_segments()):
            if np.all(np.isfinite(seg)):
                out[(round(float(x), 9), round(float(y), 9))] = (seg[1][1] - seg[0][1]) / 2
    return out


def markers(ax, hollow):
    """(x, y) of the round D-series markers, hollow or filled (not the red disagreement rings)."""
    out = set()
    for line in ax.lines:
        if line.get_marker() == "o" and line.get_gid() in ("point", "resolution_unknown") \
                and (line.get_markerfacecolor() == "none") == hollow:
            out |= {(round(float(x), 9), round(float(y), 9)) for x, y in zip(line.get_xdata(), line.get_ydata())}
    return out


def key(r, x="Wo"):
    return round(float(r[x]), 9), round(float(r.mean_u_star), 9)


def test_mean_ustar_vs_wo_bars_are_error_u_star_and_hollow_for_unknown(tmp_path):
    rows = [row(0.1, 0.1, mean=0.01), row(0.1, 1.0, mean=0.02, res=math.nan), row(0.1, 10.0, mean=0.3, periodic=0),
            row(1.0, 0.1, mean=-0.01, ci=0.005), row(1.0, 1.0, mean=-0.05, res=math.nan, ci=0.03),
            row(1.0, 10.0, mean=-0.9, res=0.1, ci=0.2, reproducible=0, replicate=-0.4),
            row(1.0, 1.0, stiffness=2.0, mean=5.0), row(0.1, 1.0, variant="pacemaker_only", mean=7.0)]
    csv = table(tmp_path, rows)
    outs = outputs(tmp_path, "wo")
    ax = mean_ustar.vs_wo(csv, outs).axes[0]
    assert_written(outs)
    df = pd.read_csv(csv)
    df = df[(df.variant == "base") & (df.stiffness == 1.0)]
    known, unknown = df[df.error_u_star.notna()], df[df.error_u_star.isna()]
    drawn = bars(ax)
    assert drawn == pytest.approx({key(r): r.error_u_star for _, r in known.iterrows()}
                                  | {key(r): r.stat_error_u_star for _, r in unknown.iterrows()})
    assert markers(ax, hollow=True) == {key(r) for _, r in unknown.iterrows()}
    assert markers(ax, hollow=False) == {key(r) for _, r in known.iterrows()}
    gid = {line.get_gid(): line for line in ax.lines if line.get_gid()}
    assert list(zip(gid["disagree"].get_xdata(), gid["disagree"].get_ydata())) == [(10.0, -0.9)]
    assert list(zip(gid["replicate"].get_xdata(), gid["replicate"].get_ydata())) == [(10.0, -0.4)]
    assert list(zip(gid["not_periodic"].get_xdata(), gid["not_periodic"].get_ydata())) == [(10.0, 0.3)]
    legend = " | ".join(t.get_text() for t in ax.get_legend().get_texts())
    assert "resolution error unknown" in legend and "two realisations disagree" in legend
    assert "error bars" in ax.get_title()


def test_mean_ustar_old_table_has_no_error_bars(tmp_path):
    rows = [{"D": D, "Wo": Wo, "stiffness": 1.0, "mean_u_star": 0.1 * Wo + D, "periodic_tolerance_met": 1}
            for D in (0.1, 1.0) for Wo in (0.1, 1.0, 10.0)]
    outs = outputs(tmp_path, "old")
    ax = mean_ustar.vs_wo(table(tmp_path, rows), outs).axes[0]
    assert_written(outs)
    assert bars(ax) == {} and not markers(ax, hollow=True)
    assert len(markers(ax, hollow=False)) == 6
    assert "no error bars" in ax.get_title()


def test_mean_ustar_vs_stiffness_variants(tmp_path):
    rows = [row(D, 1.0, stiffness=s, mean=0.01 * s + D) for D in (0.1, 1.0) for s in (0.5, 1.0, 2.0)]
    rows += [row(0.1, 1.0, stiffness=s, mean=-s, res=math.nan, variant="fixed_occlusion") for s in (0.5, 2.0)]
    rows += [row(0.1, 3.0, stiffness=s, mean=9.0) for s in (0.5, 1.0, 2.0)]       # another Wo: not drawn
    csv = table(tmp_path, rows)
    outs = outputs(tmp_path, "stiffness")
    ax = mean_ustar.vs_stiffness(csv, 1.0, outs).axes[0]
    assert_written(outs)
    dashed = [line for line in ax.lines if line.get_linestyle() == "--" and line.get_marker() in ("None", "", None)]
    assert len(dashed) == 1                                     # fixed_occlusion for D = 0.1 only
    assert list(dashed[0].get_xdata()) == [0.5, 1.0, 2.0]       # joined to the shared stiffness-1 run
    assert list(dashed[0].get_ydata()) == [-0.5, 0.1 + 0.01, -2.0]
    assert markers(ax, hollow=True) == {(0.5, -0.5), (2.0, -2.0)}
    assert 9.0 not in {round(float(y), 9) for line in ax.lines for y in line.get_ydata()}
    legend = " | ".join(t.get_text() for t in ax.get_legend().get_texts())
    assert "fixed $k_m$" in legend and "fixed static occlusion" in legend
