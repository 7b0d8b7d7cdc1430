"""Is the Wo = 10 jitter physical? The share of U* fluctuation power above harmonic H of the beat over beats
2-3 (D = 100, Wo = 10, N = 128) at the auto step, at half of it, and with softer target points (κ = 3e5).

    python -m analysis.jitter [--harmonic 50]     (≈ 1 min on one core)"""
import argparse

import numpy as np

from solver.config import resolve
from solver.run import prepare

from .waveform import hf_power_fraction

CASES = {"auto step": {}, "dt / 2": {"time": {"dt_scale": 0.5}}, "kappa 3e5": {"scene": {"target_stiffness": 3e5}}}


def probe(extra, harmonic, beats=3.0):
    raw = {"scene": {"type": "racetrack", "D": 100.0, "womersley": 10.0, "beats": {"min": 100}},
           "grid": {"n": 128}, "time": {"t_end": beats}, "output": {"every": 10}}
    for k, v in extra.items():
        raw[k].update(v)
    scene, sim = prepare(resolve(raw))
    sim.run()
    rec = scene.recorders[0]
    t, u = np.array(rec.t), np.array(rec.data["u_star"]).ravel()
    sel = t > 1
    return sim.dt, hf_power_fraction(u[sel], t[sel], harmonic)


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--harmonic", type=float, default=50)
    a = ap.parse_args()
    print(f"| case | dt | power share above harmonic {a.harmonic:g} |\n|---|---|---|")
    for name, extra in CASES.items():
        dt, share = probe(extra, a.harmonic)
        print(f"| {name} | {dt:.3g} | {share:.3f} |")
