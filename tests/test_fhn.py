"""FitzHugh-Nagumo cable: Nagumo front speed and its convergence, √D scaling, the D bifurcation,
implicit-diffusion stability, muscle coupling."""
import math

import numpy as np
import pytest

from solver.config import resolve
from solver.fhn import Cable, FHNParams, muscle_stiffness
from solver.run import prepare


def crossing(cable, level=0.5):
    """Rightmost position where v crosses `level` (linear interpolation)."""
    v, s = cable.v, cable.s
    i = np.nonzero(v > level)[0][-1]
    return s[i] + (v[i] - level) / (v[i] - v[i + 1]) * cable.dx


def front_speed(c, t1, t2):
    """Speed of the rightmost v = 0.5 crossing between times t1 and t2."""
    pos = {}
    for target in (t1, t2):
        while c.t < target - 1e-9:
            c.step()
        pos[target] = crossing(c)
    return (pos[t2] - pos[t1]) / (t2 - t1)


def nagumo_speed(dx, D=1.0, a=0.1, dt=0.005, t1=20.0, t2=40.0):
    p = FHNParams(D, v_a=a, epsilon=0.0, gamma=0.5, stimulus=0.0)
    L = 120.0
    c = Cable(p, L, int(round(L / dx)), (0.0, 0.01), dt)
    c.v[c.s < 20] = 1.0
    return front_speed(c, t1, t2)


def test_nagumo_front_speed_and_convergence():
    D, a = 1.0, 0.1
    exact = math.sqrt(D / 2) * (1 - 2 * a)
    errs = [abs(nagumo_speed(dx) / exact - 1) for dx in (0.8, 0.4, 0.2, 0.1)]
    assert errs[-1] < 0.01, errs                  # within 1 % on a fine grid
    assert errs[0] > errs[1] > errs[2], errs      # the speed error decreases with dx
    order = math.log2(errs[0] / errs[1])
    assert order > 1.3, (errs, order)             # spatial error ~ dx² until the O(dt) floor


def fhn_front_speed(D, dx=0.2, t1=20.0, t2=50.0):
    p = FHNParams(D, v_a=0.1, epsilon=0.01, gamma=0.5, stimulus=0.0)
    L = 60.0 * math.sqrt(D)
    c = Cable(p, L, int(round(L / dx)), (0.0, 0.01), 0.01)
    c.v[c.s < 3 * math.sqrt(D)] = 1.0
    return front_speed(c, t1, t2)


def test_fhn_speed_scales_with_sqrt_D():
    s1, s100 = fhn_front_speed(1.0), fhn_front_speed(100.0)
    assert abs(s100 / s1 / 10 - 1) < 0.03, (s1, s100)
    assert 0.38 < s1 < 0.48 and 3.8 < s100 < 4.8      # model.md: ≈ 0.43 and ≈ 4.3


def cable_run(D, beats=1.0):
    cfg = resolve({"scene": {"type": "fhn_cable", "D": D}, "time": {"t_end": beats}, "output": {"every": 32}})
    scene, sim = prepare(cfg)
    sim.run()
    return scene, sim


def test_bifurcation_in_D():
    """D = 0.1: activation stays near the pacemaker for a beat; D = 100: crosses most of the section."""
    section = 1000.0   # default fhn.length of the flexible section
    sc_lo, _ = cable_run(0.1)
    sc_hi, _ = cable_run(100.0)
    reach_lo = np.nanmax(sc_lo.recorders[0].data["reach"])
    reach_hi = np.nanmax(sc_hi.recorders[0].data["reach"])
    assert reach_lo < 0.1 * section, reach_lo
    assert reach_hi > 0.5 * section, reach_hi
    v_hi = np.array(sc_hi.recorders[0].data["v"])
    assert v_hi.max() > 0.6   # a full action potential, not a sub-threshold bump
    t = np.array(sc_hi.recorders[0].t)
    speed = np.array(sc_hi.recorders[0].data["front_speed"], float)
    assert 3.8 < np.nanmedian(speed[(t > 0.1) & (t < 0.5)]) < 4.8     # the recorded front speed, FHN units


def test_implicit_diffusion_stable_far_beyond_explicit_limit():
    D, dx = 1000.0, 1.0
    dt = 100 * dx**2 / (2 * D)            # 100× the explicit limit D dt/dx² = 1/2
    c = Cable(FHNParams(D, epsilon=0.0, stimulus=0.0), 200.0, 200, (0.0, 0.01), dt)
    rng = np.random.default_rng(0)
    c.v[:] = rng.uniform(0, 1, c.n)
    for _ in range(20):
        c.step()
    assert np.all(np.isfinite(c.v))
    assert -1e-9 <= c.v.min() and c.v.max() <= 1 + 1e-9     # max principle of the M-matrix solve
    assert np.abs(np.diff(c.v, 2)).max() < 1e-4            # grid-scale noise diffused away, no oscillation
    # the same step explicitly would amplify the checkerboard mode by |1 - 4 D dt/dx²| = 199 per step


def test_muscle_stiffness_mapping():
    v = np.array([-0.5, 0.0, 0.5, 1.0, 1.2])
    k = muscle_stiffness(v.copy(), 2.0)
    assert np.allclose(k, [0.0, 0.0, 2 * 0.5**4, 2.0, 2 * 1.2**4])


def test_muscle_driver_wiring():
    """The racetrack's muscle driver: one cable step, then k_e = k_m·max(v, 0)⁴ at each station (point
    activation: negative potentials give 0), 0 at the stations outside the excitable region; the driver's k_m is
    the per-length k_m (1000) times the flexible section's node spacing ds_flex = flexible_length / (stations + 1)
    (the m + 1 section nodes bound m intervals and carry m − 1 muscle stations); the cable step is dt_f = dt·F/T."""
    cfg = resolve({"scene": {"type": "racetrack", "D": 100.0, "frequency": 2.0,          # T = 0.5: F/T ≠ F
                             "muscle": {"k_m": 1000.0, "activation": "point"}},
                   "grid": {"n": 64}, "time": {"t_end": 0.01}})
    scene, sim = prepare(cfg)
    model = scene.model
    driver = model.drivers[0]
    assert driver.period == pytest.approx(0.5, rel=1e-12)
    muscles = next(f for f in model.forces if f.name == "muscles")
    cable = driver.cable
    cable.v[:] = np.linspace(-0.2, 1.0, cable.n)
    cable.w[:] = 0.0
    cable.p.stimulus = 0.0
    driver(model, 0.0, sim.dt)                 # one cable step, then the stiffness update
    station_v = driver.station_v()
    # the cases the assertions below tell apart are present: clipped (v < 0) and active stations inside the
    # excitable region, and stations outside it (those beyond the cable's far end would read its v ≈ 1 unmasked)
    assert np.any(driver.inside & (station_v < 0)) and np.any(driver.inside & (station_v > 0.1))
    assert np.any(~driver.inside)
    assert np.allclose(muscles.stiffness, driver.k_m * np.maximum(station_v, 0) ** 4, rtol=1e-12, atol=0)
    assert np.all(muscles.stiffness[~driver.inside] == 0)            # stations outside the excitable region
    assert np.all(muscles.stiffness[driver.inside & (station_v <= 0)] == 0)    # clipped, not (−v)⁴
    assert np.any(muscles.stiffness > 0)
    stations = len(muscles.a)
    assert stations == len(driver.inside)                            # one muscle spring per station
    ds_flex = cfg["scene"]["flexible_length"] / (stations + 1)
    assert driver.k_m == pytest.approx(1000.0 * ds_flex, rel=1e-12)
    assert cable.dt == pytest.approx(sim.dt * cable.beat / driver.period, rel=1e-12)   # dt_f = dt·F/T


def beat_impulse(n, D, activation, steps=2000):
    """Muscle impulse Σ_k k_e,k Δt over the first beat of the racetrack's cable and stations at grid N."""
    from solver.config import resolve
    from solver.fhn import MuscleDriver
    from solver.forces import Springs
    from solver.scenes.fhn_cable import make_cable
    from solver.scenes.racetrack import build_structure
    cfg = resolve({"scene": {"type": "racetrack", "D": D}, "grid": {"n": n}})
    f = cfg["scene"]["fhn"]
    geo, st, _ = build_structure(cfg)
    muscles = Springs(st.groups["flexible_inner"], st.groups["flexible_outer"], 0.0, 0.025)
    driver = MuscleDriver(make_cable(D, f, 0.025), muscles, (geo.stations - f["excitable"][0]) * f["length"],
                          5000.0 * geo.ds_flex, 1.0, activation)
    driver.set_dt(1.0 / steps)
    for _ in range(steps):
        driver(None, 0.0, 1.0 / steps)
    return driver.impulse


@pytest.mark.parametrize("D", [0.1, 1.0, 100.0])
def test_averaged_activation_gives_a_grid_independent_muscle_impulse(D):
    """The cable average of max(v,0)⁴ over each station's stretch is a conservative transfer: the muscle
    impulse of a beat is the same at N = 64, 128, 256 (< 2 %; measured 0.00 %), where point sampling of v at
    the stations changes it by 8.7 %, 4.3 %, 0.7 % at D = 0.1, 1, 100."""
    avg = [beat_impulse(n, D, "average") for n in (64, 128, 256)]
    assert max(avg) - min(avg) < 0.02 * avg[-1]
    if D == 0.1:
        point = [beat_impulse(n, D, "point") for n in (64, 128, 256)]
        assert max(point) - min(point) > 0.04 * point[-1]       # what the averaging fixes


def test_stimulus_thresholds_grow_with_diffusivity():
    """A pacemaker loses charge to its neighbours faster at larger D, so the firing threshold rises with D; the
    paper's stimulus (0.5 for 5 units) fires at D = 1 and 1000 with margin; just below the threshold nothing
    leaves the pacemaker."""
    from analysis.cable.stimulus import _fires, table
    t = table([1.0, 1000.0])
    assert t.fires.all() and t.threshold_amplitude.is_monotonic_increasing
    assert (t.amplitude_margin > 2).all() and (t.duration_margin > 2).all()
    fhn = resolve({"scene": {"type": "racetrack"}})["scene"]["fhn"]
    a = float(t.threshold_amplitude.iloc[1])
    assert _fires(1000.0, fhn, a, 5.0)[0] and not _fires(1000.0, fhn, 0.9 * a, 5.0)[0]
