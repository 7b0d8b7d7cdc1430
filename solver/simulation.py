"""Simulation: the clock, stop rules, scheduled callbacks (recorders), guard, progress and checkpoints
around a model that only knows `step(Δt)`."""
import logging
import os
import sys
import time

import numpy as np


# The line a finished run logs; analysis.study.budget reads a job's wall seconds back from it (its 4th field).
DONE = "%s: done after %d steps (t = %.5g), %.2f s wall (first step %.2f s), %.3f ms/step; stop: %s"

log = logging.getLogger("solver")


class Recorder:
    """Callback sampling `sample(model) -> {name: value}` every `every` steps onto time dimension `dim`.
    `keep` > 0 keeps only the samples of the last `keep` time units (a rolling window: the fields of the final
    beat without storing every beat)."""

    def __init__(self, dim, every, sample, meta, keep=0.0):
        self.dim, self.every, self.sample, self.meta, self.keep = dim, int(every), sample, meta, float(keep)
        self.t, self.data = [], {k: [] for k in meta}

    def __call__(self, model):
        self.t.append(model.t)
        for k, v in self.sample(model).items():
            self.data[k].append(np.array(v, dtype=float, copy=True))
        if self.keep > 0:
            old = 0
            while model.t - self.t[old] > self.keep * (1 + 1e-9):
                old += 1
            if old:
                del self.t[:old]
                for v in self.data.values():
                    del v[:old]

    def state(self):
        return {"t": np.array(self.t), **{k: np.array(v) for k, v in self.data.items()}}

    def load_state(self, s):
        self.t = list(s["t"])
        self.data = {k: list(s[k]) for k in self.meta}


class Simulation:
    """Runs `model` with a fixed dt until `n_steps` or a stop rule says so.
    stop_rules: callables(sim) -> str | None (a reason string stops the run after the current step)."""

    def __init__(self, model, dt, n_steps, recorders=(), stop_rules=(), binding="", log_every=5.0,
                 checkpoint=None, checkpoint_every=0.0, u_runaway=None, label="run", beat_period=None):
        self.model, self.dt, self.n_steps = model, float(dt), int(n_steps)
        self.recorders, self.stop_rules = list(recorders), list(stop_rules)
        self.binding, self.log_every, self.label = binding, log_every, label
        self.checkpoint, self.checkpoint_every = checkpoint, checkpoint_every
        self.u_runaway = u_runaway
        self.max_cfl = 0.0
        self.beat_period = beat_period
        self.stop_reason = None
        self.wall = 0.0
        self.first_step_s = 0.0          # the first step of a run() call: includes numba compilation

    def _guard(self):
        cfl = self.model.guard(self.dt, self.binding, self.u_runaway)
        if cfl > self.max_cfl:
            self.max_cfl = cfl

    def run(self):
        m = self.model
        start_steps = m.steps
        t0 = last_log = last_ckpt = time.perf_counter()
        bar = None
        if sys.stderr.isatty():
            from tqdm import tqdm
            bar = tqdm(total=self.n_steps, initial=m.steps, disable=None, desc=self.label)
        if m.steps == 0:
            for r in self.recorders:
                r(m)
        first = True
        while m.steps < self.n_steps and self.stop_reason is None:
            m.step(self.dt)
            if first:
                self.first_step_s = time.perf_counter() - t0
                first = False
            self._guard()
            for r in self.recorders:
                if m.steps % r.every == 0:
                    r(m)
            for rule in self.stop_rules:
                reason = rule(self)
                if reason:
                    self.stop_reason = reason
            now = time.perf_counter()
            if bar is not None:
                bar.update(1)
            if now - last_log >= self.log_every:
                self._progress(now - t0, m.steps - start_steps)
                last_log = now
            if self.checkpoint and self.checkpoint_every > 0 and now - last_ckpt >= self.checkpoint_every:
                self.checkpoint.save(self)
                last_ckpt = now
        if bar is not None:
            bar.close()
        self.wall += time.perf_counter() - t0
        self.steps_run = m.steps - start_steps
        if self.stop_reason is None:
            self.stop_reason = "t_end reached"
        log.info(DONE, self.label, m.steps, m.t, self.wall, self.first_step_s, 1e3 * self.seconds_per_step,
                 self.stop_reason)
        return self

    @property
    def seconds_per_step(self):
        """Wall seconds per step without the first step of the last run() call (compilation)."""
        n = getattr(self, "steps_run", 0)
        if n <= 1:
            return self.wall / max(n, 1)
        return max(self.wall - self.first_step_s, 0.0) / (n - 1)

    def _progress(self, elapsed, done):
        m = self.model
        rate = done / elapsed if elapsed > 0 else 0.0
        eta = (self.n_steps - m.steps) / rate if rate > 0 else float("inf")
        beats = f", beats {m.t / self.beat_period:.2f}" if self.beat_period else ""
        log.info("%s: step %d/%d, t = %.5g%s, %.0f steps/s, ETA %.0f s (upper bound), max CFL %.3f",
                 self.label, m.steps, self.n_steps, m.t, beats, rate, eta, self.max_cfl)

    def state(self):
        s = {"sim_max_cfl": self.max_cfl, "sim_wall": self.wall}
        for k, r in enumerate(self.recorders):
            for key, v in r.state().items():
                s[f"rec{k}_{key}"] = v
        return s

    def load_state(self, s):
        self.max_cfl = float(s["sim_max_cfl"])
        self.wall = float(s["sim_wall"])
        for k, r in enumerate(self.recorders):
            pre = f"rec{k}_"
            r.load_state({key[len(pre):]: v for key, v in s.items() if key.startswith(pre)})


class Checkpoint:
    """Model + simulation state in one .npz, written atomically next to the output. `tag` identifies the run:
    a dict of fields (run.prepare: the config hash, dt and the solver version), or a string; the state format
    is always part of it. A checkpoint with another tag (or none: an older format) is not resumed, and the
    warning names the fields that differ."""
    FORMAT = 3
    FIELD_NAMES = {"format": "state format", "config": "config (hash of the resolved config)",
                   "dt": "time step dt", "solver": "solver version", "run": "run tag"}

    def __init__(self, path, tag=""):
        fields = dict(tag) if isinstance(tag, dict) else ({"run": tag} if tag else {})
        self.path = path
        self.fields = {"format": str(self.FORMAT), **{k: str(v) for k, v in fields.items()}}
        self.tag = "; ".join(f"{k} {v}" for k, v in self.fields.items())
        self.mismatch = None             # why the last load() refused the checkpoint

    @staticmethod
    def parse(tag):
        """Tag string -> {field: value} (an unparsable part is kept whole under its own text)."""
        out = {}
        for part in filter(None, str(tag).split("; ")):
            k, _, v = part.partition(" ")
            out[k] = v
        return out

    def differences(self, stored):
        """Text naming what differs between a stored tag and this run's."""
        if not stored:
            return "it has no tag (an older state format)"
        old = self.parse(stored)
        diffs = [f"{self.FIELD_NAMES.get(k, k)}: checkpoint {old.get(k, '(none)')!r}, this run {v!r}"
                 for k, v in self.fields.items() if old.get(k) != v]
        extra = sorted(set(old) - set(self.fields))
        if extra:
            diffs.append("fields this run does not have: " + ", ".join(extra))
        return "different " + "; ".join(diffs)

    def save(self, sim):
        state = {**sim.model.state(), **sim.state(), "checkpoint_tag": np.array(self.tag)}
        tmp = self.path + f".tmp-{os.getpid()}.npz"
        np.savez(tmp, **state)
        os.replace(tmp, self.path)
        log.info("checkpoint at step %d -> %s", sim.model.steps, self.path)

    def exists(self):
        return os.path.exists(self.path)

    def load(self, sim):
        """Resume from the checkpoint; False (state untouched, `mismatch` says why) if its tag differs: another
        config, dt, solver version or state format."""
        with np.load(self.path, allow_pickle=False) as z:
            s = {k: z[k] for k in z.files}
        stored = str(s.get("checkpoint_tag", ""))
        if stored != self.tag:
            self.mismatch = self.differences(stored)
            log.warning("checkpoint %s not resumed, it was written by another run (%s): starting from t = 0",
                        self.path, self.mismatch)
            return False
        self.mismatch = None
        sim.model.load_state(s)
        sim.load_state(s)
        log.info("resumed from %s at step %d (t = %.5g)", self.path, sim.model.steps, sim.model.t)
        return True

    def remove(self):
        if os.path.exists(self.path):
            os.remove(self.path)
