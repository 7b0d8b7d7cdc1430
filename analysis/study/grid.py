"""Sweep grids: named sweeps -> one deduplicated table of run points; per-point solver configs (of a study
config resolved by analysis.study.plan.resolve_study: every default filled)."""
import copy
import itertools
import math

import pandas as pd

from solver.config import COMMON
from solver.scenes import SCENES

AXES = ("D", "Wo", "stiffness")
SCENE_KEY = {"D": "D", "Wo": "womersley", "stiffness": "stiffness"}


def fmt(x):
    """Stable float formatting shared by file names and Paramspace (str of a float)."""
    return str(float(x))


REPLICATE = "replicate"
RESOLVED = "resolved"     # the resolved tier: the point's own config, refined (keys passed as extra)


def sweep_table(sweeps, variants=False):
    """Union of the products of every sweep, float columns, one row per unique point, sorted. A sweep with a
    `set` of solver keys is a variant named after the sweep; variants=False keeps the plain (base) sweeps."""
    rows = set()
    for name, spec in sweeps.items():
        variant = name if spec.get("set") else "base"
        if (variant != "base") != variants:
            continue
        for D, Wo, s in itertools.product(spec["D"], spec["Wo"], spec["stiffness"]):
            rows.add(((variant,) if variants else ()) + (float(D), float(Wo), float(s)))
    cols = (["variant"] if variants else []) + list(AXES)
    df = pd.DataFrame(sorted(rows), columns=cols)
    return df.astype({a: float for a in AXES}).reset_index(drop=True)


def variant_table(config):
    """Variant points: the sweeps with `set`, plus a perturbed second realisation (variant `replicate`) of
    every base point with Wo >= statistics.replicate_from_wo."""
    v = sweep_table(config["sweeps"], variants=True)
    base = sweep_table(config["sweeps"])
    rep = base[base.Wo >= config["statistics"]["replicate_from_wo"]].assign(variant=REPLICATE)
    return pd.concat([v, rep[v.columns]], ignore_index=True)


def variant_set(config, variant):
    """Dotted solver keys a variant sets on top of its point's config."""
    if variant in ("base", RESOLVED):
        return {}
    if variant == REPLICATE:
        p = config["statistics"]["perturbation"]
        return {"scene.perturbation.amplitude": p["amplitude"], "scene.perturbation.seed": p["seed"]}
    return dict(config["sweeps"][variant]["set"])


def deep_merge(a, b):
    out = copy.deepcopy(a)
    for k, v in b.items():
        out[k] = deep_merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else copy.deepcopy(v)
    return out


def set_dotted(raw, dotted, value):
    node = raw
    keys = dotted.split(".")
    for k in keys[:-1]:
        node = node.setdefault(k, {})
    node[keys[-1]] = value


def run_config(config, D, Wo, stiffness, extra=None, variant="base"):
    """Raw solver config of one sweep point: base + axes + matching overrides + the variant's keys (+ extra
    dotted keys)."""
    raw = copy.deepcopy(config["base"])
    raw.setdefault("scene", {})
    raw["scene"].update({"type": "racetrack", "D": float(D), "womersley": float(Wo), "stiffness": float(stiffness)})
    point = {"D": float(D), "Wo": float(Wo), "stiffness": float(stiffness)}
    for ov in config["overrides"]:
        if all(float(point[k]) == float(v) for k, v in ov["match"].items()):
            for k, v in ov["set"].items():
                set_dotted(raw, k, v)
    for k, v in {**variant_set(config, variant), **picture_set(config, point, variant), **(extra or {})}.items():
        set_dotted(raw, k, v)
    return raw


def picture_set(config, point, variant="base"):
    """Output keys of the points the pump figures and movies draw (`pictures:`): markers and fields over the
    last beat. Output only: the physics of the run is unchanged."""
    p = config.get("pictures")
    if not p or variant != "base" or point["stiffness"] != 1.0 or point["Wo"] != float(p["Wo"]) \
            or point["D"] not in [float(D) for D in p["D"]]:
        return {}
    return {"output.markers": True, "output.markers_every": p["every"], "output.fields": list(p["fields"]),
            "output.fields_every": p["every"], "output.keep_last": p["keep_last"]}


def default_n(cfg):
    """The default grid size of the study: base grid.n, else the solver's default."""
    return int(cfg["base"].get("grid", {}).get("n", COMMON["grid"]["n"].default))


def beat_period(cfg):
    """One beat of the study's racetrack in its own time unit: 1 / base scene.frequency (the racetrack's
    default when the base does not set it). Run lengths the study counts in beats are times of this many."""
    f = cfg["base"].get("scene", {}).get("frequency", SCENES["racetrack"].SCHEMA["frequency"].default)
    return 1.0 / float(f)


def convergence_case(cfg, case, n_default):
    """One convergence case: its (N, dt factor) levels and the solver keys of its runs (per-case n, dt_factors,
    beats and statistics replace convergence's own); the run length is `beats` beats of scene.frequency."""
    conv = cfg["convergence"]
    beats = float(case["beats"] or conv["beats"])
    levels = sorted({(int(n), fmt(1.0)) for n in case["n"] or conv["n"]}
                    | {(n_default, fmt(f)) for f in case["dt_factors"] or conv["dt_factors"]})
    keys = {"time.t_end": beats * beat_period(cfg), "scene.beats.min": math.ceil(beats),
            "scene.beats.average": 1}
    if case["statistics"]:
        keys["scene.beats.statistics"] = case["statistics"]
    return {"levels": levels, "keys": keys, "beats": beats}
