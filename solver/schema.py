"""Schema leaves and validation: `Spec` (type, default, range, description, units), `ConfigError` naming
every bad key, and the tree walk that fills defaults. A leaf module: scenes and config both import it."""
import copy
import math


class ConfigError(ValueError):
    """Invalid configuration; `errors` lists one message per offending key."""

    def __init__(self, errors):
        self.errors = list(errors)
        super().__init__("invalid config:\n  " + "\n  ".join(self.errors))


class Spec:
    """A leaf of the schema: type ('number', 'integer', 'bool', 'string', 'list', 'number_or_auto', 'mapping'
    (any mapping), 'records' (a list of mappings, each validated against `fields`), 'named' (a mapping of
    names to mappings validated against `fields`)), default, allowed range [lo, hi] (open ends with
    lo_open/hi_open) or choices, description, units; `required`: the fields a record must give (a field whose
    default is None is optional and means "not set")."""

    def __init__(self, type, default, desc="", lo=None, hi=None, lo_open=False, hi_open=False,
                 choices=None, units="1", fields=None, required=()):
        self.type, self.default, self.desc = type, default, desc
        self.lo, self.hi, self.lo_open, self.hi_open = lo, hi, lo_open, hi_open
        self.choices, self.units = choices, units
        self.fields, self.required = fields or {}, tuple(required)

    def range_text(self):
        """The allowed values as text (error messages, `python -m solver keys`, config/README.md)."""
        if self.type == "bool":
            return "true or false"
        if self.type == "mapping":
            return "a mapping"
        if self.type in ("records", "named"):
            keys = ", ".join(self.fields) + (f" (required: {', '.join(self.required)})" if self.required else "")
            return ("a list of mappings" if self.type == "records" else "a mapping of names to mappings") + \
                " with keys " + keys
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
        elif spec.type in ("records", "named", "mapping"):      # defaults normalised like given values
            out[key] = _check_items(spec, prefix + key, copy.deepcopy(data.get(key, spec.default)), errors)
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


def _check_items(spec, key, value, errors):
    """A 'mapping', or every item of 'records' / 'named' validated against spec.fields (defaults filled)."""
    kind = list if spec.type == "records" else dict
    if not isinstance(value, kind):
        errors.append(f"{key}: must be {spec.range_text()} (got {value!r})")
        return copy.deepcopy(spec.default)
    if spec.type == "mapping":
        return copy.deepcopy(value)
    items = enumerate(value) if spec.type == "records" else value.items()
    out = {}
    for name, item in items:
        where = f"{key}[{name}]" if spec.type == "records" else f"{key}.{name}"
        if not isinstance(item, dict):
            errors.append(f"{where}: must be a mapping with keys {', '.join(spec.fields)} (got {item!r})")
            continue
        errors.extend(f"{where}.{r}: required" for r in spec.required if r not in item)
        out[name] = validate_tree(spec.fields, item, where + ".", errors)
    return list(out.values()) if spec.type == "records" else out



def given_keys(raw, prefix=""):
    """The dotted keys the user wrote in `raw` (config file and --set overrides), before any default is filled:
    every leaf, and every section (a 'mapping', 'records' or 'named' value counts as given with all below it).
    What tells a key given explicitly from one filled by its schema default (config.conflicts)."""
    out = set()
    if not isinstance(raw, dict):
        return out
    for k, v in raw.items():
        key = f"{prefix}{k}"
        out.add(key)
        if isinstance(v, dict):
            out |= given_keys(v, key + ".")
    return out
