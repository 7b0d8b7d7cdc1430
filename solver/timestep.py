"""dt policy: the explicit limits of the scheme and the guard that names what broke.

Structural limit: Δt* = 2/√λ_max(J P S K/ρ), the structure's stiffness as the fluid sees it through
spreading and interpolation (dt_estimate.py, a power iteration at start-up). Advective limit: Δt ≤ cfl·h/|u|
with the scene's velocity scale. dt: auto = min(safety·Δt*, advective limit)."""
import logging
import math

import numpy as np

log = logging.getLogger("solver")


class BlowUp(RuntimeError):
    """The run went unstable; the message names step, time, max |u|, CFL and the likely cause."""


def choose_dt(time_cfg, limits, h, u_scale):
    """(dt, binding limit name, dict of limits) for dt: auto or a fixed dt (warned if above the estimate)."""
    lim = {k: v for k, v in limits.items()}
    if u_scale and u_scale > 0:
        lim["advective_cfl"] = time_cfg["cfl"] * h / u_scale
    struct = {k: v for k, v in lim.items()
              if k != "advective_cfl" and not k.startswith("_") and not k.startswith("accuracy_")}
    candidates = {k: v for k, v in lim.items() if k.startswith("accuracy_")}
    if "_combined" in lim:
        candidates["structure(" + min(struct, key=struct.get) + ")"] = time_cfg["safety"] * lim["_combined"]
    if "advective_cfl" in lim:
        candidates["advective_cfl"] = lim["advective_cfl"]
    estimate = min(candidates.values()) if candidates else None
    binding = min(candidates, key=candidates.get) if candidates else "none"
    if time_cfg["dt"] == "auto":
        if estimate is None:
            raise ValueError("time.dt: 'auto' needs a structure or a velocity scale; give a number")
        log.info("dt auto = %.4g (binding limit: %s; limits: %s)", estimate, binding,
                 ", ".join(f"{k}={v:.3g}" for k, v in lim.items()))
        return estimate, binding, lim
    dt = float(time_cfg["dt"])
    if estimate is not None and dt > estimate:
        log.warning("time.dt = %.4g exceeds the explicit-limit estimate %.4g (%s): expect instability",
                    dt, estimate, binding)
    return dt, "fixed", lim


def check_state(step, t, max_u, dt, h, binding, finite, u_runaway):
    """Raise BlowUp when the state is non-finite, CFL > 1 or |u| ran away."""
    cfl = max_u * dt / h if math.isfinite(max_u) else math.inf
    why = None
    if not finite or not math.isfinite(max_u):
        why = "non-finite velocity or positions (NaN/Inf)"
    elif cfl > 1.0:
        why = f"CFL {cfl:.3g} > 1"
    elif max_u > u_runaway:
        why = f"runaway velocity (max |u| {max_u:.3g} > {u_runaway:.3g})"
    if why:
        raise BlowUp(f"blow-up at step {step}, t = {t:.6g}: {why}; max |u| = {max_u:.4g}, CFL = {cfl:.3g}, "
                     f"dt = {dt:.4g}. Likely cause: time step above the {binding} stability limit "
                     "(lower time.dt or use dt: auto / a smaller time.safety)")
