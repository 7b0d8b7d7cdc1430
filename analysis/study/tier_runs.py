"""The resolved tier's runs: which points, on which grid ladder, with which solver config, in which file.

A tier point is (variant, D, Wo, stiffness): the base points resolved.D × resolved.Wo at resolved.stiffness,
plus the stiffness points the d-claims read (`resolved.stiffness_points`: D, stiffness and sweep variant at
Wo = resolved.stiffness_Wo). Every point runs at every grid size of resolved.n; the `fine` points one rung
further (`next_rung`). Every run uses the study's own beat rule (the point's config: base + overrides + its
variant's keys): it runs to the periodic state and averages the same beats as the default tier, so the tier
and the default study measure one quantity. The rung at the study's default N in the study's own box *is* the
default study's run (`path`: one simulation, one file); the finer rungs stop at resolved.finer_t_end at the
latest (a run that reaches it unperiodic is marked by its periodic_tolerance_met = 0).

The same point, N and config from a perturbed initial wall is the point's second realisation (`replicates`:
the `fine` points at their finest level). The square-box check (`square_points`) runs study points at the
default N in the square box, against the default study's file in the fitted box."""
from analysis.study.grid import (
    REPLICATE,
    RESOLVED,
    default_n,
    fmt,
    run_config,
    sweep_table,
    variant_set,
)
from analysis.tier.offsets import offsets
from solver.grid import fft_friendly, y_cells

BASE = "base"


def next_rung(ns, height="auto", length=1.0):
    """The next grid size of a ladder at the ratio of its last two sizes (one size: doubled), raised to the first
    size whose x cells and, in a box of `height`, y rows are whole and FFT-friendly (primes 2, 3, 5, 7)."""
    ns = [int(x) for x in ns]
    n = ns[-1] * ns[-1] // ns[-2] if len(ns) > 1 else 2 * ns[-1]
    while True:
        ny, whole = (n, True) if height == "auto" else y_cells(n, length, height)
        if fft_friendly(n) and whole and fft_friendly(ny):
            return n
        n += 1


def points(res):
    """The tier's points, sorted: (variant, D, Wo, stiffness) tuples."""
    pts = {(BASE, float(D), float(Wo), float(res["stiffness"])) for D in res["D"] for Wo in res["Wo"]}
    pts |= {(str(p["variant"]), float(p["D"]), float(res["stiffness_Wo"]), float(p["stiffness"]))
            for p in res["stiffness_points"]}
    return sorted(pts)


def levels(res):
    """{point: [n, ...]}: every point on resolved.n, the `fine` base points one rung further."""
    n = [int(x) for x in res["n"]]
    fine = {(float(p["D"]), float(p["Wo"])) for p in res["fine"]}
    return {p: n + ([next_rung(n, res["height"])] if _is_fine(res, p, fine) else []) for p in points(res)}


def offset_counts(res, ns):
    """The number of sub-grid offsets at each grid size of a point's ladder `ns` (resolved.offsets: one per size
    of resolved.n, the last repeated for the rest and the fine rung)."""
    k = [int(x) for x in res["offsets"]] or [1]
    return [k[min(i, len(k) - 1)] for i in range(len(ns))]


def runs(res):
    """[(point, n, i), ...]: every tier run, i the index of its sub-grid offset in analysis.tier.offsets.OFFSETS
    (0: unshifted)."""
    return [(p, n, i) for p, ns in levels(res).items() for n, k in zip(ns, offset_counts(res, ns)) for i in range(k)]


def _is_fine(res, point, fine):
    return point[0] == BASE and point[3] == float(res["stiffness"]) and (point[1], point[2]) in fine


def replicates(res, which="replicate"):
    """{point: n} of the second realisations: the resolved.replicate points at their finest level
    (which="fine": every `fine` point, what the report prices)."""
    chosen = {(float(p["D"]), float(p["Wo"])) for p in res[which]}
    return {p: ns[-1] for p, ns in levels(res).items() if _is_fine(res, p, chosen)}


def _box(cfg):
    return cfg["base"].get("grid", {}).get("height", "auto")


def is_default_run(cfg, n):
    """The rung at the study's default N in the study's own box is the default study's run itself."""
    return int(n) == default_n(cfg) and cfg["resolved"]["height"] == _box(cfg)


def keys(cfg, n):
    """Solver keys a tier run at grid size n sets on top of its point's study config: the grid and box, and,
    except on the default study's own rung, the run-time cap resolved.finer_t_end."""
    res = cfg["resolved"]
    out = {"grid.n": int(n), "grid.height": res["height"]}
    if not is_default_run(cfg, n):
        out["time.t_end"] = float(res["finer_t_end"])
    return out


def config(cfg, point, n, replicate=False, offset=0):
    """Raw solver config of the tier run of `point` at grid size n (its second realisation: replicate; its
    sub-grid position: offset, an index into analysis.tier.offsets.OFFSETS)."""
    variant, D, Wo, s = point
    extra = keys(cfg, n)
    if offset:
        extra["grid.offset"] = list(offsets(int(offset) + 1)[-1])
    if replicate:
        extra.update(variant_set(cfg, REPLICATE))
    return run_config(cfg, D, Wo, s, extra, variant=RESOLVED if variant == BASE else variant)


def _name(point):
    variant, D, Wo, s = point
    return f"{variant}/D~{fmt(D)}_Wo~{fmt(Wo)}_stiffness~{fmt(s)}"


def path(cfg, point, n, offset=0):
    """The file of the tier run of `point` at n: the default study's own file at its default N and box; a
    shifted run (offset index >= 1) has its own."""
    variant, D, Wo, s = point
    if offset:
        return f"results/resolved/runs/{_name(point)}_n~{int(n)}_offset~{int(offset)}.nc"
    if is_default_run(cfg, n):
        sub = "" if variant == BASE else f"{variant}/"
        return f"results/runs/{sub}D~{fmt(D)}_Wo~{fmt(Wo)}_stiffness~{fmt(s)}.nc"
    return f"results/resolved/runs/{_name(point)}_n~{int(n)}.nc"


def replicate_path(point, n):
    return f"results/resolved/replicate/{_name(point)}_n~{int(n)}.nc"


def square_points(cfg):
    """(D, Wo) of the square-box check: study points run at the default N in the square box."""
    return [(float(p["D"]), float(p["Wo"])) for p in cfg["resolved"]["square_check"]]


def square_config(cfg, D, Wo):
    """The study's own run of (D, Wo, stiffness 1) at the default N in the square box: its beat rule, its
    overrides (batch means at Wo >= 10), only grid.height changed."""
    return run_config(cfg, D, Wo, 1.0, {"grid.height": "auto"}, variant=RESOLVED)


def square_path(cfg, D, Wo):
    return f"results/resolved/square/D~{fmt(D)}_Wo~{fmt(Wo)}_n~{default_n(cfg)}.nc"


def point_errors(cfg):
    """Tier points the study cannot build: a `fine` point outside the base points, a stiffness point whose
    variant is neither base nor a sweep with `set`, a square-check point that is not a base sweep point."""
    res = cfg["resolved"]
    grid = {(float(D), float(Wo)) for D in res["D"] for Wo in res["Wo"]}
    out = [f"resolved.fine[{i}]: D={p['D']:g}, Wo={p['Wo']:g} is not a point of the tier; allowed: D in "
           f"{list(res['D'])} (resolved.D) × Wo in {list(res['Wo'])} (resolved.Wo)"
           for i, p in enumerate(res["fine"]) if (float(p["D"]), float(p["Wo"])) not in grid]
    fine = {(float(p["D"]), float(p["Wo"])) for p in res["fine"]}
    out += [f"resolved.replicate[{i}]: D={p['D']:g}, Wo={p['Wo']:g} is not a `fine` point (resolved.fine: "
            f"{[(q['D'], q['Wo']) for q in res['fine']]})"
            for i, p in enumerate(res["replicate"]) if (float(p["D"]), float(p["Wo"])) not in fine]
    variants = [BASE] + [k for k, v in cfg["sweeps"].items() if v.get("set")]
    out += [f"resolved.stiffness_points[{i}].variant: {p['variant']!r} is not a sweep variant; allowed: {variants}"
            for i, p in enumerate(res["stiffness_points"]) if p["variant"] not in variants]
    study = {(float(r.D), float(r.Wo)) for r in sweep_table(cfg["sweeps"]).itertuples() if r.stiffness == 1.0}
    out += [f"resolved.square_check[{i}]: D={p['D']:g}, Wo={p['Wo']:g} is not a base point of the study's "
            f"sweeps at stiffness 1 (its fitted-box run is the default study's file)"
            for i, p in enumerate(res["square_check"]) if (float(p["D"]), float(p["Wo"])) not in study]
    return out
