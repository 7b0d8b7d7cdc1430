"""The study config (config/*.yaml): its schema in the solver's own schema system (solver.schema.Spec), so
that one system validates the study and every run, fills every default and writes config/README.md.

`resolve_study(raw)` returns the config with every default filled, or raises ConfigError naming each bad key;
then every sweep point's solver config is resolved once (a bad solver key fails before any job runs)."""
from analysis.study import tier_runs
from analysis.study.grid import AXES, run_config, sweep_table, variant_table
from analysis.tier.estimate import TIER_MAX_WO
from solver.config import resolve
from solver.schema import ConfigError, Spec, validate_tree

POSITIVE = {"lo": 0, "lo_open": True}
D_MAP = [0.1, 0.178, 0.316, 0.562, 1.0, 1.78, 3.16, 5.62, 10.0, 17.8, 31.6, 56.2, 100.0, 178.0, 316.0, 562.0, 1000.0]

SWEEP = {
    "D": Spec("list", None, "FHN diffusivities", **POSITIVE),
    "Wo": Spec("list", None, "Womersley numbers", **POSITIVE),
    "stiffness": Spec("list", None, "multipliers of the reference stretching and bending stiffness", **POSITIVE),
    "set": Spec("mapping", {}, "dotted solver keys set on every point of this sweep: makes it a variant named after "
                "the sweep (runs in results/runs/<name>/)"),
}
CASE = {
    "D": Spec("number", None, "FHN diffusivity of the case", **POSITIVE),
    "Wo": Spec("number", None, "Womersley number of the case", **POSITIVE),
    "n": Spec("list", None, "grid sizes of this case (default: convergence.n)", lo=16),
    "dt_factors": Spec("list", None, "fractions of the auto step (default: convergence.dt_factors)", lo=0,
                       lo_open=True, hi=1),
    "beats": Spec("number", None, "beats of this case's runs (default: convergence.beats)", **POSITIVE),
    "statistics": Spec("string", None, "scene.beats.statistics of this case's runs", choices=["auto", "batch"]),
}
STUDY = {
    "base": Spec("mapping", {}, "solver configuration shared by every racetrack run (the solver keys below; "
                 "each sweep point adds scene.D, scene.womersley, scene.stiffness)"),
    "sweeps": Spec("named", {}, "named sweeps; each is the product of its D, Wo and stiffness lists", fields=SWEEP,
                   required=("D", "Wo", "stiffness")),
    "overrides": Spec("records", [], "per-point overrides: `match` (axis -> value) selects points, `set` maps "
                      "dotted solver keys to values", fields={
                          "match": Spec("mapping", {}, "axis -> value, e.g. {Wo: 10.0}"),
                          "set": Spec("mapping", {}, "dotted key -> value, e.g. {time.t_end: 30.0}")},
                      required=("match", "set")),
    "statistics": {
        "replicate_from_wo": Spec("number", 10.0, "base points with Wo >= this get a second realisation "
                                  "(variant replicate)", **POSITIVE),
        "perturbation": {
            "amplitude": Spec("number", 0.1, "amplitude of the replicate's smooth seeded bend of each flexible "
                              "wall, grid cells", lo=0, lo_open=True, hi=0.5),
            "seed": Spec("integer", 1, "random seed of the replicate's perturbation", lo=0)}},
    "stimulus": {"D": Spec("list", [0.1, 1.0, 10.0, 100.0, 1000.0], "diffusivities of the stimulus-threshold "
                           "table (rule stimulus_table, FHN cable alone)", **POSITIVE)},
    "fhn_waves": {"D": Spec("list", [0.1, 1.0, 10.0, 100.0], "diffusivities of the FHN travelling-wave figure",
                            **POSITIVE),
                  "beats": Spec("number", 1.0, "simulated beats of those cable runs", **POSITIVE)},
    "figures": {
        "ustar_time_D": Spec("list", [0.1, 100.0], "one U*(t) figure per D"),
        "ustar_time_Wo": Spec("list", [0.1, 1.0, 10.0], "Wo lines in those figures"),
        "ustar_diff_Wo": Spec("list", [0.1, 10.0], "one U*(t) figure per Wo"),
        "ustar_diff_D": Spec("list", [0.1, 1.0, 10.0, 100.0], "D lines in those figures"),
        "stiffness_Wo": Spec("number", 1.0, "Wo of the stiffness figure"),
        "beats_shown": Spec("integer", 1, "beats shown in the zoomed inset of the U*(t) figures", lo=1),
        "inset_beat": Spec("integer", 0, "first beat (from 1) of that inset; 0: the last complete beats of the "
                           "shortest run in the figure", lo=0)},
    "convergence": {
        "cases": Spec("records", [{"D": 100.0, "Wo": 1.0}, {"D": 0.1, "Wo": 1.0}], "reference cases (default "
                      "stiffness) of `snakemake convergence`; per-case keys replace the global ones",
                      fields=CASE, required=("D", "Wo")),
        "n": Spec("list", [64, 128, 256], "grid sizes of the N path", lo=16),
        "dt_factors": Spec("list", [1.0, 0.5, 0.25], "fractions of the auto step at the default N (dt path)", lo=0,
                           lo_open=True, hi=1),
        "beats": Spec("number", 3.0, "fixed number of beats of every refinement run", **POSITIVE),
        "fhn_dx": Spec("list", [4.0, 2.0, 1.0, 0.5, 0.25], "FHN cable spacings (FHN length units)", **POSITIVE),
        "fhn_dt": Spec("list", [0.1, 0.05, 0.025, 0.0125], "FHN time steps (FHN time units)", **POSITIVE),
        "threads": Spec("integer", 2, "threads of one convergence run with N >= threads_from_n (Snakemake caps it "
                        "at --cores)", lo=1),
        "threads_from_n": Spec("integer", 256, "smallest N whose convergence runs use several threads", lo=16),
        "fine_n": Spec("list", [512], "extra grid sizes of the opt-in target convergence_fine", lo=16),
        "fine_max_wo": Spec("number", 1.0, "largest Wo of the cases refined by convergence_fine", **POSITIVE)},
    "stability": {
        "stiffness": Spec("list", [1.0, 10.0, 100.0, 1000.0], "stiffness multipliers", **POSITIVE),
        "Wo": Spec("list", [0.1, 30.0, 100.0], "Womersley numbers", **POSITIVE),
        "D": Spec("list", [0.1, 100.0, 1000.0], "FHN diffusivities", **POSITIVE),
        "beats": Spec("number", 0.25, "simulated beats per case", **POSITIVE),
        "bisection_steps": Spec("integer", 5, "bisection iterations for the largest stable dt", lo=1),
        "bisection_D": Spec("number", 100.0, "D of the bisection probes", **POSITIVE),
        "spacing": Spec("list", [0.5], "Lagrangian spacings (fractions of h) of extra bisections at stiffness 1",
                        lo=0.1, hi=1.0),
        "membrane": {"n": Spec("list", [64, 128], "grid sizes of the rubber-band bisections", lo=16),
                     "layout": Spec("list", ["staggered", "collocated"], "grid layouts of the rubber-band "
                                    "bisections", choices=["staggered", "collocated"])}},
    "regime_map": {
        "D": Spec("list", D_MAP, "FHN diffusivities of the bifurcation map (log grid)", **POSITIVE),
        "Wo": Spec("list", [0.3, 1.0, 3.0], "Womersley numbers of the map", **POSITIVE),
        "stiffness": Spec("number", 1.0, "stiffness multiplier of the map", **POSITIVE),
        "electro_D": Spec("list", [], "extra D values of the cable-alone electrophysiology table", **POSITIVE)},
    "pictures": {
        "D": Spec("list", [100.0, 0.1], "the runs (at Wo = pictures.Wo, stiffness 1) that store markers and fields "
                  "over their last beat for the pump figures and movies", **POSITIVE),
        "Wo": Spec("number", 1.0, "Womersley number of those runs", **POSITIVE),
        "every": Spec("integer", 128, "steps between stored frames (about 40 per beat at N = 128)", lo=1),
        "fields": Spec("list", ["u", "v", "omega"], "grid fields stored with the markers",
                       choices=["u", "v", "p", "omega"]),
        "keep_last": Spec("number", 1.0, "time window kept (1.0: the last beat at f = 1)", **POSITIVE),
        "movie_format": Spec("string", "gif", "format of `snakemake movies` (mp4 needs the extra `movie`)",
                             choices=["gif", "mp4"])},
    "resolved": {
        "D": Spec("list", [0.1, 1.0, 10.0, 100.0], "FHN diffusivities of the resolved tier (`snakemake resolved`)",
                  **POSITIVE),
        "Wo": Spec("list", [0.1, 0.3, 0.8, 1.0, 3.0], f"Womersley numbers of the tier (at most {TIER_MAX_WO:g}: the "
                   "periodic flows, the only regime the tier's verdicts read; Wo >= 10 is chaotic and is not refined "
                   "here)", lo=0, lo_open=True, hi=TIER_MAX_WO),
        "stiffness": Spec("number", 1.0, "stiffness multiplier of the tier", **POSITIVE),
        "n": Spec("list", [128, 192, 288], "grid sizes of every point: at least two, increasing (any ratios) "
                  "(cells across the tube d/h = 0.1 n at the default geometry); each must give a whole, FFT-friendly "
                  "row count in the tier's box (n × height)", lo=16),
        "fine": Spec("records", [{"D": 0.1, "Wo": 1.0}, {"D": 100.0, "Wo": 1.0}, {"D": 0.1, "Wo": 3.0},
                                 {"D": 100.0, "Wo": 3.0}],
                     "points of the tier (of resolved.D × resolved.Wo) refined one level further (the next N of the "
                     "ladder): the ones the claims hinge on",
                     fields={"D": Spec("number", None, "FHN diffusivity", **POSITIVE),
                             "Wo": Spec("number", None, "Womersley number", **POSITIVE)}, required=("D", "Wo")),
        "stiffness_points": Spec(
            "records", [],
            "stiffness points of the tier at Wo = resolved.stiffness_Wo (the d-claims: the gain from stiffening and "
            "its non-linearity read stiffness 1, 2 and 4 of each D), each in a sweep variant (base, or a sweep "
            "with `set`, e.g. fixed_occlusion; config/config.yaml lists D = 0.1, 1 at s = 2, 4 in both)",
            fields={"D": Spec("number", None, "FHN diffusivity", **POSITIVE),
                    "stiffness": Spec("number", None, "stiffness multiplier", **POSITIVE),
                    "variant": Spec("string", "base", "base or the name of a sweep with `set`")},
            required=("D", "stiffness")),
        "stiffness_Wo": Spec("number", 1.0, "Womersley number of the stiffness points", lo=0, lo_open=True,
                             hi=TIER_MAX_WO),
        "height": Spec("number_or_auto", "auto", "grid.height of the tier's runs (box side in y; auto: square). Not "
                       "given: base grid.height (the study's own box), so the rung at the default N is the default "
                       "study's own run; another box makes that rung a separate run", **POSITIVE),
        "finer_t_end": Spec("number", 8.0, "time.t_end of every tier run except the default study's own rung "
                            "(which keeps base time.t_end): each runs to the study's periodic-state rule "
                            "(scene.beats) and stops there, or here at the latest, marked not periodic; at least "
                            "scene.beats.min beats", lo=0, lo_open=True, units="T"),
        "offsets": Spec("list", [1], "sub-grid positions of the walls per grid size (grid.offset from the fixed "
                        "quasi-random set analysis/tier/offsets.OFFSETS, the first the unshifted run): one count per "
                        "size of resolved.n, a shorter list repeating its last count, the fine rung taking the last; "
                        "a level's value is the mean over its offsets and their spread enters its error", lo=1,
                        hi=16),
        "replicate": Spec("records", [{"D": 100.0, "Wo": 1.0}, {"D": 100.0, "Wo": 3.0}],
                          "`fine` points that get a second realisation (perturbed initial wall, "
                          "statistics.perturbation) at their finest level: their spread is added to the point's "
                          "error, and two realisations that disagree beyond their statistical errors mark the point "
                          "not reproducible (its claims stay open). Default: the D = 100 points, whose lead decides "
                          "claims a, b and c; config/config.yaml runs none, to keep `snakemake resolved` within its "
                          "2.5 h on 2 cores (that pair at N = 432 measured 1.02 core-h); the report prices the fine "
                          "points without one",
                          fields={"D": Spec("number", None, "FHN diffusivity", **POSITIVE),
                                  "Wo": Spec("number", None, "Womersley number", **POSITIVE)}, required=("D", "Wo")),
        "threads": Spec("integer", 1, "threads of one tier run (1: two runs side by side use 2 cores better)",
                        lo=1),
        "square_check": Spec("records", [],
                             "study points (base sweeps, stiffness 1) also run at the default N in the square box "
                             "(grid.height auto), with their own beat rule (batch means at Wo >= 10): the fitted box "
                             "is checked against them at equal N, the tolerance the two runs' statistical errors "
                             "(config/config.yaml: a Wo = 1, a Wo = 3 and a Wo = 10 point)",
                             fields={"D": Spec("number", None, "FHN diffusivity", **POSITIVE),
                                     "Wo": Spec("number", None, "Womersley number", **POSITIVE)},
                             required=("D", "Wo"))},
    "report": {"verification": Spec("bool", True, "include the convergence and stability sections (runs those "
                                    "targets)")},
}
REQUIRED = ("base", "sweeps")


def resolve_study(raw):
    """The study config with every default filled; ConfigError naming every bad key (the study's keys, then
    every sweep point's solver config)."""
    errors = [f"{k}: required" for k in REQUIRED if k not in (raw or {})]
    cfg = validate_tree(STUDY, raw or {}, "", errors)
    if "height" not in ((raw or {}).get("resolved") or {}):      # the tier's box follows the study's own
        cfg["resolved"]["height"] = cfg["base"].get("grid", {}).get("height", "auto")
    for i, ov in enumerate(cfg["overrides"]):
        unknown = set(ov["match"]) - set(AXES)
        if unknown:
            errors.append(f"overrides[{i}].match: unknown axes {sorted(unknown)}; allowed {list(AXES)}")
    errors += integer_list_errors(cfg) + ladder_errors(cfg["resolved"])
    if not errors:
        errors += tier_runs.point_errors(cfg)
    if not errors:
        errors += point_errors(cfg) + resolved_errors(cfg)
    if errors:
        raise ConfigError(errors)
    return cfg


def _whole(x):
    return not isinstance(x, bool) and isinstance(x, (int, float)) and float(x).is_integer()


def integer_list_errors(cfg):
    """Grid-size lists hold whole numbers (int() would silently truncate 128.5 to 128)."""
    lists = {"resolved.n": cfg["resolved"]["n"], "resolved.offsets": cfg["resolved"]["offsets"],
             "convergence.n": cfg["convergence"]["n"],
             "convergence.fine_n": cfg["convergence"]["fine_n"], "stability.membrane.n": cfg["stability"]["membrane"]["n"]}
    lists.update({f"convergence.cases[{i}].n": c["n"] for i, c in enumerate(cfg["convergence"]["cases"]) if c["n"]})
    return [f"{key}: must be a list of whole numbers (grid sizes) (got {list(v)!r}; bad items "
            f"{[x for x in v if not _whole(x)]!r})" for key, v in lists.items() if not all(_whole(x) for x in v)]


def ladder_errors(res):
    """The tier's grid sizes: at least two, strictly increasing (any ratios: the least-squares estimate takes
    any ladder, analysis/verification/uncertainty.py)."""
    if not all(_whole(x) for x in res["n"]):
        return []                                    # named by integer_list_errors
    n = [int(x) for x in res["n"]]
    if len(n) < 2:
        return [f"resolved.n: needs at least two grid sizes for a per-point estimate (got {n})"]
    if any(b <= a for a, b in zip(n, n[1:])):
        return [f"resolved.n: must be strictly increasing (got {n})"]
    return []


def resolved_errors(cfg, limit=10):
    """Resolve every run of the tier once (a box that cuts the structure, a row count that is not whole or not
    FFT-friendly, a run-time cap below the beat rule's minimum: each fails here, named)."""
    bad = []
    res = cfg["resolved"]
    for point, ns in tier_runs.levels(res).items():
        for n in ns:
            try:
                c = resolve(tier_runs.config(cfg, point, n))
            except ConfigError as e:
                bad.append(f"resolved (n {n}, height {res['height']}): point {point[0]} D={point[1]:g}, "
                           f"Wo={point[2]:g}, stiffness={point[3]:g}: " + "; ".join(e.errors))
                continue
            f = c["scene"]["frequency"]
            own = resolve(run_config(cfg, point[1], point[2], point[3]))["time"]["t_end"]   # the default rung's
            least = min(c["scene"]["beats"]["min"] / f, own)
            if not tier_runs.is_default_run(cfg, n) and c["time"]["t_end"] < least - 1e-9:
                bad.append(f"resolved.finer_t_end: {res['finer_t_end']:g} cuts the beat rule short: it must be at "
                           f"least {least:g} (scene.beats.min = {c['scene']['beats']['min']} beats, or the point's own "
                           f"time.t_end if shorter; point D={point[1]:g}, Wo={point[2]:g})")
    return list(dict.fromkeys(bad))[:limit]


def point_errors(cfg, limit=10):
    """Resolve every sweep point (base and variants) once with the solver's validator."""
    bad = []
    points = [r for r in sweep_table(cfg["sweeps"]).assign(variant="base").itertuples()]
    points += list(variant_table(cfg).itertuples())
    for r in points:
        try:
            resolve(run_config(cfg, r.D, r.Wo, r.stiffness, variant=r.variant))
        except ConfigError as e:
            bad.append(f"point D={r.D}, Wo={r.Wo}, stiffness={r.stiffness} ({r.variant}): " + "; ".join(e.errors))
    return bad[:limit]
