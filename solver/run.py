"""One run: config -> scene -> dt policy -> Simulation -> NetCDF (atomic). Used by the CLI and the workflow."""
import hashlib
import json
import logging
import math
import time

import xarray as xr

from .output import build_dataset, write_atomic
from .simulation import Checkpoint, Simulation
from .timestep import choose_dt

log = logging.getLogger("solver")


def prepare(cfg, out=None):
    """Build the scene and its Simulation (dt chosen, recorders attached) without running it."""
    from .scenes import SCENES, add_output_recorders
    start = time.perf_counter()
    module = SCENES[cfg["scene"]["type"]]
    scene = add_output_recorders(module.build(cfg), cfg)
    m = scene.model
    u_scale = cfg["time"]["u_scale"] if cfg["time"]["u_scale"] != "auto" else scene.u_scale
    h = m.grid.h if hasattr(m, "grid") else 1.0
    dt, binding, limits = choose_dt(cfg["time"], m.dt_limits(), h, u_scale)
    dt *= cfg["time"]["dt_scale"]
    t_end = cfg["time"]["t_end"]
    if scene.period:   # whole number of steps per beat so beat averages are exact
        per_beat = math.ceil(scene.period / dt - 1e-9)
        dt = scene.period / per_beat
    n_steps = int(round(t_end / dt))
    if abs(n_steps * dt - t_end) > 1e-9 * t_end:
        n_steps = math.ceil(t_end / dt)
        dt = t_end / n_steps
    if hasattr(m, "set_dt"):
        m.set_dt(dt)
    tag = hashlib.sha1(json.dumps(cfg, sort_keys=True, default=str).encode()).hexdigest()
    ckpt = Checkpoint(out + ".ckpt.npz", tag) if out else None
    sim = Simulation(m, dt, n_steps, scene.recorders, scene.stop_rules, binding=binding,
                     log_every=cfg["time"]["log_every"], checkpoint=ckpt,
                     checkpoint_every=cfg["time"]["checkpoint_every"], label=cfg["scene"]["type"],
                     beat_period=scene.period, u_runaway=1e3 * u_scale if u_scale else None)
    sim.limits = limits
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
                 "max_cfl": sim.max_cfl, "stop_reason": sim.stop_reason}
    run_attrs.update({f"dt_limit_{k.strip('_')}": v for k, v in sim.limits.items()})
    run_attrs.update(scene.finish(sim))
    ds = build_dataset(sim.recorders, scene.coords, cfg, run_attrs, scene.title)
    for name, (dims, vals, attrs) in scene.static.items():
        ds[name] = xr.Variable(dims, vals, attrs)
    return ds
