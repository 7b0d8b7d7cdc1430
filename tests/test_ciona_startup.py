"""analysis.peers.ciona_startup: both codes' first frames over one window, and the order at which the passive neck's
difference shrinks with N."""
import math

import numpy as np
import pytest
import yaml

from analysis.peers import ciona_compare as cc
from analysis.peers import ciona_startup as su
from analysis.peers.ciona_read import BadInput, Frames


def frames(t_beats, f=0.5):
    K = len(t_beats)
    P = np.zeros((K, 4, 2))
    return Frames("heartpump", np.asarray(t_beats) / f, np.zeros((K, 3, 3)), 1.0, P, P, P[:, :2], P[:, :2],
                  (0.0, 1.0), 1.0, f, 0.01, {})


def test_the_order_of_a_difference_that_shrinks_as_a_power_of_the_grid_is_recovered():
    ns = [128, 192, 288]
    assert su.orders(ns, [-3.0 * n ** -1.5 for n in ns]) == pytest.approx([1.5, 1.5])
    assert su.orders(ns, [2.0 * n ** -0.7 for n in ns]) == pytest.approx([0.7, 0.7])
    # a difference that changes sign, or vanishes, has no order
    p = su.orders(ns, [0.01, -0.004, 0.0])
    assert all(math.isnan(x) for x in p)


def test_the_window_keeps_the_frames_up_to_its_end_and_refuses_a_run_that_stops_short():
    fr = frames(np.arange(0, 0.3001, 0.02))
    fr.fhn = (np.arange(0, 0.3001, 0.004) / fr.f, np.zeros(2), np.zeros((76, 2)))
    w = su.window(fr, 0.1)
    assert w.t * w.f == pytest.approx([0, 0.02, 0.04, 0.06, 0.08, 0.1])
    assert w.outer.shape[0] == w.along.shape[0] == w.flex_inner.shape[0] == 6
    assert (w.fhn[0] * w.f).max() == pytest.approx(0.1) and w.fhn[2].shape[0] == 26
    assert len(fr.t) == 16                                            # the run itself is untouched
    # a frame a round-off past the end belongs to the window
    assert len(su.window(frames([0, 0.05, 0.1 + 1e-9, 0.15]), 0.1).t) == 3
    with pytest.raises(BadInput, match="short of the window"):
        su.window(frames([0, 0.02, 0.04]), 0.1)


@pytest.mark.parametrize("text, needle", [("128C=x", "expected N:LABEL=PATH"), ("x:C=a", "expected N:LABEL=PATH"),
                                          ("128:F=a", "label 'F'"), ("128:C@1=a", "tagged"),
                                          ("128:mirror@=a", "tagged"), ("8:C=a", "N >= 16")])
def test_bad_run_entries_are_refused_naming_them(text, needle):
    with pytest.raises(BadInput, match=needle):
        su.parse_entry(text)
    assert su.parse_entry("128:mirror@0.5,0=m.nc") == (128, "mirror@0.5,0", "m.nc")


def field(t, g):
    return {"t_field": list(t), "gap_field": np.asarray(g).tolist()}


def test_the_wall_difference_is_the_rms_and_max_over_stations_and_frames_after_the_start():
    t = np.arange(0, 0.1001, 0.004)
    ga = 1 - 0.1 * np.sin(np.outer(t, su.STATIONS) * 30)
    gb = ga + 0.01 * np.where(su.STATIONS > 0.5, 1.0, -1.0)[None, :]
    gb[0] += 5.0                                     # t = 0 is the same initial wall in both: left out
    rms, mx = su.wall_difference(field(t, ga), field(t, gb))
    assert rms == pytest.approx(0.01) and mx == pytest.approx(0.01)
    # b's frames a little later than a's (the C's come one step after the mirror's): interpolated in time
    rms, _ = su.wall_difference(field(t, ga), field(t + 1e-4, ga))
    assert 0 < rms < 1e-3


def m(neck, u=(), shift=0.0):
    t = np.arange(0, 0.1001, 0.004)
    return {"neck_gap": neck, "neck_s": 0.7, "neck_t": 0.02, "front_gap_reach": 0.8, "front_deep_reach": 0.25,
            "peak_occlusion": 0.74, "frames_per_beat": 250.0, "mean_u_star_beat": list(u),
            **field(t, np.full((t.size, su.STATIONS.size), 0.9 + shift))}


def test_the_table_gives_each_run_against_the_c_the_mirror_spread_and_the_neck_order():
    rows = {n: {"C": m(0.90), "mirror": m(0.90 - 4.0 / n, shift=0.02 * (n == 128)), "mirror@0.5,0": m(0.87 - 4.0 / n),
                "mirror@0,0.5": m(0.91 - 4.0 / n, shift=0.06)} for n in (128, 256)}
    text, nums = su.markdown(rows, 0.1)
    d = nums["vs_c"]["128:mirror"]
    assert d["neck_gap"] == pytest.approx(-4 / 128) and d["wall RMS"] == pytest.approx(0.02)
    assert nums["spread"]["128"]["neck_gap"] == pytest.approx(0.04)
    assert nums["spread"]["128"]["wall RMS vs mirror"] == pytest.approx(0.04)     # the largest copy's
    assert nums["spread"]["128"]["runs"] == 3
    assert nums["neck_order"] == pytest.approx([1.0])
    assert nums["own_grid_change"]["128:mirror"][0] == pytest.approx(0.02)      # its wall 0.02 off the N = 256 one
    assert nums["own_grid_change"]["128:C"][0] == pytest.approx(0.0)
    assert "| 128 | mirror | -0.031 |" in text and "128→256: 1.00" in text


def test_beat_means_enter_the_table_when_the_window_holds_whole_beats():
    rows = {128: {"C": m(0.9, u=(2.0, 0.9)), "mirror": m(0.88, u=(2.2, 0.95))}}
    text, nums = su.markdown(rows, 2)
    assert nums["vs_c"]["128:mirror"]["U* beat 2"] == pytest.approx(0.05)
    assert "U* beat 1" in text and "+0.200" in text


def test_the_mirror_takes_a_frame_interval_that_divides_the_c_steps_and_refuses_others(tmp_path):
    out = tmp_path / "m.yaml"
    assert cc.main(["mirror", "--n", "64", "--beats", "0.1", "--frames-per-beat", "250", "--out", str(out)]) == 0
    cfg = yaml.safe_load(out.read_text())
    assert cfg["output"]["fields_every"] == cfg["output"]["markers_every"] == 525
    assert "offset" not in cfg["grid"]                                 # the default: no key, the run unchanged
    assert cc.main(["mirror", "--n", "64", "--offset", "0.5", "0.25", "--out", str(out)]) == 0
    assert yaml.safe_load(out.read_text())["grid"]["offset"] == [0.5, 0.25]
    assert cc.main(["mirror", "--n", "64", "--frames-per-beat", "400", "--out", str(out)]) == 2
    with pytest.raises(BadInput, match="must divide"):
        cc.frame_steps(400)
    assert cc.frame_steps(50) == cc.FRAME_STEPS


@pytest.mark.parametrize("n", [128, 192, 256])
def test_the_c_grid_offset_puts_the_mirror_walls_on_the_c_sub_grid_position(n):
    """The C's bottom straight starts at (corner, corner); with c_grid_offset the mirror's outer flexible wall
    starts there too, up to whole cells (an exact symmetry of the periodic grid); without it, at n = 256, its
    points sit a quarter cell off along the tube."""
    from analysis.peers import ciona_model as cm
    from solver.scenes.racetrack_geometry import Geometry
    lay, sc = cm.Layout(n), cm.mirror_scene(n)

    def phases(offset):
        geo = Geometry(cm.BOX, sc["diameter"], sc["inner_radius"], sc["straight_length"], sc["straight_length"],
                       sc["pericardium_offset"], 0.5 * lay.h, full=True, shift=tuple(o * lay.h for o in offset))
        P = geo.outer[geo.outer_flex]
        a0, c0 = geo.x_flex[0], P[:, 1].mean()
        frac = lambda x: abs((x - lay.corner) / lay.h - round((x - lay.corner) / lay.h))   # noqa: E731
        return frac(a0), frac(c0), np.ptp(P[:, 1])

    a, c, flat = phases(cm.c_grid_offset(n))
    assert a < 1e-9 and c < 1e-9 and flat < 1e-12
    if n == 256:
        assert phases((0.0, 0.0))[0] == pytest.approx(0.25, abs=1e-9)


def test_the_mirror_on_the_c_grid_writes_that_offset(tmp_path):
    from analysis.peers import ciona_model as cm
    out = tmp_path / "m.yaml"
    assert cc.main(["mirror", "--n", "256", "--beats", "0.1", "--c-grid", "--out", str(out)]) == 0
    assert yaml.safe_load(out.read_text())["grid"]["offset"] == cm.c_grid_offset(256) == [0.25, -0.04]


def test_without_a_c_run_the_table_has_no_comparison_with_it_but_the_spread():
    rows = {128: {"mirror": m(0.88, u=(0.08, 0.86)), "mirror@0.5,0": m(0.88, u=(0.03, 0.82))}}
    text, nums = su.markdown(rows, 2)
    assert "− the C" not in text and nums["vs_c"] == {}
    assert nums["spread"]["128"]["U* beat 2"] == pytest.approx(0.04)


def test_a_window_of_no_beats_and_a_run_twice_are_refused(tmp_path, monkeypatch):
    with pytest.raises(BadInput, match="--window 0"):
        su.startup(["128:C=x"], 0, str(tmp_path))
    monkeypatch.setattr(su, "measure_window", lambda label, path, n, beats: m(0.9))
    with pytest.raises(BadInput, match="a second mirror run at N = 128"):
        su.startup(["128:mirror=a.nc", "128:mirror=b.nc"], 0.1, str(tmp_path))
    su.startup(["128:C=a", "128:mirror=b.nc"], 0.1, str(tmp_path))
    assert "| 128 | mirror |" in (tmp_path / "ciona_startup.md").read_text()
