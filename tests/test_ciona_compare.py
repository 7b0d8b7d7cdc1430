"""analysis/ciona_compare: the C-format parser on a synthetic run directory, the section U* on analytic
fields, occlusion, area and front on synthetic markers with known answers, and the refusals (exit 2)."""
import json
import os

import numpy as np
import pytest

from analysis.peers import ciona_model as cm
from analysis.peers.ciona_compare import main
from analysis.peers.ciona_measures import (bilinear, front, occlusion, section_ustar, top_section, tube_area)
from analysis.peers.ciona_read import BadInput, elapsed_seconds, read_c

N = 64
LAY = cm.Layout(N)


def c_walls(lay, squeeze=0.0):
    """The C's initial racetrack (d1, d2, d12, d22) by its construction, the bottom straight's free points
    (2 … Nact − 2) squeezed: outer up and inner down by squeeze·d/2 each."""
    c, ds, R2, d = lay.corner, lay.ds, cm.R_OUTER, cm.DIAMETER
    R1 = R2 - d
    i = np.arange(lay.nact)
    th1 = np.arange(lay.nside) * np.pi / lay.nside - np.pi / 2
    th2 = np.pi / 2 + np.arange(lay.nside) * np.pi / lay.nside
    cy1, cy2 = c + lay.nact * ds, c
    d1 = np.concatenate([np.full(lay.nact, c), c + R2 + R2 * np.sin(th1), np.full(lay.nact, c + 2 * R2),
                         c + R2 + R2 * np.sin(th2)])
    d2 = np.concatenate([c + i * ds, cy1 + R2 * np.cos(th1), c + (lay.nact - i) * ds, cy2 + R2 * np.cos(th2)])
    d12 = np.concatenate([np.full(lay.nact, c + d), c + R2 + R1 * np.sin(th1), np.full(lay.nact, c + 2 * R1 + d),
                          c + R2 + R1 * np.sin(th2)])
    d22 = np.concatenate([c + i * ds, cy1 + R1 * np.cos(th1), c + (lay.nact - i) * ds, cy2 + R1 * np.cos(th2)])
    free = np.arange(2, lay.nact - 1)
    d1[free] += 0.5 * squeeze * d
    d12[free] -= 0.5 * squeeze * d
    return np.stack([d1, d2, d12, d22], 1)


def write_c_dir(path, frames, n=N, lay=LAY, u_top=1e-3, squeeze=(0.0, 0.5), time_log=None, shear=0.0):
    """A C-format run directory: per frame a blank line, then rows i of n values v[i*n + j] ('%g\\t'); the
    along-tube velocity v = -u_top (the wave's direction on the top straight) everywhere, or, with `shear`,
    -u_top (1 + shear (c - c_top)/d) across the tube (c = d1 = i h; c_top the top straight's centre line)."""
    path.mkdir()
    dt_frame = 1 / cm.FREQUENCY / 50
    with open(path / "velv_valveless_test", "w") as fv, open(path / "velu_valveless_test", "w") as fu, \
            open(path / "markers_valveless_test", "w") as fm:
        for k in range(frames):
            t = k * dt_frame + lay.dt
            h, c_top = cm.BOX / n, lay.corner + 2 * cm.R_OUTER - 0.5 * cm.DIAMETER
            v_row = [-u_top * (1 + shear * (i * h - c_top) / cm.DIAMETER) for i in range(n)]   # row i: c = i h
            for fh, rows in ((fv, v_row), (fu, [0.0] * n)):
                fh.write("\n" + "".join("\t".join(f"{val:.12g}" for _ in range(n)) + "\t\n" for val in rows))
            walls = c_walls(lay, squeeze[k % len(squeeze)])
            fm.write("\n" + "".join(f"{a:g}\t{b:g}\t{c:g}\t{d:g}\t{t:g}\n" for a, b, c, d in walls))
    if time_log:
        (path / "time.log").write_text(time_log)
    return path


def test_parser_reads_a_c_directory(tmp_path):
    d = write_c_dir(tmp_path / "c", 4, time_log="\tElapsed (wall clock) time (h:mm:ss or m:ss): 1:02:03.5\n")
    fr = read_c(str(d), N, beats=2)
    assert fr.along.shape == (4, N, N) and np.allclose(fr.along, -1e-3)
    assert fr.outer.shape == (4, LAY.wi, 2) and fr.flex_outer.shape == (4, LAY.nact - 3, 2)
    assert np.allclose(np.diff(fr.t), 1 / cm.FREQUENCY / 50, rtol=1e-5)
    # the tube frame: a = the C's second coordinate (along the straight), c = its first
    assert np.allclose(fr.flex_outer[0, :, 1], LAY.corner, rtol=1e-5)
    assert np.allclose(np.diff(fr.flex_outer[0, :, 0]), LAY.ds, rtol=1e-3)
    assert fr.timing["wall_s"] == pytest.approx(3723.5)
    assert fr.timing["ms_per_step"] == pytest.approx(3723.5e3 / (2 * cm.STEPS_PER_BEAT))
    assert any("incomplete" in n for n in fr.notes)              # 4 frames of the 100 of 2 beats


def test_parser_drops_a_partial_last_frame(tmp_path):
    d = write_c_dir(tmp_path / "c", 3)
    text = (d / "velv_valveless_test").read_text()
    (d / "velv_valveless_test").write_text(text[: len(text) - 50 * N])          # cut in the third frame
    assert read_c(str(d), N).along.shape[0] == 2


def test_uniform_flow_gives_exactly_u():
    lay = LAY
    walls = c_walls(lay)
    sec = top_section(walls[:, [1, 0]], walls[:, [3, 2]])
    assert sec[1] == pytest.approx(lay.corner + 2 * cm.R_OUTER - cm.DIAMETER)
    assert sec[2] == pytest.approx(lay.corner + 2 * cm.R_OUTER)
    field = np.full((1, N, N), -2e-3)
    assert section_ustar(field, lay.h, sec, cm.DIAMETER, cm.FREQUENCY)[0] == pytest.approx(
        2e-3 / (cm.DIAMETER * cm.FREQUENCY), rel=1e-12)


def test_poiseuille_profile_gives_two_thirds_of_the_peak():
    n, L, d, f = 512, 0.015, cm.DIAMETER, cm.FREQUENCY
    h = L / n
    c0, c1 = 0.0085 - d, 0.0085
    c = np.arange(n) * h
    prof = np.clip(4 * (c - c0) * (c1 - c) / d**2, 0, None)
    field = np.broadcast_to(-0.01 * prof[None, None, :], (1, n, n))
    u = section_ustar(field, h, (0.007, c0, c1), d, f)[0] * d * f
    assert u == pytest.approx(0.01 * 2 / 3, rel=2e-3)
    assert u != pytest.approx(0.01, rel=0.1)                            # the peak is not the mean


def test_bilinear_is_exact_on_a_linear_field_and_periodic():
    h, n = 0.1, 16
    a = np.arange(n) * h
    field = (2 * a[:, None] + 3 * a[None, :])[None]
    pa, pc = np.array([0.25, 0.73]), np.array([0.41, 1.02])
    assert np.allclose(bilinear(field, h, pa, pc)[0], 2 * pa + 3 * pc)
    assert np.allclose(bilinear(field, h, pa + n * h, pc - n * h), bilinear(field, h, pa, pc))


def test_occlusion_and_area_of_a_uniform_squeeze():
    d, m = 1.0, 11
    a = np.linspace(0, 4, m)
    outer = np.stack([a, np.zeros(m)], 1)[None]
    inner = np.stack([a, np.full(m, d)], 1)[None]
    sq_outer, sq_inner = outer.copy(), inner.copy()
    sq_outer[0, :, 1] += 0.2
    sq_inner[0, :, 1] -= 0.2
    assert occlusion(np.concatenate([outer, sq_outer]), np.concatenate([inner, sq_inner]), d) == pytest.approx([0, 0.4])
    assert tube_area(np.concatenate([outer, sq_outer]), np.concatenate([inner, sq_inner])) == pytest.approx([4.0, 2.4])


def test_front_speed_and_reach():
    t = np.arange(20) / 20.0
    s = np.linspace(0, 1, 11)
    crossed = s[None, :] <= 0.1 + 2.0 * t[:, None]                # a front at 2 straights per beat from 0.1
    crossed[:, s > 0.75] = False                                   # dies at 0.7
    fr = front(t, s, crossed)
    assert fr["speed"] == pytest.approx(2.0, rel=0.1) and fr["reach"] == pytest.approx(0.7)
    assert front(t, s, np.zeros_like(crossed))["reach"] == 0.0


def test_cli_writes_table_json_and_overlay(tmp_path):
    d = write_c_dir(tmp_path / "c", 6)
    out = tmp_path / "out"
    assert main(["--c-dir", str(d), "--n", str(N), "--out", str(out)]) == 0
    m = json.loads((out / f"ciona_compare_n{N}.json").read_text())["C"]
    assert m["u_star"][0] == pytest.approx(1e-3 / (cm.DIAMETER * cm.FREQUENCY), rel=1e-5)
    assert m["peak_occlusion"] == pytest.approx(0.5, abs=1e-4)
    md = (out / f"ciona_compare_n{N}.md").read_text()
    assert "| peak occlusion 1 − min gap/d (whole run) | 0.500 |" in md
    assert (out / f"ciona_overlay_n{N}.png").stat().st_size > 1000
    assert main(["combine", str(out / f"ciona_compare_n{N}.json")]) == 0


@pytest.mark.parametrize("case,needle", [("missing", "velv_valveless_test: missing"),
                                         ("wrong_n", "a grid of N = 64, but --n is 128"),
                                         ("no_markers", "markers_valveless_test: missing"),
                                         ("not_numbers", "not a file of numbers")])
def test_bad_input_exits_2_naming_it(tmp_path, capsys, case, needle):
    d = tmp_path / "c"
    n = N
    if case == "missing":
        d.mkdir()
    else:
        write_c_dir(d, 2)
    if case == "wrong_n":
        n = 128
    if case == "no_markers":
        (d / "markers_valveless_test").unlink()
    if case == "not_numbers":
        text = (d / "markers_valveless_test").read_text()
        (d / "markers_valveless_test").write_text(text.replace("\t", "\tx", 1))
    assert main(["--c-dir", str(d), "--n", str(n), "--out", str(tmp_path / "o")]) == 2
    assert needle in capsys.readouterr().err


def test_wall_count_of_another_grid_refused(tmp_path):
    d = write_c_dir(tmp_path / "c", 2, lay=cm.Layout(72))       # N = 64 rows but N = 72 walls
    with pytest.raises(BadInput, match="WI = 262"):
        read_c(str(d), N)


def test_missing_heartpump_run_exits_2(tmp_path, capsys):
    assert main(["--heartpump-run", str(tmp_path / "none.nc"), "--n", "128", "--out", str(tmp_path)]) == 2
    assert "none.nc: missing" in capsys.readouterr().err


def test_elapsed_seconds_of_time_logs(tmp_path):
    p = tmp_path / "t.log"
    p.write_text("Elapsed (wall clock) time (h:mm:ss or m:ss): 4:05.25\n")
    assert elapsed_seconds(str(p)) == pytest.approx(245.25)
    p.write_text("Command being timed\n")
    assert elapsed_seconds(str(p)) is None


def hp_run(path, u_top=1e-3, frames=3, shear=0.0, offset=(0.0, 0.0)):
    """A synthetic heartpump run file of the mirror's geometry (N = 64: walls from racetrack_geometry, the
    along-tube velocity −u_top everywhere, or −u_top (1 + shear (y − y_top)/d) across the tube, frames at the
    C's frame interval)."""
    import xarray as xr
    from solver.scenes.racetrack_geometry import Geometry
    sc = cm.mirror_scene(N)
    L, h = cm.BOX, cm.BOX / N
    geo = Geometry(L, sc["diameter"], sc["inner_radius"], sc["straight_length"], sc["straight_length"],
                   sc["pericardium_offset"], 0.5 * h, full=True)
    P = np.concatenate([geo.outer[~geo.outer_flex], geo.outer[geo.outer_flex], geo.inner[~geo.inner_flex],
                        geo.inner[geo.inner_flex]])
    group = (["rigid_outer"] * int((~geo.outer_flex).sum()) + ["flexible_outer"] * int(geo.outer_flex.sum())
             + ["rigid_inner"] * int((~geo.inner_flex).sum()) + ["flexible_inner"] * int(geo.inner_flex.sum()))
    P = P + np.asarray(offset) * h                           # grid.offset moves every point by offset h
    t = np.arange(frames) / (50 * cm.FREQUENCY)
    cfg = {"grid": {"n": N, "length": L, "layout": "collocated", "offset": list(offset)},
           "scene": {**sc, "type": "racetrack"}}
    y_top = float(geo.section[:, 1].mean())                  # the top straight's centre line
    u_y = -u_top * (1 + shear * (np.arange(N) * h - y_top) / cm.DIAMETER)                  # node y_j = j h
    ds = xr.Dataset({"velocity_x": (("field_time", "y", "x"), np.broadcast_to(u_y[None, :, None], (frames, N, N))),
                     "X": (("marker_time", "point"), np.repeat(P[None, :, 0], frames, 0)),
                     "Y": (("marker_time", "point"), np.repeat(P[None, :, 1], frames, 0)),
                     "group": (("point",), np.array(group)), "u_star": (("time",), np.zeros(frames))},
                    coords={"field_time": t, "marker_time": t, "time": t},
                    attrs={"config": json.dumps(cfg), "wall_time_s": 10.0, "startup_s": 2.0, "steps": 300,
                           "seconds_per_step": 0.002,
                           "dt": cm.Layout(N).dt})
    ds.to_netcdf(path)
    return path


def test_heartpump_reader_and_the_same_answer_as_the_c(tmp_path):
    """Uniform flow in both codes' files gives the same U*; the section spans d in both."""
    hp = hp_run(tmp_path / "hp.nc")
    c = write_c_dir(tmp_path / "c", 3)
    assert main(["--c-dir", str(c), "--heartpump-run", str(hp), "--n", str(N), "--out", str(tmp_path / "o")]) == 0
    r = json.loads((tmp_path / "o" / f"ciona_compare_n{N}.json").read_text())
    for code in ("C", "heartpump"):
        assert r[code]["u_star"][1] == pytest.approx(1e-3 / (cm.DIAMETER * cm.FREQUENCY), rel=1e-5)
        assert r[code]["section_width_over_d"] == pytest.approx(1.0, rel=1e-4)
    # the same steps timed on both sides: heartpump's loop with its first step and its start-up, as the C's
    # whole-process wall (not seconds_per_step, which leaves the first step out)
    assert r["heartpump"]["ms_per_step"] == pytest.approx(1e3 * (10.0 + 2.0) / 300)
    assert r["heartpump"]["s_per_beat"] == pytest.approx((10.0 + 2.0) / 300 * cm.STEPS_PER_BEAT)
    assert r["heartpump"]["peak_occlusion"] == pytest.approx(0.0, abs=1e-12)


def test_heartpump_run_without_fields_exits_2(tmp_path, capsys):
    import xarray as xr
    xr.Dataset({"u_star": (("time",), np.zeros(2))}, coords={"time": [0.0, 1.0]}).to_netcdf(tmp_path / "r.nc")
    assert main(["--heartpump-run", str(tmp_path / "r.nc"), "--n", str(N), "--out", str(tmp_path / "o")]) == 2
    assert "not a run with fields and markers" in capsys.readouterr().err


def test_a_beat_the_frames_do_not_cover_has_no_mean():
    """A run that stopped (or is still running) inside beat 2 gives beat 2 no mean, not a mean of its part."""
    from analysis.peers.ciona_measures import beat_means
    tb = np.arange(0, 101) / 50                    # t = 0 … 2: beats (0, 1] and (1, 2] whole
    x = np.where(tb <= 1, 1.0, 3.0)
    assert beat_means(tb, x, 2) == [1.0, 3.0]
    part = tb < 1.84                               # 92 % of the run
    m = beat_means(tb[part], x[part], 2)
    assert m[0] == 1.0 and np.isnan(m[1])


def test_both_codes_beats_hold_the_same_frames():
    """U = 1 + 4 cos 2πt (beats), 50 frames per beat. heartpump writes t = 0 and its last step, with a clock
    summed step by step (here 2T − 1e-12); the C its first frame one step in and none at its end. The former
    windows [b, b + 1) gave heartpump's beat 2 51 frames, t = T and t ≈ 2T both, and a mean of 1.078; the C's
    1.000. Beats (b, b + 1] give both 50 frames and the exact mean 1 (a whole period of equally spaced samples)."""
    from analysis.peers.ciona_measures import beat_means
    u = lambda t: 1 + 4 * np.cos(2 * np.pi * t)
    hp = np.arange(101) / 50
    hp[-1] -= 1e-12
    c = np.arange(100) / 50 + 1 / 131250                   # one C step in, 50 frames per beat, ending before 2T
    for t in (hp, c):
        assert beat_means(t, u(t), 2) == pytest.approx([1.0, 1.0], abs=1e-4)
        assert beat_means(t, np.ones_like(t), 2, np.sum) == [50.0, 50.0]
    old = u(hp[(hp >= 1) & (hp < 2)])
    assert old.size == 51 and old.mean() == pytest.approx(1.078, abs=1e-3)


def test_a_sheared_field_reads_the_same_in_both_codes(tmp_path):
    """The along-tube velocity varying linearly across the tube (zero at neither wall): the section mean is its
    value on the centre line, in both codes. A reader that swapped x and y (a transposed field) would read the
    profile along the tube instead, at the section's a, and give (a_mid − c_top)/d times another value."""
    hp = hp_run(tmp_path / "hp.nc", shear=1.0)
    c = write_c_dir(tmp_path / "c", 3, shear=1.0)
    assert main(["--c-dir", str(c), "--heartpump-run", str(hp), "--n", str(N), "--out", str(tmp_path / "o")]) == 0
    r = json.loads((tmp_path / "o" / f"ciona_compare_n{N}.json").read_text())
    for code in ("C", "heartpump"):
        assert r[code]["u_star"][1] == pytest.approx(1e-3 / (cm.DIAMETER * cm.FREQUENCY), rel=1e-4), code
    # the planted defect: the same files with the field transposed give another U*
    from analysis.peers.ciona_read import read_heartpump
    from analysis.peers.ciona_measures import section_ustar, top_section
    fr = read_heartpump(str(hp))
    sec = top_section(fr.outer[0], fr.inner[0])
    good = section_ustar(fr.along, fr.h, sec, fr.d, fr.f)[1]
    swapped = section_ustar(np.swapaxes(fr.along, 1, 2), fr.h, sec, fr.d, fr.f)[1]
    assert good == pytest.approx(1e-3 / (cm.DIAMETER * cm.FREQUENCY), rel=1e-4)
    assert abs(swapped - good) > 0.1 * abs(good)


def _leaves(d, pre=""):
    out = {}
    for k, v in d.items():
        out.update(_leaves(v, f"{pre}{k}.") if isinstance(v, dict) else {f"{pre}{k}": v})
    return out


def test_each_mirror_variant_changes_only_its_own_keys_and_all_changes_every_one():
    """The attribution runs: each variant is the mirror plus exactly the keys of one difference of the C code,
    'all' the union; every one resolves; --D moves only the FHN diffusivity; an unknown name is refused."""
    from analysis.peers import ciona_model as cm
    from solver.config import resolve
    base = _leaves(resolve(cm.mirror_config(128, 2, 2625)))
    changed = {}
    for name in cm.VARIANTS:
        got = _leaves(resolve(cm.mirror_config(128, 2, 2625, name)))
        changed[name] = {k for k in got if got[k] != base.get(k)}
    assert changed["integrator"] == {"time.scheme"} and changed["rest_length"] == {"scene.spring_rest_length"}
    assert changed["held_nodes"] == {"scene.fhn.ends"} and changed["end_targets"] == {"scene.flexible_held_start"}
    assert changed["all"] == set().union(*(changed[n] for n in cm.VARIANTS if n != "all"))
    d10 = _leaves(resolve(cm.mirror_config(128, 2, 2625, None, 10.0)))
    assert {k for k in d10 if d10[k] != base[k]} == {"scene.D"}
    with pytest.raises(ValueError, match="mirror variant 'rk4'"):
        cm.mirror_config(128, 2, 2625, "rk4")


def test_a_run_shifted_against_the_grid_has_the_same_stations():
    """grid.offset moves the walls by offset h: the reader's straight moves with them, so every station keeps its
    fraction of the straight (without the shift in the straight's start they would all move by 0.5 h/L)."""
    import tempfile
    from analysis.peers.ciona_measures import station_fraction
    from analysis.peers.ciona_read import read_heartpump
    with tempfile.TemporaryDirectory() as d:
        a = read_heartpump(str(hp_run(os.path.join(d, "a.nc"))))
        b = read_heartpump(str(hp_run(os.path.join(d, "b.nc"), offset=(0.5, 0.25))))
    sa, sb = (station_fraction(f.flex_outer[0], f.straight) for f in (a, b))
    assert np.abs(sb - sa).max() < 1e-12
    assert b.flex_outer[0, 0, 0] - a.flex_outer[0, 0, 0] == pytest.approx(0.5 * cm.BOX / N, rel=1e-9)
