"""Config schema, defaults and validation. Every error names the key and the allowed range."""
import copy
import json
import math
from collections.abc import Hashable

import yaml


class ConfigError(ValueError):
    """Invalid configuration; `errors` lists one message per offending key."""

    def __init__(self, errors):
        self.errors = list(errors)
        super().__init__("invalid config:\n  " + "\n  ".join(self.errors))


class Spec:
    """A leaf of the schema: type ('number', 'integer', 'bool', 'string', 'list', 'number_or_auto'),
    default, allowed range [lo, hi] (open ends with lo_open/hi_open) or choices, description, units."""

    def __init__(self, type, default, desc="", lo=None, hi=None, lo_open=False, hi_open=False,
                 choices=None, units="1"):
        self.type, self.default, self.desc = type, default, desc
        self.lo, self.hi, self.lo_open, self.hi_open = lo, hi, lo_open, hi_open
        self.choices, self.units = choices, units

    def range_text(self):
        """The allowed values as text (error messages, `python -m solver keys`, config/README.md)."""
        if self.type == "bool":
            return "true or false"
        if self.type == "list":
            items = self._item_text()
            return "a list" + (", each item " + items if items else "")
        return self._item_text() or "any string"

    def _item_text(self):
        """Allowed scalar values (of the value itself, or of each list item); '' when anything goes."""
        if self.choices is not None:
            return "one of " + ", ".join(map(str, self.choices))
        if self.type in ("string", "list") and self.lo is None and self.hi is None:
            return ""
        lo = "-inf" if self.lo is None else repr(self.lo)
        hi = "inf" if self.hi is None else repr(self.hi)
        text = ("(" if self.lo_open else "[") + lo + ", " + hi + (")" if self.hi_open else "]")
        if self.type == "number_or_auto":
            return "'auto' or a number in " + text
        return ("a number in " + text) if self.type == "list" else text

    def check(self, key, value):
        t = self.type
        if t == "number_or_auto" and value == "auto":
            return value
        if t in ("number", "number_or_auto"):
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                return _err(key, f"must be a number in {self.range_text()} (got {value!r}; "
                                 "write floats as 1.0e-5, YAML reads 1e-5 as a string)")
            value = float(value)
            if not math.isfinite(value):
                return _err(key, f"must be finite (got {value!r})")
        elif t == "integer":
            if isinstance(value, bool) or not isinstance(value, int):
                if isinstance(value, float) and value.is_integer():
                    value = int(value)
                else:
                    return _err(key, f"must be an integer in {self.range_text()} (got {value!r})")
        elif t == "bool":
            if not isinstance(value, bool):
                return _err(key, f"must be true or false (got {value!r})")
            return value
        elif t == "string":
            if not isinstance(value, str):
                allowed = "a string" if self.choices is None else self.range_text()
                return _err(key, f"must be {allowed} (got {value!r})")
        elif t == "list":
            return self._check_list(key, value)
        if self.choices is not None:
            if value not in self.choices:
                return _err(key, f"must be {self.range_text()} (got {value!r})")
            return value
        if not self._in_range(value):
            return _err(key, f"must be in {self.range_text()} (got {value!r})")
        return value

    def _in_range(self, v):
        return not ((self.lo is not None and (v < self.lo or (self.lo_open and v == self.lo))) or
                    (self.hi is not None and (v > self.hi or (self.hi_open and v == self.hi))))

    def _check_list(self, key, value):
        if not isinstance(value, (list, tuple)):
            return _err(key, f"must be {self.range_text()} (got {value!r})")
        bad = [v for v in value if not self._item_ok(v)]
        if bad:
            return _err(key, f"must be {self.range_text()} (got {list(value)!r}; bad items {bad!r})")
        return list(value)

    def _item_ok(self, v):
        if self.choices is not None:
            return v in self.choices
        if self.lo is None and self.hi is None:
            return True
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            return False
        return self._in_range(v)


class _Bad:
    def __init__(self, msg):
        self.msg = msg


def _err(key, msg):
    return _Bad(f"{key}: {msg}")


COMMON = {
    "grid": {
        "n": Spec("integer", 128, "grid points per side (N×N periodic grid)", lo=8, hi=4096),
        "length": Spec("number", 1.0, "side of the periodic square box", lo=0, lo_open=True, units="L"),
        "layout": Spec("string", "staggered", "velocity layout: staggered MAC grid or collocated (Peskin 2002)",
                       choices=["staggered", "collocated"]),
        "threads": Spec("integer", 1, "threads of one run: FFTW plans and the numba grid loops (the workflow "
                        "passes the rule's threads; results agree with 1 thread to round-off)", lo=1, hi=64),
    },
    "fluid": {
        "rho": Spec("number", 1.0, "fluid density", lo=0, lo_open=True, units="M L-2"),
        "mu": Spec("number", 0.01, "dynamic viscosity (the racetrack derives it from womersley)",
                   lo=0, lo_open=True, units="M T-1"),
        "kernel": Spec("string", "cosine", "regularised delta kernel", choices=["cosine", "peskin4"]),
    },
    "time": {
        "dt": Spec("number_or_auto", "auto", "time step; 'auto' = safety × min(explicit limits)",
                   lo=0, lo_open=True, units="T"),
        "t_end": Spec("number", 1.0, "end time (racetrack: maximum number of beats)", lo=0, lo_open=True,
                      units="T"),
        "scheme": Spec("string", "ab3", "fluid time scheme: Peskin's midpoint scheme (8 real FFTs per step), or it with "
                       "the midpoint advection extrapolated by Adams-Bashforth 3 or 2 (ab3, ab2: 4 FFTs; ab2 grows "
                       "on the imaginary axis and is unstable at Wo >= 100 on the default racetrack)",
                       choices=["ab3", "ab2", "midpoint"]),
        "dt_scale": Spec("number", 1.0, "multiplier of the chosen dt (time-refinement studies)", lo=0, hi=1,
                         lo_open=True),
        "cfl": Spec("number", 0.5, "advective CFL number max(u)·Δt/h allowed by dt: auto", lo=0, hi=1,
                    lo_open=True),
        "safety": Spec("number", 0.7, "safety factor on the structural limits", lo=0, hi=1, lo_open=True),
        "u_scale": Spec("number_or_auto", "auto", "velocity scale for the CFL part of dt: auto", lo=0,
                        lo_open=True, units="L T-1"),
        "checkpoint_every": Spec("number", 0.0, "wall seconds between checkpoints (0 = off)", lo=0,
                                 units="s"),
        "log_every": Spec("number", 5.0, "wall seconds between progress lines", lo=0, lo_open=True,
                          units="s"),
    },
    "output": {
        "every": Spec("integer", 10, "steps between scalar diagnostics", lo=1),
        "fields": Spec("list", [], "grid fields to store (NetCDF variables velocity_x, velocity_y, pressure, "
                          "vorticity on dimension field_time)", choices=["u", "v", "p", "omega"]),
        "fields_every": Spec("integer", 1000, "steps between stored fields", lo=1),
        "markers": Spec("bool", False, "store Lagrangian positions"),
        "markers_every": Spec("integer", 1000, "steps between stored marker positions", lo=1),
    },
}


def defaults(tree):
    return {k: defaults(v) if isinstance(v, dict) else copy.deepcopy(v.default) for k, v in tree.items()}


def validate_tree(tree, data, prefix, errors):
    """Validate `data` against schema `tree`; fill defaults; collect errors."""
    out = {}
    if not isinstance(data, dict):
        errors.append(f"{prefix.rstrip('.')}: must be a mapping (got {data!r})")
        return defaults(tree)
    for key in data:
        if key not in tree:
            errors.append(f"{prefix}{key}: unknown key; allowed keys: {', '.join(sorted(tree))}")
    for key, spec in tree.items():
        if isinstance(spec, dict):
            out[key] = validate_tree(spec, data.get(key, {}), f"{prefix}{key}.", errors)
        elif key in data:
            v = spec.check(prefix + key, data[key])
            if isinstance(v, _Bad):
                errors.append(v.msg)
                out[key] = copy.deepcopy(spec.default)
            else:
                out[key] = v
        else:
            out[key] = copy.deepcopy(spec.default)
    return out


def resolve(raw):
    """Validated, default-filled config dict, or ConfigError naming every bad key."""
    from .scenes import SCENES
    errors = []
    if not isinstance(raw, dict):
        raise ConfigError([f"config: must be a mapping (got {type(raw).__name__})"])
    scene = raw.get("scene")
    if not isinstance(scene, dict) or "type" not in scene:
        raise ConfigError(["scene.type: required; one of " + ", ".join(sorted(SCENES))])
    stype = scene["type"]
    if stype not in SCENES:
        raise ConfigError([f"scene.type: must be one of {', '.join(sorted(SCENES))} (got {stype!r})"])
    module = SCENES[stype]
    tree = dict(COMMON)
    tree["scene"] = dict(module.SCHEMA, type=Spec("string", stype, "scene", choices=sorted(SCENES)))
    cfg = validate_tree(tree, raw, "", errors)
    if not errors and hasattr(module, "check"):
        errors.extend(module.check(cfg))
    if errors:
        raise ConfigError(errors)
    return cfg


def set_key(raw, dotted, value):
    """Apply one --set key.sub=value override (value parsed as YAML)."""
    keys = dotted.split(".")
    node = raw
    for k in keys[:-1]:
        node = node.setdefault(k, {})
        if not isinstance(node, dict):
            raise ConfigError([f"{dotted}: {k} is not a section"])
    if isinstance(value, str):
        try:
            value = yaml.safe_load(value)
        except yaml.YAMLError as e:
            raise ConfigError([f"--set {dotted}={value}: not a YAML value ({_problem(e)})"]) from None
    node[keys[-1]] = value
    return raw


class UniqueKeyLoader(yaml.SafeLoader):
    """SafeLoader that refuses a key repeated in one mapping (safe_load keeps the last one silently)."""

    def construct_mapping(self, node, deep=False):
        seen = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue                      # `<<: *anchor` keys may be overridden, that is their point
            key = self.construct_object(key_node, deep=True)
            if not isinstance(key, Hashable):
                continue                      # SafeLoader refuses it below, with its own mark
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {key!r} (first at line {seen[key].line + 1}, column "
                                f"{seen[key].column + 1})", key_node.start_mark)
            seen[key] = key_node.start_mark
        return super().construct_mapping(node, deep=deep)


def _problem(e):
    """Text of a YAML error: problem and, if any, the construct it was found in."""
    text = getattr(e, "problem", None) or str(e)
    mark = getattr(e, "context_mark", None)
    if getattr(e, "context", None) and mark is not None:
        text += f" ({e.context} at line {mark.line + 1}, column {mark.column + 1})"
    return text


def read_yaml(path):
    """Parse a YAML config file; ConfigError naming file, line and column (1-based) on bad syntax or a
    duplicate key."""
    try:
        with open(path) as fh:
            return yaml.load(fh, Loader=UniqueKeyLoader)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None) or getattr(e, "context_mark", None)
        where = f", line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise ConfigError([f"{path}{where}: invalid YAML: {_problem(e)}"]) from None


def load(path, overrides=()):
    """Read config file `path`, apply `--set` overrides, validate (ConfigError naming every bad key)."""
    raw = read_yaml(path)
    raw = {} if raw is None else raw
    if not isinstance(raw, dict):
        raise ConfigError([f"{path}: must be a mapping of config sections (got a {type(raw).__name__})"])
    for item in overrides:
        if "=" not in item:
            raise ConfigError([f"--set {item!r}: expected key.sub=value"])
        k, v = item.split("=", 1)
        set_key(raw, k.strip(), v)
    return resolve(raw)


def to_json(cfg):
    return json.dumps(cfg, sort_keys=True)
