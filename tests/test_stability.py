"""Stability probes: a too-large fixed dt is caught cleanly, an out-of-range case is refused, auto is stable."""
import math

import pytest

from analysis.verification.stability import attempt, largest_stable_dt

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
    """The bisection finds an unstable dt (a bracket exists) and the bracket holds the structural limit
    Δt* = 2/√λ_max of solver/dt_estimate.py: measured [0.98, 1.03]·Δt* for this racetrack (auto = 0.7 Δt*)."""
    ok = attempt(BASE)
    limit = ok["limit_combined"]                 # Δt* of the linearised IB operator (dt_estimate.structural_dt)
    assert math.isfinite(limit) and ok["dt"] == pytest.approx(0.7 * limit, rel=0.02)   # auto = safety·Δt*
    r = largest_stable_dt(BASE, ok["dt"], iterations=5, probe_steps=300, hi_factor=4.0)
    lo, hi = r["largest_stable_dt"], r["smallest_unstable_dt"]
    assert r["auto_stable"] == 1
    assert math.isfinite(hi), f"no instability found up to 4 × auto: {r}"
    assert ok["dt"] <= lo < hi <= 4 * ok["dt"]
    assert hi / lo == pytest.approx(4.0 ** (1 / 32), rel=1e-9)      # 5 bisections in log dt of [auto, 4 auto]
    # the bracket sits at the estimate (within 10 %): the largest stable dt is not far below Δt*, the smallest
    # unstable one not far above it
    assert 0.9 * limit <= lo <= 1.1 * limit and 0.9 * limit <= hi <= 1.1 * limit, (lo / limit, hi / limit)


def test_default_scheme_survives_many_beats_at_the_largest_womersley():
    """Wo = 1000 (the schema's upper end), N = 128, dt: auto, 8 beats: the default scheme (ab3, dissipative on
    the imaginary axis up to |λΔt| = 0.72) completes with CFL < 0.5. ab2, which grows there (1 + 9e-3 per step
    at λΔt = 0.4), blows up at step ≈ 29 800 (t = 5.8) of this run; the midpoint scheme completes (CFL 0.44)."""
    r = attempt({"scene": {"type": "racetrack", "D": 100.0, "womersley": 1000.0, "beats": {"min": 8}},
                 "grid": {"n": 128}, "time": {"t_end": 8.0}, "output": {"every": 50}})
    assert r["completed"] == 1, r["reason"]
    assert r["max_cfl"] < 0.5
