"""One run: config -> scene -> dt policy -> Simulation -> NetCDF (atomic). Used by the CLI and the workflow."""
import hashlib
import json
import logging
import math
import time

import xarray as xr

from . import __version__
from .output import apply_units, build_dataset, write_atomic
from .scenes import SCENES, add_output_recorders
from .simulation import Checkpoint, Simulation
from .timestep import choose_dt

log = logging.getLogger("solver")


def steps_for(dt, t_end, period=None):
    """(dt, n_steps) for the chosen dt and time.t_end. A scene with a period keeps a whole number of steps
    per beat, dt = period/ceil(period/dt), whatever t_end: the beat statistics rely on it; a t_end that is not
    a whole number of those steps is rounded up to the next step (the run ends less than one step after the
    t_end asked for; the file records t_end_reached). Without a period dt is lowered to t_end/n_steps so that
    the run ends at t_end."""
    if period:
        per_beat = math.ceil(period / dt - 1e-9)
        dt = period / per_beat
    n_steps = int(round(t_end / dt))
    if period:
        if n_steps * dt < t_end * (1 - 1e-9):
            n_steps = math.ceil(t_end / dt)
            log.info("time.t_end = %.6g is not a whole number of steps of dt = period/%d: running %d steps, "
                     "to t = %.6g", t_end, per_beat, n_steps, n_steps * dt)
        return dt, max(n_steps, 1)
    if abs(n_steps * dt - t_end) > 1e-9 * t_end:
        n_steps = math.ceil(t_end / dt)
        dt = t_end / n_steps
    return dt, n_steps


def checkpoint_tag(cfg, dt):
    """What a checkpoint must match to be resumed: the resolved config (hash), dt (repr: dt: auto comes from a
    power iteration whose round-off depends on the machine) and the solver version."""
    return {"config": hashlib.sha1(json.dumps(cfg, sort_keys=True, default=str).encode()).hexdigest(),
            "dt": repr(float(dt)), "solver": __version__}


def prepare(cfg, out=None):
    """Build the scene and its Simulation (dt chosen, recorders attached) without running it."""
    start = time.perf_counter()
    module = SCENES[cfg["scene"]["type"]]
    scene = add_output_recorders(module.build(cfg), cfg)
    m = scene.model
    u_scale = cfg["time"]["u_scale"] if cfg["time"]["u_scale"] != "auto" else scene.u_scale
    h = m.grid.h if hasattr(m, "grid") else 1.0
    dt, binding, limits = choose_dt(cfg["time"], m.dt_limits(), h, u_scale)
    dt *= cfg["time"]["dt_scale"]
    dt, n_steps = steps_for(dt, cfg["time"]["t_end"], scene.period)
    if hasattr(m, "fluid"):
        m.fluid.mean_mode = cfg["fluid"]["mean_mode"]
    if hasattr(m, "set_dt"):
        m.set_dt(dt)
    ckpt = Checkpoint(out + ".ckpt.npz", checkpoint_tag(cfg, dt)) if out else None
    sim = Simulation(m, dt, n_steps, scene.recorders, scene.stop_rules, binding=binding,
                     log_every=cfg["time"]["log_every"], checkpoint=ckpt,
                     checkpoint_every=cfg["time"]["checkpoint_every"], label=cfg["scene"]["type"],
                     beat_period=scene.period, u_runaway=1e3 * u_scale if u_scale else None)
    sim.limits = limits
    sim.t_end = n_steps * dt
    sim.startup_s = time.perf_counter() - start
    return scene, sim


def run(cfg, out, resume=False):
    """Run `cfg` and write `out`. Raises timestep.BlowUp (no file written) when the run goes unstable."""
    scene, sim = prepare(cfg, out)
    if resume and sim.checkpoint.exists():
        sim.checkpoint.load(sim)
    elif resume:
        log.warning("--resume: no checkpoint at %s, starting from t = 0", sim.checkpoint.path)
    sim.run()
    ds = dataset(scene, sim, cfg)
    write_atomic(ds, out)
    sim.checkpoint.remove()
    log.info("wrote %s", out)
    return ds


def dataset(scene, sim, cfg):
    run_attrs = {"dt": sim.dt, "dt_binding_limit": sim.binding, "steps": sim.model.steps,
                 "wall_time_s": sim.wall, "seconds_per_step": sim.seconds_per_step,
                 "first_step_s": sim.first_step_s, "startup_s": sim.startup_s, "threads": cfg["grid"]["threads"],
                 "max_cfl": sim.max_cfl, "stop_reason": sim.stop_reason,
                 "t_end_requested": cfg["time"]["t_end"], "t_end_reached": sim.model.t}
    if hasattr(sim.model, "fluid"):
        ub = sim.model.box_mean_velocity
        run_attrs.update(box_mean_velocity_x=float(ub[0]), box_mean_velocity_y=float(ub[1]))
    run_attrs.update({f"dt_limit_{k.strip('_')}": v for k, v in sim.limits.items()})
    run_attrs.update(scene.finish(sim))
    ds = build_dataset(sim.recorders, scene.coords, cfg, run_attrs, scene.title)
    for name, (dims, vals, attrs) in scene.static.items():
        ds[name] = xr.Variable(dims, vals, attrs)
    return apply_units(ds, cfg["output"]["units"])
