"""Stiff and extreme cases: run with dt: auto and report completion or the guard's reason; bisect the
largest stable fixed dt and compare it with the auto estimate and the explicit limit formulas."""
import math

import numpy as np

from solver.config import ConfigError, resolve
from solver.run import prepare
from solver.timestep import BlowUp

RUBBER_BAND = {"type": "ellipse", "a": 0.2, "b": 0.4, "rest_length": 0.0, "spacing": 0.969}
RUBBER_BAND_STIFFNESS_64 = 2.957      # scene stiffness at N = 64: per-link constant 195 at spacing 0.969 h


def rubber_band(n, layout="staggered", mu=0.01, t_end=1.5, **scene):
    """The classic rubber band (the membrane case of the stability study and of the dt-auto tests): a
    0.2 × 0.4 ellipse of 2N zero-rest-length springs (spacing 0.969 h), per-link constant 195 at N = 64 and 98
    at N = 128 (stiffness 2.957·(64/N)²), μ = 0.01, 1.5 time units."""
    sc = {**RUBBER_BAND, "stiffness": RUBBER_BAND_STIFFNESS_64 * (64 / n) ** 2, **scene}
    return {"scene": sc, "grid": {"n": n, "layout": layout}, "fluid": {"mu": mu}, "time": {"t_end": t_end},
            "output": {"every": 50}}


def attempt(raw, steps=None):
    """Run raw config in-process. Returns a dict: completed, reason, max CFL, drift, occlusion, dt, limits.
    A config the solver refuses gives completed = 0 and the refusal as the reason (nothing is run)."""
    try:
        scene, sim = prepare(resolve(raw))
    except ConfigError as e:
        return {"completed": 0, "reason": "refused: " + "; ".join(e.errors), "dt": math.nan, "max_cfl": math.nan,
                "area_drift": math.nan, "max_occlusion": math.nan, "steps": 0, "dt_binding": "",
                "limit_combined": math.nan}
    if steps is not None:
        sim.n_steps = min(sim.n_steps, steps)
    out = {"dt": sim.dt, "dt_binding": sim.binding,
           **{f"limit_{k.strip('_')}": v for k, v in sim.limits.items()}}
    try:
        sim.run()
        out.update(completed=1, reason=sim.stop_reason)
    except BlowUp as e:
        out.update(completed=0, reason=str(e))
    rec = scene.recorders[0]
    data = rec.data
    out["max_cfl"] = float(sim.max_cfl)
    if "area_change" in data and data["area_change"]:
        vals = np.array(data["area_change"], float)
        out["area_drift"] = float(vals[np.isfinite(vals)][-1]) if np.isfinite(vals).any() else math.nan
    if "occlusion" in data and data["occlusion"]:
        occ = np.array(data["occlusion"], float)
        out["max_occlusion"] = float(np.nanmax(occ)) if np.isfinite(occ).any() else math.nan
    out["steps"] = int(scene.model.steps)
    return out


def largest_stable_dt(raw, dt_auto, iterations=5, probe_steps=2000, hi_factor=8.0, t_end=None):
    """Bisection (in log dt) between the auto step (must be stable) and hi_factor × auto. Each probe runs
    `probe_steps` steps, or the simulated time `t_end` when given."""
    def stable(dt):
        r = dict(raw)
        span = float(t_end) if t_end else float(dt * probe_steps)
        r["time"] = {**raw.get("time", {}), "dt": float(dt), "t_end": span}
        return attempt(r, None if t_end else probe_steps)["completed"] == 1
    lo, hi = dt_auto, hi_factor * dt_auto
    if not math.isfinite(dt_auto):
        return {"largest_stable_dt": math.nan, "smallest_unstable_dt": math.nan, "auto_stable": 0}
    if not stable(lo):
        return {"largest_stable_dt": math.nan, "smallest_unstable_dt": lo, "auto_stable": 0}
    if stable(hi):
        return {"largest_stable_dt": hi, "smallest_unstable_dt": math.nan, "auto_stable": 1}
    for _ in range(iterations):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return {"largest_stable_dt": lo, "smallest_unstable_dt": hi, "auto_stable": 1}
