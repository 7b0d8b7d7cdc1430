"""What an implicit treatment of the rigid (target) points would cost: `python -m solver.bench_rigid [--sizes 128]`.

The explicit targets (κ = 1e6) set Δt on the default racetrack. Treating them implicitly with their true mobility
means solving (I + ¼Δt² K½ M_TT K½) G = b every step, M_TT = J P S/ρ restricted to the target points (the
linearised-IB mobility of dt_estimate.py) and K their node stiffness; its condition number is 1 + (Δt/Δt*_T)².
Per N this prints, for steps r·Δt*_T: the conjugate-gradient iterations to a relative residual of 1e-4 and 1e-8
(zero start) for a random right-hand side and for the target forces of the running flow; the cost of one
application of M_TT as a fraction of a step (median of paired blocks, side by side in one process); and the
work per beat in step-equivalents at the step the other parts allow (the structural limit without the targets,
× safety), against the explicit run's steps per beat."""
import argparse
import time

import numpy as np

from .bench import racetrack_case
from .config import COMMON
from .dt_estimate import LinearisedIB, largest_eigenvalue, peak_stiffness
from .forces import Targets


def conjugate_gradient(apply, b, tol, max_iter=500):
    """Iterations of CG on the SPD operator `apply` until |r| < tol·|b| (zero start)."""
    x = np.zeros_like(b)
    r = b.copy()
    p, rr, stop = r.copy(), np.sum(r * r), tol * np.sqrt(np.sum(b * b))
    for k in range(1, max_iter + 1):
        Ap = apply(p)
        a = rr / np.sum(p * Ap)
        x += a * p
        r -= a * Ap
        rn = np.sum(r * r)
        if np.sqrt(rn) < stop:
            return k
        p = r + (rn / rr) * p
        rr = rn
    return max_iter


def rows(n, ratios, repeats):
    scene, sim = racetrack_case(n, 1, COMMON["time"]["scheme"].default, warm=0)
    m = scene.model
    targets = [f for f in m.forces if isinstance(f, Targets)]
    T = np.concatenate([f.idx for f in targets])
    sq = np.sqrt(np.concatenate([f.stiffness for f in targets]))[:, None]
    op = LinearisedIB(m)
    G, Z = np.zeros((m.structure.nb, 2)), np.zeros((m.structure.nb, 2))

    def mobility(v):                      # K½ M_TT K½ v on the target points
        G[...] = 0.0
        G[T] = sq * v
        op.mobility(G, Z)
        return sq * Z[T]

    rng = np.random.default_rng(0)
    lam_t, _ = largest_eigenvalue(op, targets, rng.standard_normal(G.shape))
    # the rest of the structure (supports still holding it at the targets, muscles at their peak)
    with peak_stiffness(m.forces, zero=targets):
        lam_rest, _ = largest_eigenvalue(op, m.forces, rng.standard_normal(G.shape))
    dt_t, dt_rest = 2 / np.sqrt(lam_t), 2 / np.sqrt(lam_rest)
    for _ in range(200):
        m.step(sim.dt)
    F = np.zeros_like(G)
    for f in targets:
        f.add(m.X, m.t, F)
    rhs = {"random": rng.standard_normal((len(T), 2)), "flow": F[T] / sq}
    ta, ts = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(10):
            mobility(rhs["random"])
        ta.append((time.perf_counter() - t0) / 10)
        t0 = time.perf_counter()
        for _ in range(10):
            m.step(sim.dt)
        ts.append((time.perf_counter() - t0) / 10)
    cost = float(np.median(np.array(ta) / np.array(ts)))
    period = scene.period
    explicit = round(period / sim.dt)
    out = []
    for r in ratios:
        c = 0.25 * (r * dt_t) ** 2
        its = {k: (conjugate_gradient(lambda v: v + c * mobility(v), b, 1e-4),
                   conjugate_gradient(lambda v: v + c * mobility(v), b, 1e-8)) for k, b in rhs.items()}
        steps = round(period / (r * dt_t))
        out.append((n, len(T), r, 1 + r * r, its, cost, steps, steps * (1 + its["flow"][0] * cost), explicit))
    allowed = COMMON["time"]["safety"].default * dt_rest / dt_t
    return out, allowed


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m solver.bench_rigid", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[128])
    ap.add_argument("--repeats", type=int, default=15)
    args = ap.parse_args(argv)
    hdr = ("N", "target points", "Δt/Δt*_T", "condition ≤", "CG it. random (1e-4 / 1e-8)",
           "CG it. flow (1e-4 / 1e-8)", "M_TT cost / step", "steps per beat", "step-equivalents per beat (1e-4)",
           "explicit steps per beat")
    print("| " + " | ".join(hdr) + " |")
    print("|" + "---|" * len(hdr))
    for n in args.sizes:
        table, allowed = rows(n, [0.7, 1.0, 1.5, 2.0, 3.0], args.repeats)
        for r in table:
            its = r[4]
            print(f"| {r[0]} | {r[1]} | {r[2]:.2f} | {r[3]:.2f} | {its['random'][0]} / {its['random'][1]} | "
                  f"{its['flow'][0]} / {its['flow'][1]} | {r[5]:.2f} | {r[6]} | {r[7]:.0f} | {r[8]} |")
        print(f"\nN = {n}: the other parts allow Δt = {allowed:.2f} Δt*_T (safety × their own limit).\n")


if __name__ == "__main__":
    main()
