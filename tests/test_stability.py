"""Stability probes: a too-large fixed dt is caught cleanly, an out-of-range case is refused, auto is stable."""
import math

from analysis.stability import attempt, largest_stable_dt

BASE = {"scene": {"type": "racetrack", "D": 100.0, "womersley": 1.0}, "grid": {"n": 64},
        "time": {"t_end": 0.02}, "output": {"every": 10}}


def test_auto_completes_and_too_large_dt_is_caught():
    ok = attempt(BASE)
    assert ok["completed"] == 1 and ok["max_cfl"] < 1 and abs(ok["area_drift"]) < 1e-2
    bad = attempt({**BASE, "time": {"dt": 20 * ok["dt"], "t_end": 0.05}})
    assert bad["completed"] == 0 and "blow-up at step" in bad["reason"]


def test_out_of_range_case_refused():
    r = attempt({**BASE, "scene": {**BASE["scene"], "womersley": 2000.0}})
    assert r["completed"] == 0 and r["reason"].startswith("refused") and "scene.womersley" in r["reason"]


def test_bisection_brackets_the_limit():
    ok = attempt(BASE)
    r = largest_stable_dt(BASE, ok["dt"], iterations=2, probe_steps=300, hi_factor=16.0)
    assert r["auto_stable"] == 1
    assert ok["dt"] <= r["largest_stable_dt"] < r["smallest_unstable_dt"] <= 16 * ok["dt"] or \
        math.isnan(r["smallest_unstable_dt"])


def test_default_scheme_survives_many_beats_at_the_largest_womersley():
    """Wo = 1000 (the schema's upper end), N = 128, dt: auto, 8 beats: the default scheme (ab3, dissipative on
    the imaginary axis up to |λΔt| = 0.72) completes with CFL < 0.5. ab2, which grows there (1 + 9e-3 per step
    at λΔt = 0.4), blows up at step ≈ 29 800 (t = 5.8) of this run; the midpoint scheme completes (CFL 0.44)."""
    r = attempt({"scene": {"type": "racetrack", "D": 100.0, "womersley": 1000.0, "beats": {"min": 8}},
                 "grid": {"n": 128}, "time": {"t_end": 8.0}, "output": {"every": 50}})
    assert r["completed"] == 1, r["reason"]
    assert r["max_cfl"] < 0.5
