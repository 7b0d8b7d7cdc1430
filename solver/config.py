"""Config schema, defaults and validation. Every error names the key and the allowed range."""
import json
from collections.abc import Hashable

import yaml

from .grid import fft_friendly, nearest_fft_heights, y_cells
from .keys import conflicts
from .scenes import SCENES
from .schema import ConfigError, Spec, _Bad, defaults, given_keys, validate_tree  # noqa: F401 (re-exported)


COMMON = {
    "grid": {
        "n": Spec("integer", 128, "grid points per side in x (N×N periodic grid; N × height/h with grid.height)", lo=8, hi=4096),
        "length": Spec("number", 1.0, "side of the periodic box in x (and in y when grid.height is auto); h = "
                       "length/n", lo=0, lo_open=True, units="L"),
        "height": Spec("number_or_auto", "auto", "side of the periodic box in y; auto = grid.length (square). The y "
                       "cell count is height/h with h = length/n; it must be a whole number with prime factors 2, 3, "
                       "5, 7 only (fast FFTs)", lo=0, lo_open=True, units="L"),
        "layout": Spec("string", "staggered", "velocity layout: staggered MAC grid or collocated (Peskin 2002)",
                       choices=["staggered", "collocated"]),
        "precision": Spec("string", "float64", "floating-point precision of the Eulerian state (velocity, spectral "
                          "velocity, grid forces, AB history, FFT plans); the structure, its forces, the FHN cable, "
                          "the dt: auto estimate and every reduction stay float64", choices=["float64", "float32"]),
        "fft_planner": Spec("string", "estimate", "FFTW planner: estimate = plans chosen by FFTW's heuristics, the "
                            "same in every process (a run is bitwise reproducible); measure = plans timed on this "
                            "machine (cached as wisdom), which can differ from process to process and so change the "
                            "round-off of a run (solver/README.md: reproducibility)", choices=["estimate", "measure"]),
        "offset": Spec("list", [0.0, 0.0], "shift of the whole structure against the grid, in cells (x, y): the "
                       "walls' sub-grid position (IB kernels are only nearly translation-invariant, so a mean moves "
                       "with it); 0 0 = the structure centred in the box", lo=-1.0, hi=1.0, units="1"),
        "threads": Spec("integer", 1, "threads of one run: FFTW plans and the numba grid loops (the workflow "
                        "passes the rule's threads; results agree with 1 thread to round-off)", lo=1, hi=64),
    },
    "fluid": {
        "rho": Spec("number", 1.0, "fluid density", lo=0, lo_open=True, units="M L-2"),
        "mu": Spec("number", 0.01, "dynamic viscosity (racetrack: give this or scene.womersley, not both; the "
                   "other is derived and recorded; by default μ is derived from scene.womersley)",
                   lo=0, lo_open=True, units="M T-1"),
        "kernel": Spec("string", "cosine", "regularised delta kernel", choices=["cosine", "peskin4"]),
        "mean_mode": Spec("string", "free", "k = 0 (box-mean) Fourier mode of the velocity: free = the net "
                          "Lagrangian force accelerates the box mean, dū/dt = ΣF/(ρ Lx Ly); zero = the k = 0 mode "
                          "of the force is removed every step, the box mean keeps its initial value",
                          choices=["free", "zero"]),
    },
    "time": {
        "dt": Spec("number_or_auto", "auto", "time step; 'auto' = safety × min(explicit limits)",
                   lo=0, lo_open=True, units="T"),
        "t_end": Spec("number", 1.0, "end time (racetrack: maximum number of beats)", lo=0, lo_open=True,
                      units="T"),
        "scheme": Spec("string", "ab3", "fluid time scheme: Peskin's midpoint scheme (8 real FFTs per step), or it with "
                       "the midpoint advection extrapolated by Adams-Bashforth 3 or 2 (ab3, ab2: 4 FFTs; ab2 grows "
                       "on the imaginary axis and is unstable at Wo >= 100 on the default racetrack), or euler: "
                       "first order, explicit advection and force, backward-Euler viscosity, the structure moved "
                       "with uⁿ⁺¹ and forced at Xⁿ (the Ciona C code's integrator)",
                       choices=["ab3", "ab2", "midpoint", "euler"]),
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
        "keep_last": Spec("number", 0.0, "time window of stored fields and markers kept at the end of the run (0: "
                          "every sample; racetrack: 1.0 keeps the last beat)", lo=0, units="T"),
        "units": Spec("string", "nondimensional", "unit system of the config's numbers, written as the NetCDF "
                      "units: nondimensional = '1' on every variable (the attribute physical_dimension keeps its "
                      "M, L, T dimension); SI = UDUNITS strings (m, s, kg per metre of depth, e.g. m s-1; "
                      "config/ciona.yaml)", choices=["nondimensional", "SI"]),
    },
}


def check_grid(g):
    """grid.offset: two numbers; grid.height: a whole number ny of cells h = length/n, with prime factors 2, 3, 5, 7
    only."""
    if len(g["offset"]) != 2:
        return [f"grid.offset: must be two numbers, the shift in cells in x and y (got {g['offset']!r})"]
    if g["height"] == "auto":
        return []
    n, L, H = g["n"], g["length"], g["height"]
    h = L / n
    ny, exact = y_cells(n, L, H)
    below, above = nearest_fft_heights(n, L, H)
    near = (f"{below:.10g} or {above:.10g}" if below is not None else f"{above:.10g}")
    if not exact:
        return [f"grid.height: height/h = {H / h:.6g} is not a whole number of cells (h = grid.length/grid.n = "
                f"{h:.6g}); nearest valid heights: {near}"]
    if not fft_friendly(ny):
        return [f"grid.height: {ny} cells in y (height/h) has a prime factor above 7 (slow FFTs); nearest "
                f"FFT-friendly heights: {near}"]
    if ny < 8:
        return [f"grid.height: {ny} cells in y (height/h); at least 8 are needed (height >= {8 * h:.6g})"]
    return []


def resolve(raw):
    """Validated, default-filled config dict, or ConfigError naming every bad key, and every given key the scene
    would not use (solver/keys.py; derived values, e.g. the racetrack's μ or Wo, are filled in)."""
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
    if not errors:
        errors.extend(check_grid(cfg["grid"]))
    if not errors and hasattr(module, "check"):
        errors.extend(module.check(cfg))
    if not errors:                    # keys given explicitly (not defaults) that another key overrides or derives
        errors.extend(conflicts(module, cfg, given_keys(raw)))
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


def walk(tree, prefix=""):
    """(dotted key, Spec) for every leaf of a schema tree, the fields of 'records' (key[].field) and 'named'
    (key.<name>.field) specs after the spec itself."""
    for k, v in tree.items():
        if isinstance(v, dict):
            yield from walk(v, prefix + k + ".")
        else:
            yield prefix + k, v
            if v.fields:
                yield from walk(v.fields, prefix + k + ("[]." if v.type == "records" else ".<name>."))


def describe(tree, prefix=""):
    """One `--help` line per key: description, default, allowed values."""
    return [f"  {key:28s} {v.desc} (default {v.default!r}; {v.range_text()})" for key, v in walk(tree, prefix)]


def keys_markdown():
    """Markdown table of every solver key (common sections and each scene): meaning, units, default, range."""
    def rows(tree, prefix=""):
        return [f"| `{key}` | {v.desc} | {v.units} | `{v.default!r}` | {v.range_text()} |"
                for key, v in walk(tree, prefix)]
    head = ["| key | meaning | units | default | allowed |", "|---|---|---|---|---|"]
    text = ["### Common solver keys", ""] + head + rows(COMMON)
    for name, m in SCENES.items():
        text += ["", f"### `scene.type: {name}`", ""] + head + rows(m.SCHEMA, "scene.")
    return "\n".join(text)


def to_json(cfg):
    return json.dumps(cfg, sort_keys=True)
