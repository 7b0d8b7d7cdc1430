"""Sweep grids: named sweeps -> one deduplicated table of run points; per-point solver configs."""
import copy
import itertools

import pandas as pd

AXES = ("D", "Wo", "stiffness")
SCENE_KEY = {"D": "D", "Wo": "womersley", "stiffness": "stiffness"}


def fmt(x):
    """Stable float formatting shared by file names and Paramspace (str of a float)."""
    return str(float(x))


def sweep_table(sweeps):
    """Union of the products of every sweep, float columns, one row per unique point, sorted."""
    rows = set()
    for spec in sweeps.values():
        for D, Wo, s in itertools.product(spec["D"], spec["Wo"], spec["stiffness"]):
            rows.add((float(D), float(Wo), float(s)))
    df = pd.DataFrame(sorted(rows), columns=list(AXES)).astype(float)
    return df.reset_index(drop=True)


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


def run_config(config, D, Wo, stiffness, extra=None):
    """Raw solver config of one sweep point: base + axes + matching overrides (+ extra dotted keys)."""
    raw = copy.deepcopy(config["base"])
    raw.setdefault("scene", {})
    raw["scene"].update({"type": "racetrack", "D": float(D), "womersley": float(Wo), "stiffness": float(stiffness)})
    point = {"D": float(D), "Wo": float(Wo), "stiffness": float(stiffness)}
    for ov in config.get("overrides", []):
        if all(float(point[k]) == float(v) for k, v in ov["match"].items()):
            for k, v in ov["set"].items():
                set_dotted(raw, k, v)
    for k, v in (extra or {}).items():
        set_dotted(raw, k, v)
    return raw


def check_base(config):
    """Resolve every sweep point once with the solver's validator: a bad key fails before any job runs."""
    from solver.config import ConfigError, resolve
    bad = []
    for r in sweep_table(config["sweeps"]).itertuples():
        try:
            resolve(run_config(config, r.D, r.Wo, r.stiffness))
        except ConfigError as e:
            bad.append(f"point D={r.D}, Wo={r.Wo}, stiffness={r.stiffness}: " + "; ".join(e.errors))
    for ov in config.get("overrides", []):
        unknown = set(ov["match"]) - set(AXES)
        if unknown:
            bad.append(f"overrides.match: unknown axes {sorted(unknown)}; allowed {list(AXES)}")
    if bad:
        raise ValueError("invalid config:\n  " + "\n  ".join(bad[:10]))


def estimate_minutes(raw):
    """Rough SLURM runtime request: N² × points × steps scaling from the measured 1.5 ms/step at 128²."""
    n = raw.get("grid", {}).get("n", 128)
    beats = raw.get("time", {}).get("t_end", 14.0)
    per_beat_s = 9.0 * (n / 128) ** 3.2
    return int(max(10, 3 * beats * per_beat_s / 60))
