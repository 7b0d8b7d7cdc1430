"""The FitzHugh-Nagumo cable alone: no fluid, no structure. One beat = one time unit (F FHN units)."""
import math

import numpy as np

from ..schema import Spec
from ..fhn import Cable, FHNParams, auto_dx
from ..simulation import Recorder
from ..timestep import BlowUp
from .scene import Scene


def fhn_schema():
    """FHN keys shared with the racetrack (scene.fhn.*). Defaults: paper Table 2 except ε (see README)."""
    return {
        "v_a": Spec("number", 0.1, "threshold potential v_a (paper Table 2)", lo=0, hi=0.5, hi_open=True),
        "epsilon": Spec("number", 0.01, "blocking strength ε (paper prints 0.1, which does not propagate)",
                        lo=0, hi=1),
        "gamma": Spec("number", 0.5, "resetting rate γ (paper Table 2)", lo=0, hi=10),
        "stimulus": Spec("number", 0.5, "pacemaker current amplitude I (paper Table 2)", lo=0, hi=10),
        "stimulus_duration": Spec("number", 5.0, "stimulus duration per beat, FHN time units", lo=0, lo_open=True),
        "fhn_per_beat": Spec("number", 128.0, "F: FHN time units per beat (dt_f = dt·F/T)", lo=0, lo_open=True),
        "length": Spec("number", 1000.0, "FHN length of the whole flexible section", lo=0, lo_open=True),
        "excitable": Spec("list", [0.075, 0.85], "excitable region [start, end], fractions of the section",
                          lo=0, hi=1),
        "pacemaker": Spec("list", [0.175, 0.225], "pacemaker region [start, end], fractions of the section",
                          lo=0, hi=1),
        "dx": Spec("number_or_auto", "auto", "cable spacing (FHN length); auto = min(1, √(2D)/5)", lo=0,
                   lo_open=True),
    }


def check_fhn(f, prefix="scene.fhn."):
    errs = []
    for key in ("excitable", "pacemaker"):
        v = f[key]
        if len(v) != 2 or not all(isinstance(x, (int, float)) for x in v) or not 0 <= v[0] < v[1] <= 1:
            errs.append(f"{prefix}{key}: must be [start, end] with 0 <= start < end <= 1 (got {v!r})")
    if not errs:
        (e0, e1), (p0, p1) = f["excitable"], f["pacemaker"]
        if not (e0 <= p0 and p1 <= e1):
            errs.append(f"{prefix}pacemaker: must lie inside {prefix}excitable {f['excitable']} (got {f['pacemaker']})")
    return errs


SCHEMA = {
    "D": Spec("number", 1.0, "FHN diffusivity D", lo=0, lo_open=True, hi=1e4),
    "fhn": fhn_schema(),
    "s_points": Spec("integer", 400, "max number of cable points stored in the output", lo=2),
}


def check(cfg):
    return check_fhn(cfg["scene"]["fhn"])


_NO_GRID = "the FHN cable alone: no grid, no fluid, no structure"
# keys of the grid, the fluid and their outputs (grid.threads is accepted: the workflow passes it to every run)
IGNORES = {**{f"grid.{k}": _NO_GRID for k in ("n", "length", "height", "layout", "precision", "offset")},
           **{f"fluid.{k}": _NO_GRID for k in ("rho", "mu", "kernel", "mean_mode")},
           "time.scheme": _NO_GRID + "; the cable has its own explicit step",
           **{f"time.{k}": _NO_GRID + "; dt: auto is the cable's accuracy limit" for k in ("cfl", "safety", "u_scale")},
           **{f"output.{k}": _NO_GRID + "; the cable's potentials are always stored"
              for k in ("fields", "fields_every", "markers", "markers_every", "keep_last")}}


def make_cable(D, f, dt_f):
    """Cable over the excitable region; pacemaker in cable fractions."""
    (e0, e1), (p0, p1) = f["excitable"], f["pacemaker"]
    length = (e1 - e0) * f["length"]
    dx = auto_dx(D) if f["dx"] == "auto" else f["dx"]
    nodes = max(3, int(math.ceil(length / dx)))
    params = FHNParams(D, f["v_a"], f["epsilon"], f["gamma"], f["stimulus"], f["stimulus_duration"])
    pm = ((p0 - e0) / (e1 - e0), (p1 - e0) / (e1 - e0))
    return Cable(params, length, nodes, pm, dt_f, beat=f["fhn_per_beat"])


class CableModel:
    """Model wrapper: the cable on the beat clock (t in beats, Δt_f = Δt·F)."""

    def __init__(self, cable):
        self.cable = cable
        self.t, self.steps = 0.0, 0
        self._dt, self._t0, self._s0 = None, 0.0, 0     # clock: t = t0 + (steps − s0)·dt per segment of dt

    def set_dt(self, dt):
        self.cable.set_dt(dt * self.cable.beat)

    def step(self, dt):
        if dt != self._dt:
            self._dt, self._t0, self._s0 = dt, self.t, self.steps
        self.cable.step()
        self.steps += 1
        self.t = self._t0 + (self.steps - self._s0) * dt

    def dt_limits(self):
        return {"accuracy_fhn": 0.025 / self.cable.beat}   # dt_f = 0.025 FHN units (front error < 1 %)

    def guard(self, dt, binding, u_runaway=None):
        if not np.isfinite(self.cable.v[self.cable.n // 2]) or (self.steps % 50 == 0 and
                                                              not np.all(np.isfinite(self.cable.v))):
            raise BlowUp(f"blow-up at step {self.steps}, t = {self.t:.6g}: non-finite FHN potential")
        return 0.0

    def state(self):
        return {"t": self.t, "steps": self.steps, "clock": np.array([np.nan if self._dt is None else self._dt,
                                                                     self._t0, self._s0]),
                **{"cable_" + k: v for k, v in self.cable.state().items()}}

    def load_state(self, s):
        self.t, self.steps = float(s["t"]), int(s["steps"])
        dt, self._t0, s0 = (float(x) for x in s["clock"])
        self._dt, self._s0 = (None if np.isnan(dt) else dt), int(s0)
        self.cable.load_state({k[6:]: v for k, v in s.items() if k.startswith("cable_")})


def build(cfg):
    sc, f = cfg["scene"], cfg["scene"]["fhn"]
    cable = make_cable(sc["D"], f, 0.025)
    model = CableModel(cable)
    stride = max(1, int(math.ceil(cable.n / sc["s_points"])))
    sel = np.arange(0, cable.n, stride)
    pm_centre = float(np.mean(cable.s[cable.stim_mask > 0]))
    def sample(m):
        """Potentials and the front; the speed uses the previous stored sample (so it survives a resume)."""
        left, right = cable.front()
        t_prev = rec.t[-2] if len(rec.t) > 1 else m.t     # rec.t already holds the current time
        r_prev = float(rec.data["front"][-1]) if rec.data["front"] else math.nan
        speed = (right - r_prev) / ((m.t - t_prev) * cable.beat) if m.t > t_prev else math.nan
        return {"v": cable.v[sel], "w": cable.w[sel], "front": right, "front_left": left,
                "reach": right - pm_centre if np.isfinite(right) else 0.0, "front_speed": speed,
                "v_max": cable.v.max()}
    meta = {"v": (("s",), "1", "FHN membrane potential v"), "w": (("s",), "1", "FHN blocking variable w"),
            "front": ((), "1", "rightmost position with v > 0.3 (FHN length units)"),
            "front_left": ((), "1", "leftmost position with v > 0.3 (FHN length units)"),
            "reach": ((), "1", "distance of the right front from the pacemaker centre (FHN length units)"),
            "front_speed": ((), "1", "speed of the right front between samples (FHN lengths per FHN time unit)"),
            "v_max": ((), "1", "max of v on the cable")}
    rec = Recorder("time", cfg["output"]["every"], sample, meta)
    coords = {"s": (cable.s[sel], {"units": "1", "long_name": "position along the excitable cable (FHN length "
                                                              "units)"})}

    def finish(sim):
        return {"cable_nodes": cable.n, "cable_dx": cable.dx, "cable_length": cable.length,
                "dt_fhn": cable.dt, "pacemaker_centre": pm_centre}
    return Scene(model, "FitzHugh-Nagumo cable", [rec], coords, period=1.0, finish=finish)
