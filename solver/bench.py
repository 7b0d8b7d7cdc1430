"""Benchmark tables: `python -m solver.bench [--sizes 128 256 512] [--repeats 5] [--threads 1 2]`.

Membrane table, per N: ≈ 4N Lagrangian points (a spring membrane of ≈ 2N points at ds = h/2 and ≈ 2N target
points), ms per IB step (median of repeated blocks), the 8 FFTs of a step alone, their ratio, the
FitzHugh-Nagumo cable step at the racetrack's default cable resolution, Python-heap bytes allocated per step
inside the loop (tracemalloc), and peak resident memory.

Racetrack table, per N, thread count, time scheme and grid precision (`--schemes midpoint ab3`, `--precision
float32 float64`: the variants' timing blocks alternate, and the speed-up column is the median of the paired
block ratios against the first variant): the default racetrack (D = 100,
Wo = 1) with dt: auto, ms per step, its ratio to the 8-FFT time (median of paired step blocks and FFT probes),
the share of each phase of the step (each phase's own function timed alone on the model's arrays, against the
median step time; "other" is the rest: position updates, loop overhead), steps per beat and wall seconds per beat
(steps per beat × ms per step), and the fluid step's dispatch share: the fluid step's time minus its kernels'
and FFTs' own times (each called alone on the fluid's arrays), as a share of the step (one thread). Every timing
runs the solver's own code unmodified."""
import argparse
import resource
import time
import tracemalloc

import numpy as np

from . import delta
from .config import resolve
from .fhn import Cable, FHNParams
from .forces import Springs, Targets
from .grid import Grid
from .model import IBModel
from .run import prepare
from .structure import Structure


def build(n, kernel="cosine", layout="staggered"):
    g = Grid(n, 1.0, layout)
    ds = 0.5 * g.h
    st = Structure(ds)
    m1 = int(2 * n)
    th = np.linspace(0, 2 * np.pi, m1, endpoint=False)
    R1 = m1 * ds / (2 * np.pi)
    a = st.add_group("membrane", np.stack([0.5 + R1 * np.cos(th), 0.5 + 1.02 * R1 * np.sin(th)], 1))
    R2 = 0.35
    b = st.add_group("targets", np.stack([0.5 + R2 * np.cos(th), 0.5 + R2 * np.sin(th)], 1))
    st.finalize()
    springs = Springs(a, np.roll(a, -1), 1.0 / ds, 0.0, name="membrane")
    targets = Targets(b, 1e3 * ds, st.X[b], name="targets")
    return IBModel(g, 1.0, 0.01, st, [springs, targets], kernel=kernel)


def time_steps(model, dt, steps, repeats):
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(steps):
            model.step(dt)
        samples.append((time.perf_counter() - t0) / steps)
    return float(np.median(samples))


def time_cable(n_nodes, dt_f, steps, repeats):
    p = FHNParams(D=100.0)
    c = Cable(p, length=775.0, nodes=n_nodes, pacemaker=(0.13, 0.19), dt=dt_f)
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(steps):
            c.step(0.0)
        samples.append((time.perf_counter() - t0) / steps)
    return float(np.median(samples))


def fft_time(fluid, repeats=50):
    """Median seconds of the 8 real FFTs of one midpoint step (4 r2c + 4 c2r), each plan execution timed alone,
    on the fluid's own plans and buffers (`fluid.plans`: real -> spec forward, spec -> u_half inverse). Between
    steps only scratch is touched: the FFT buffers and u_half, which every step rewrites before reading."""
    plans, scale = fluid.plans, 1.0 / fluid.grid.cells
    samples = []
    for _ in range(repeats):
        total = 0.0
        for _ in range(2):
            for i in range(2):
                t0 = time.perf_counter()
                plans.forward(i)
                total += time.perf_counter() - t0
            np.multiply(fluid.uh, scale, out=plans.spec)     # a c2r input like the step's (the plan destroys it)
            for i in range(2):
                t0 = time.perf_counter()
                plans.inverse("u_half", i)
                total += time.perf_counter() - t0
        samples.append(total)
    return float(np.median(samples))


def phase_times(model, dt, steps):
    """Seconds per step of each phase of IBModel.step: the functions the step calls, called as it calls them on
    the model's own arrays, each in a timed block of `steps` calls (nothing is wrapped or replaced: the step
    itself is timed separately, unmodified). Interpolation counts twice (uⁿ at Xⁿ, u½ at X½); spreading goes
    into a scratch grid array (the model's f½ must stay zero between steps); the fluid steps with the model's
    (zero) force array. The model's state (fluid, AB history, positions, drivers) is restored afterwards."""
    saved = model.state()
    g, fl, h, kid, off = model.grid, model.fluid, model.grid.h, model.kid, model.grid.offsets
    t_half = model.t + 0.5 * dt
    f = g.real_array(2)

    def block(call):
        t0 = time.perf_counter()
        for _ in range(steps):
            call()
        return (time.perf_counter() - t0) / steps

    def interpolation():
        delta.interpolate(fl.u[0], fl.u[1], model.X, model.U, kid, h, off)
        delta.interpolate(fl.u_half[0], fl.u_half[1], model.X_half, model.U, kid, h, off)

    def drivers():
        for d in model.drivers:
            d(model, t_half, dt)

    try:
        out = {"interpolation": block(interpolation),
               "spreading": block(lambda: delta.spread(model.X_half, model.F, f[0], f[1], h, kid, off)),
               "forces": block(lambda: model.compute_forces(model.X_half, t_half)),
               "FHN + muscles": block(drivers),
               "fluid": block(lambda: fl.step(dt, model.f))}
    finally:
        model.load_state(saved)
    return out


PHASES = ("fluid", "interpolation", "spreading", "forces", "FHN + muscles")


def racetrack_case(n, threads, scheme, precision="float64", planner="estimate", warm=20):
    """The default racetrack (D = 100, Wo = 1, dt: auto) and its Simulation, after `warm` steps (compile, leave
    the start-up transient)."""
    cfg = resolve({"scene": {"type": "racetrack", "D": 100.0, "womersley": 1.0},
                   "grid": {"n": n, "threads": threads, "precision": precision, "fft_planner": planner},
                   "time": {"t_end": 14.0, "scheme": scheme}})
    scene, sim = prepare(cfg)
    for _ in range(warm):
        scene.model.step(sim.dt)
    return scene, sim


def fluid_kernel_times(fl, dt, steps):
    """Seconds per step of the fluid step's own kernels and FFTs, each called alone on the fluid's arrays as an
    AB step calls them (advection, forward FFTs, spectral update, inverse FFTs, the mean swap), and of the
    whole fluid step: their difference is the Python dispatch between them. State restored afterwards."""
    from .advection import AB3, advection_rhs, advection_rhs_mac, swap_mean
    from .fluid import spectral_full
    g = fl.grid
    saved = (fl.uh.copy(), fl.u.copy(), fl.history())
    kernel = advection_rhs_mac if g.staggered else advection_rhs
    r = fl._real
    fl._tables(dt)
    k1, k2 = fl._keep[0].copy(), fl._keep[1].copy()
    force = g.real_array(2)
    calls = {
        "advection": lambda: kernel(fl.u[0], fl.u[1], force[0], force[1], r(1.0 / fl.rho), True, fl._r[0], fl._r[1],
                                    r(g.h), fl._rowmax, k1, k2, AB3, False, 0, g.ny),
        "FFT": lambda: (fl.plans.forward_all(), fl.plans.inverse_all("u_half")),
        "spectral": lambda: spectral_full(fl.uh, fl._c, fl._c, fl.ph, False, fl.ax, fl.ay,
                                          fl.inv_d2, fl._grow, fl._shrink, r(dt), r(fl.rho), r(fl._scale), 0, g.ny),
        "swap": lambda: swap_mean(fl.u, fl.u_half, 0, g.ny)}
    out = {}
    try:
        for name, call in calls.items():
            t0 = time.perf_counter()
            for _ in range(steps):
                call()
            out[name] = (time.perf_counter() - t0) / steps
        t0 = time.perf_counter()
        for _ in range(steps):
            fl.step(dt, force)
        out["fluid step"] = (time.perf_counter() - t0) / steps
    finally:
        fl.uh[...], fl.u[...] = saved[0], saved[1]
        fl.load_history(saved[2])
    return out


def racetrack_rows(n, threads, schemes, repeats, precisions=("float64",), planners=("estimate",)):
    """One row per (scheme, precision, FFTW planner); their timing blocks alternate (side by side in one run),
    and the last column is the median of the paired block ratios against the first."""
    variants = [(s, p, q) for s in schemes for p in precisions for q in planners]
    cases = [racetrack_case(n, threads, s, p, q) for s, p, q in variants]
    steps = max(20, int(2e6 / n**2))
    samples = [[] for _ in cases]
    ffts = [[] for _ in cases]
    for _ in range(repeats):           # step blocks and FFT probes alternate: their ratio is paired
        for k, (scene, sim) in enumerate(cases):
            samples[k].append(time_steps(scene.model, sim.dt, steps, 1))
            ffts[k].append(fft_time(scene.model.fluid, repeats=max(10, steps // 4)))
    rows = []
    for k, (scene, sim) in enumerate(cases):
        m, dt = scene.model, sim.dt
        t_step = float(np.median(samples[k]))
        t_fft = float(np.median(ffts[k]))
        step_fft = float(np.median(np.array(samples[k]) / np.array(ffts[k])))
        phase = phase_times(m, dt, steps)
        share = [100 * phase[p] / t_step for p in PHASES]
        per_beat = round(scene.period / dt)
        ratio = float(np.median(np.array(samples[0]) / np.array(samples[k])))
        kern = fluid_kernel_times(m.fluid, dt, steps)
        own = sum(v for k, v in kern.items() if k != "fluid step")
        dispatch = 100 * (kern["fluid step"] - own) / t_step
        rows.append((n, threads, " ".join(variants[k]), m.structure.nb, 1e3 * t_step, 1e3 * t_fft,
                     step_fft, *share, 100 - sum(share), per_beat, per_beat * t_step, sim.binding, ratio, dispatch))
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m solver.bench", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[128, 256, 512])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--kernel", default="cosine")
    ap.add_argument("--layout", default="staggered", choices=["staggered", "collocated"])
    ap.add_argument("--threads", type=int, nargs="+", default=[1], help="thread counts of the racetrack rows")
    ap.add_argument("--schemes", nargs="+", default=["ab3"], choices=["midpoint", "ab2", "ab3"],
                    help="time schemes of the racetrack rows (timed in alternating blocks)")
    ap.add_argument("--precision", nargs="+", default=["float64"], choices=["float64", "float32"],
                    help="grid precisions of the racetrack rows (timed in alternating blocks with the schemes)")
    ap.add_argument("--planner", nargs="+", default=["estimate"], choices=["estimate", "measure"],
                    help="FFTW planners of the racetrack rows (timed in alternating blocks with the schemes)")
    ap.add_argument("--no-membrane", action="store_true", help="only the racetrack table")
    args = ap.parse_args(argv)
    if not args.no_membrane:
        membrane_table(args)
    hdr = ("N", "threads", "scheme", "points", "ms/step", "FFT ms", "step/FFT", *(p + " %" for p in PHASES),
           "other %", "steps/beat", "s/beat", "dt set by",
           f"speed-up vs {args.schemes[0]} {args.precision[0]} {args.planner[0]} (paired median)", "fluid dispatch %")
    print("\nRacetrack (D = 100, Wo = 1, dt: auto; medians of repeated blocks; phases timed alone, share of the step)\n")
    print("| " + " | ".join(hdr) + " |")
    print("|" + "---|" * len(hdr))
    for n in args.sizes:
        for th in args.threads:
            for r in racetrack_rows(n, th, args.schemes, args.repeats, args.precision, args.planner):
                print(f"| {r[0]} | {r[1]} | {r[2]} | {r[3]} | {r[4]:.3f} | {r[5]:.3f} | {r[6]:.2f} | "
                      + " | ".join(f"{x:.1f}" for x in r[7:13]) + f" | {r[13]} | {r[14]:.2f} | {r[15]} | {r[16]:.2f} "
                      f"| {r[17]:.1f} |")


def membrane_table(args):
    rows = []
    for n in args.sizes:
        m = build(n, args.kernel, args.layout)
        dt = 0.2 * m.dt_limits()["_combined"]
        steps = max(20, int(4e6 / n**2))
        m.step(dt)  # compile
        t_step = time_steps(m, dt, steps, args.repeats)
        t_fft = fft_time(m.fluid, repeats=max(20, steps // 2))
        t_fhn = time_cable(7000, 0.0256, 200, args.repeats)
        tracemalloc.start()
        for _ in range(10):
            m.step(dt)
        base = tracemalloc.get_traced_memory()[0]
        tracemalloc.reset_peak()
        for _ in range(10):
            m.step(dt)
        cur, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        alloc = (peak - base) / 10
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        rows.append((n, m.structure.nb, 1e3 * t_step, 1e3 * t_fft, t_step / t_fft, 1e3 * t_fhn,
                     100 * t_fhn / t_step, alloc, rss, n * n * 8))
    hdr = ("N", "points", "ms/step", "FFT ms", "step/FFT", "FHN ms", "FHN %", "heap B/step", "peak RSS MB")
    print("| " + " | ".join(hdr) + " |")
    print("|" + "---|" * len(hdr))
    for r in rows:
        print(f"| {r[0]} | {r[1]} | {r[2]:.3f} | {r[3]:.3f} | {r[4]:.2f} | {r[5]:.4f} | {r[6]:.1f} | "
              f"{r[7]:.0f} (grid array: {r[9]}) | {r[8]:.0f} |")


if __name__ == "__main__":
    main()
