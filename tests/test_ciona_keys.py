"""The keys that let the racetrack express the Ciona model of Waldrop & Miller's C program:
per-wall stretching stiffness, springs along the rigid loop, axial tethers, a flexible section spanning the whole
straight, where the pericardium's caps sit, FHN ends held at v = 0. Each: its physics, its refusal (exit 2
naming the key), and all of them at their defaults leave a run unchanged (to round-off against a stored reference)."""
import math
from pathlib import Path

import numpy as np
import pytest

from solver.config import ConfigError, resolve
from solver.fhn import Cable, FHNParams
from solver.run import prepare
from solver.scenes.racetrack import build_model, build_structure

N48 = {"scene": {"type": "racetrack"}, "grid": {"n": 48}}
FIT64 = {"scene": {"type": "racetrack"}, "grid": {"n": 64, "height": 0.625}}


def config(base=N48, **scene):
    return resolve({**base, "scene": {**base["scene"], **scene}})


def model_of(**scene):
    return build_model(config(**scene))


def force_of(model, name):
    return next(f for f in model.forces if f.name == name)


def force(f, X):
    F = np.zeros_like(X)
    f.add(X, 0.0, F)
    return F


# ---- all new keys at their defaults: bitwise the run of the code before them ------------------------------------

# Computed with the committed code before these keys existed (commit f494cb8), in a fresh process, by exactly
# `short_default_run()` below: the recorded U* series (31 samples, output.every 10), the final marker positions
# model.X (578 × 2) and the final cable v. The current code reproduces them bitwise on one machine; across
# machines FFTW's round-off differs (the stored sha256 hashes of an earlier environment failed on a fresh one
# although the f494cb8 code and this code agree bitwise there), so the comparison allows round-off: the FFTW
# MEASURE planner against ESTIMATE moves U* by 2.4e-12 (7e-13 of its peak) and X by 1.7e-15 in these 301 steps.
# The tolerances are ~1000× that; a change of one key by 1e-4 (inner_stretching_factor 1.0001) moves U* by
# 8.6e-5 and X by 9.2e-7, and the test below checks that the comparison rejects it.
REFERENCE = Path(__file__).parent / "data" / "racetrack_n64_301_steps_f494cb8.npz"
U_STAR_RTOL = 1e-9          # of the series' peak |U*|
X_ATOL = 1e-12              # box lengths


def short_default_run(**scene):
    """The default racetrack at N = 64 in the fitted box, 301 steps (t_end 0.0838 rounds up to whole steps)."""
    cfg = resolve({**FIT64, "scene": {**FIT64["scene"], **scene}, "time": {"t_end": 0.0838}})
    scene_, sim = prepare(cfg)
    sim.run()
    return {"steps": sim.model.steps, "dt": sim.dt,
            "u_star": np.asarray(scene_.recorders[0].data["u_star"], np.float64),
            "X": np.array(sim.model.X, np.float64), "v": np.array(scene_.model.drivers[0].cable.v, np.float64)}


def differences(run):
    """The run's departures from the reference, as {what: (measured, allowed)}."""
    ref = np.load(REFERENCE)
    peak = np.abs(ref["u_star"]).max()
    return {"steps": (abs(run["steps"] - int(ref["steps"])), 0),
            "dt": (abs(run["dt"] - float(ref["dt"])), 0.0),
            "u_star": (np.abs(run["u_star"] - ref["u_star"]).max(), U_STAR_RTOL * peak),
            "X": (np.abs(run["X"] - ref["X"]).max(), X_ATOL),
            "v": (np.abs(run["v"] - ref["v"]).max(), 1e-14)}


def test_defaults_leave_the_run_unchanged_to_round_off():
    bad = {k: d for k, d in differences(short_default_run()).items() if d[0] > d[1]}
    assert not bad, bad


def test_the_reference_comparison_rejects_a_1e4_change_of_one_key():
    d = differences(short_default_run(inner_stretching_factor=1.0001))
    assert d["u_star"][0] > 100 * d["u_star"][1] and d["X"][0] > 100 * d["X"][1], d


# ---- per-wall stretching stiffness ---------------------------------------------------------------------------

def test_per_wall_stretching_factor_scales_each_walls_spring_force():
    """On the same stretched configuration each wall's springs pull with the factor times the default force;
    the beams are unchanged."""
    base, _ = model_of()
    m, _ = model_of(inner_stretching_factor=4.0, outer_stretching_factor=0.5)
    X = base.X.copy()
    c = X.mean(axis=0)
    X = c + 1.02 * (X - c) + 1e-4 * np.sin(np.arange(X.size)).reshape(X.shape)     # stretched and bent
    for wall, factor in (("inner", 4.0), ("outer", 0.5)):
        f0, f1 = force(force_of(base, f"{wall}_springs"), X), force(force_of(m, f"{wall}_springs"), X)
        assert np.abs(f0).max() > 0
        np.testing.assert_allclose(f1, factor * f0, rtol=1e-12, atol=1e-12 * np.abs(f0).max())
        np.testing.assert_array_equal(force(force_of(base, f"{wall}_beams"), X),
                                      force(force_of(m, f"{wall}_beams"), X))


# ---- springs along the rigid loop ----------------------------------------------------------------------------

def test_rigid_loop_springs_pull_a_stretched_pair_by_the_walls_stiffness():
    """Every link of each closed wall is in the flexible chain or the rigid loop, once; a rigid-loop pair
    stretched by δ (one end moved along the link) pulls its other end with tension factor·S_wall·δ/ℓ₀ along
    the link; the forces sum to zero."""
    cfg = config(rigid_support=False, rigid_loop_springs=0.5, inner_stretching_factor=4.0)
    m, parts = build_model(cfg)
    S = cfg["scene"]["stretching_stiffness"] * cfg["scene"]["stiffness"]
    for wall, S_wall in (("outer", S), ("inner", 4 * S)):
        sp = force_of(m, f"{wall}_rigid_loop_springs")
        loop = parts.idx[wall]
        links = {frozenset(p) for p in zip(loop, np.roll(loop, -1))}
        chain = parts.idx[wall + "_chain"]
        flex = {frozenset(p) for p in zip(chain[:-1], chain[1:])}
        rigid = [frozenset(p) for p in zip(sp.a, sp.b)]
        assert len(rigid) == len(set(rigid)) and set(rigid) | flex == links and not set(rigid) & flex
        s = len(sp.a) // 3                                     # a link on the half circle
        i, j = sp.a[s], sp.b[s]
        X = m.X.copy()
        e = (X[j] - X[i]) / np.linalg.norm(X[j] - X[i])
        delta = 1e-3 * parts.structure.ds
        X[j] += delta * e
        F = force(sp, X)
        assert np.allclose(force(sp, m.X), 0.0, atol=1e-9)     # stress free as built
        expected = 0.5 * S_wall * delta / sp.rest[s]
        np.testing.assert_allclose(F[i], expected * e, rtol=1e-6)    # i feels only the stretched link
        np.testing.assert_allclose(F.sum(axis=0), 0.0, atol=1e-9 * expected)
        assert np.count_nonzero(np.abs(F).sum(axis=1) > 1e-9 * expected) == 3    # i, j and j's other neighbour
    assert not any("rigid_loop" in f.name for f in model_of()[0].forces)


def test_rigid_loop_springs_with_rigid_supports_are_refused():
    with pytest.raises(ConfigError) as e:
        config(rigid_loop_springs=1.0)
    assert e.value.errors[0].startswith("scene.rigid_loop_springs and scene.rigid_support:")


# ---- axial tethers -------------------------------------------------------------------------------------------

def test_axial_tethers_pull_x_back_and_leave_y_free():
    m, parts = model_of(axial_tether_stiffness=2e5)
    t = force_of(m, "axial_tethers")
    flex = np.concatenate([parts.flexible_outer, parts.flexible_inner])
    assert sorted(t.idx) == sorted(flex)
    X = m.X.copy()
    X[flex] += [3e-4, -5e-4]
    F = force(t, X)
    np.testing.assert_allclose(F[flex, 0], -2e5 * parts.geo.ds_flex * 3e-4, rtol=1e-12)
    assert np.all(F[flex, 1] == 0.0)
    others = np.setdiff1d(np.arange(len(X)), flex)
    assert np.all(F[others] == 0.0)
    assert np.allclose(force(t, m.X), 0.0)


def flexible_drift(**scene):
    """Largest |Δx| and |Δy| of the flexible-wall points over a short run (N = 48, 0.06 beat, the pacemaker's
    squeeze)."""
    cfg = resolve({**N48, "time": {"t_end": 0.06}, "scene": {**N48["scene"], **scene}})
    _, sim = prepare(cfg)
    m = sim.model
    st = m.structure
    flex = np.concatenate([st.groups["flexible_outer"], st.groups["flexible_inner"]])
    X0 = m.X[flex].copy()
    sim.run()
    d = np.abs(m.X[flex] - X0)
    return d[:, 0].max(), d[:, 1].max()


def test_axial_tethers_hold_the_flexible_walls_at_their_x():
    """In a run the tethers (κ_x = the target stiffness) hold x to a small fraction of the untethered drift while
    the walls still move in y."""
    free_x, free_y = flexible_drift()
    held_x, held_y = flexible_drift(axial_tether_stiffness=1e6)
    assert held_x < 0.2 * free_x, (held_x, free_x)
    assert held_y > 0.5 * free_y, (held_y, free_y)


# ---- a flexible section over the whole straight --------------------------------------------------------------

def test_flexible_section_spanning_the_straight_builds():
    cfg = config(flexible_spans_straight=True)
    sc = cfg["scene"]
    assert sc["flexible_length"] == sc["straight_length"]            # derived and recorded
    geo, st, idx = build_structure(cfg)
    xl, xr = geo.c[0] - 0.5 * sc["straight_length"], geo.c[0] + 0.5 * sc["straight_length"]
    assert geo.x_flex[0] == xl and geo.x_flex[-1] == xr
    for wall in ("outer", "inner"):
        P = st.X[idx[wall]]
        gaps = np.linalg.norm(np.roll(P, -1, 0) - P, axis=1)
        assert gaps.max() < 1.05 * st.ds and gaps.min() > 0.5 * st.ds, (wall, gaps.min(), gaps.max())
        straight = np.isclose(P[:, 1], P[:, 1].min()) if wall == "outer" else np.isclose(P[:, 1], geo.c[1] - geo.R_i)
        assert straight.sum() == len(geo.x_flex)                      # no rigid stub on the bottom straight
        bc = idx[wall + "_beam_chain"]
        assert np.hypot(*(st.X[bc[0]] - st.X[bc[1]])) < 1.05 * st.ds    # clamped to the bends' neighbours
    assert np.isclose(geo.cap_x[0], xl) and np.isclose(geo.cap_x[1], xr)
    assert len(geo.stations) == len(geo.x_flex) - 2
    m, _ = build_model(cfg)           # clamped to the bends: stress free as built (their rest shape is the initial)
    for wall in ("outer", "inner"):
        beams = force_of(m, f"{wall}_beams")
        assert np.abs(force(beams, m.X)).max() < 1e-9 * beams.stiffness.max() * st.ds ** 2


def test_flexible_section_spanning_the_straight_runs_and_keeps_its_area():
    """N = 64, fitted box, 0.2 beat (the pacemaker's squeeze): finite, the tube squeezed, the area kept to
    the bound of the default scene's short run (2e-3; measured 2.7e-4)."""
    cfg = resolve({**FIT64, "scene": {**FIT64["scene"], "flexible_spans_straight": True},
                   "time": {"t_end": 0.2}})
    scene, sim = prepare(cfg)
    sim.run()
    r = scene.recorders[0].data
    assert np.all(np.isfinite(sim.model.X))
    assert np.abs(r["area_change"]).max() < 2e-3
    assert np.max(r["occlusion"]) > 0.1


@pytest.mark.parametrize("other", ["flexible_length", "pericardium_caps"])
def test_flexible_section_spanning_the_straight_refuses_the_keys_it_replaces(other):
    with pytest.raises(ConfigError) as e:
        config(flexible_spans_straight=True, **{other: 0.3})
    assert e.value.errors[0].startswith(f"scene.{other} and scene.flexible_spans_straight:"), e.value.errors


# ---- where the pericardium's caps sit ------------------------------------------------------------------------

@pytest.mark.parametrize("caps", [0.0, 0.5, 1.0])
def test_pericardium_caps_sit_at_the_fraction_of_the_stub(caps):
    cfg = config(pericardium_caps=caps)
    sc = cfg["scene"]
    geo, st, idx = build_structure(cfg)
    flex_end, bend = geo.c[0] + 0.5 * sc["flexible_length"], geo.c[0] + 0.5 * sc["straight_length"]
    assert np.isclose(geo.cap_x[1], flex_end + caps * (bend - flex_end), atol=1e-12)
    assert np.isclose(geo.c[0] - geo.cap_x[0], geo.cap_x[1] - geo.c[0], atol=1e-12)
    P = st.X[st.groups["pericardium"]]
    on_cap = np.isclose(P[:, 0], geo.cap_x[1])
    assert on_cap.sum() >= 2 * max(1, int(sc["pericardium_offset"] / st.ds) - 1)


# ---- FHN ends held at v = 0 ----------------------------------------------------------------------------------

def test_dirichlet_ends_decay_the_sine_mode_at_its_discrete_rate():
    """Diffusion alone (v_a = 0, ε = 0, a tiny amplitude: the reaction v²(1 − v) is 1e-6 of it): with v = 0 at
    both ends sin(πs/L) is an eigenvector of the cell-centred Laplacian (ghost −v), so one implicit step
    multiplies it by 1/(1 + 4r sin²(πdx/2L)); with no flux it is not an eigenvector and its ends grow."""
    L, n, dt, D = 100.0, 200, 0.5, 2.0
    amp = 1e-6
    for ends in ("dirichlet", "no_flux"):
        c = Cable(FHNParams(D, v_a=0.0, epsilon=0.0, stimulus=0.0), L, n, (0.4, 0.6), dt, ends=ends)
        v0 = amp * np.sin(np.pi * c.s / L)
        c.v[...] = v0
        c.step()
        ratio = c.v / v0
        expect = 1.0 / (1.0 + 4.0 * c.r * math.sin(math.pi * c.dx / (2 * L)) ** 2)
        if ends == "dirichlet":
            np.testing.assert_allclose(ratio, expect, rtol=1e-5)
        else:
            assert ratio[0] > 1.05 * expect and ratio[-1] > 1.05 * expect


def test_held_nodes_decay_their_sine_mode_at_its_discrete_rate():
    """v = 0 held at a node one spacing outside each end (the C code's held nodes): the mode vanishing at
    s = −dx/2 and L + dx/2, sin(π(s + dx/2)/(L + dx)), is the eigenvector, decaying by 1/(1 + 4r sin²(πdx/2(L + dx)));
    the end-face rule's mode is not (its ends decay faster)."""
    L, n, dt, D = 100.0, 40, 0.5, 2.0
    c = Cable(FHNParams(D, v_a=0.0, epsilon=0.0, stimulus=0.0), L, n, (0.4, 0.6), dt, ends="held_node")
    v0 = 1e-6 * np.sin(np.pi * (c.s + c.dx / 2) / (L + c.dx))
    c.v[...] = v0
    c.step()
    expect = 1.0 / (1.0 + 4.0 * c.r * math.sin(math.pi * c.dx / (2 * (L + c.dx))) ** 2)
    np.testing.assert_allclose(c.v / v0, expect, rtol=1e-5)
    face = Cable(FHNParams(D, v_a=0.0, epsilon=0.0, stimulus=0.0), L, n, (0.4, 0.6), dt, ends="dirichlet")
    face.v[...] = v0
    face.step()
    assert face.v[0] / v0[0] < 0.97 * expect


def end_peak(ends):
    """max v in the cable's last cell while a pulse from the pacemaker runs into the far end (D = 100)."""
    f = config(fhn={"ends": ends})["scene"]["fhn"]
    from solver.scenes.fhn_cable import make_cable
    c = make_cable(100.0, f, 0.05)
    if ends != "no_flux":
        c.set_ends(ends)
    peak = 0.0
    while c.t < 250.0:
        c.step()
        peak = max(peak, c.v[-1])
    return peak, c


def test_dirichlet_end_pins_v():
    """The pulse reaches the far end in both cases; with no flux it arrives at full height, held at v = 0 the
    last cell (half a cell from the held face) stays low."""
    free, _ = end_peak("no_flux")
    pinned, c = end_peak("dirichlet")
    assert free > 0.8
    assert pinned < 0.3 * free, (pinned, free)


def test_racetrack_cable_takes_the_ends_key():
    m, parts = model_of(fhn={"ends": "dirichlet"})
    c = parts.cable
    assert c.ends == "dirichlet"
    assert c._inv[0] == pytest.approx(1.0 / (1.0 + 3.0 * c.r))          # the held-end diagonal
    m0, p0 = model_of()
    assert p0.cable.ends == "no_flux" and p0.cable._inv[0] == pytest.approx(1.0 / (1.0 + p0.cable.r))


# ---- the C code's rest length ds on every link, and its targets on the first flexible points ----------------

def test_spacing_rest_length_prestresses_every_link_not_ds_long():
    """spring_rest_length: spacing puts rest length ds on every wall link (chains and rigid loop): the built
    structure then carries the energy ½ k Σ(|ΔX| − ds)², zero with the default stress-free rest lengths."""
    keys = {"rigid_loop_springs": 1.0, "rigid_support": False}
    free, pre = model_of(**keys)[0], model_of(**keys, spring_rest_length="spacing")[0]
    _, st, _ = build_structure(config(**keys))
    for name in ("outer_springs", "inner_rigid_loop_springs"):
        f0, f1 = force_of(free, name), force_of(pre, name)
        assert f0.energy(st.X) == pytest.approx(0.0, abs=1e-20)
        np.testing.assert_allclose(f1.rest, st.ds)
        np.testing.assert_array_equal(f1.stiffness, f0.stiffness)           # the same springs, other rest lengths
        stretch = np.linalg.norm(st.X[f1.b] - st.X[f1.a], axis=1) - st.ds
        assert f1.energy(st.X) == pytest.approx(0.5 * np.sum(f1.stiffness * stretch**2), rel=1e-12)
        assert np.abs(stretch).max() > 1e-3 * st.ds                          # links that are not ds long


def test_held_flexible_points_are_pulled_back_by_full_targets():
    """flexible_held_start 1, flexible_held_end 2: on each wall the first flexible point and the last two are
    targets of node stiffness κ·ds_flex in both coordinates; the rest stay free."""
    m, parts = model_of(flexible_held_start=1, flexible_held_end=2)
    geo, st, _ = build_structure(config())
    fo, fi = st.groups["flexible_outer"], st.groups["flexible_inner"]
    t = force_of(m, "flexible_end_targets")
    np.testing.assert_array_equal(t.idx, np.r_[fo[[0, -2, -1]], fi[[0, -2, -1]]])
    X = st.X.copy()
    X[fo[0]] += (0.001, -0.002)
    F = force(t, X)
    k = config()["scene"]["target_stiffness"] * geo.ds_flex
    np.testing.assert_allclose(F[fo[0]], (-k * 0.001, k * 0.002), rtol=1e-12)
    assert not np.any(F[fo[1:-2]]) and not any(f.name == "flexible_end_targets" for f in model_of()[0].forces)


def test_holding_nearly_every_flexible_point_is_refused():
    with pytest.raises(ConfigError, match="scene.flexible_held_start and scene.flexible_held_end: hold 3 of the 4"):
        config(flexible_length=0.05, flexible_held_start=2, flexible_held_end=1)


# ---- bad values: exit 2 naming the key -----------------------------------------------------------------------

@pytest.mark.parametrize("override,key", [
    ({"outer_stretching_factor": 0.0}, "scene.outer_stretching_factor"),
    ({"inner_stretching_factor": 2e3}, "scene.inner_stretching_factor"),
    ({"rigid_loop_springs": -1.0}, "scene.rigid_loop_springs"),
    ({"rigid_loop_springs": 1.0}, "scene.rigid_loop_springs and scene.rigid_support"),
    ({"axial_tether_stiffness": -5.0}, "scene.axial_tether_stiffness"),
    ({"flexible_spans_straight": "yes"}, "scene.flexible_spans_straight"),
    ({"flexible_spans_straight": True, "flexible_length": 0.3}, "scene.flexible_length and "
                                                               "scene.flexible_spans_straight"),
    ({"pericardium_caps": 1.5}, "scene.pericardium_caps"),
    ({"fhn": {"ends": "periodic"}}, "scene.fhn.ends"),
])
def test_bad_values_exit_2_naming_the_key(run_cli, override, key):
    p, out = run_cli({**N48, "scene": {**N48["scene"], **override}, "time": {"t_end": 0.01}})
    assert p.returncode == 2, p.stderr
    assert key + ":" in p.stderr and "Traceback" not in p.stderr, p.stderr
    assert not out.exists()
