"""Every key does what it says: a scan of the scenes. Each schema key, set alone to a value other than its
default, is either carried by the config the run records (after the scene is built: a scene that overwrites
a given key fails here) or refused by config.resolve with a message naming it. Keys that set one quantity
twice are refused together, naming both; the one given alone is used and the other derived and recorded."""
import json

import pytest

from solver.config import COMMON, ConfigError, resolve, walk
from solver.scenes import SCENES, add_output_recorders

# a small valid build of each scene (the racetrack needs d = 0.1 >= 4 h)
BASE = {"taylor_green": {"grid": {"n": 32}}, "ellipse": {"grid": {"n": 32}}, "fhn_cable": {},
        "racetrack": {"grid": {"n": 48}}}
# non-default values where the generic rule below would not give a valid one
SPECIAL = {"grid.n": lambda base: base.get("grid", {}).get("n", 128) + 16, "grid.height": lambda base: 1.25,
           "time.dt": lambda base: 1e-4, "time.u_scale": lambda base: 2.0, "scene.muscle.k_m": lambda base: 3000.0,
           "scene.fhn.dx": lambda base: 1.5, "time.dt_scale": lambda base: 0.5,
           "grid.offset": lambda base: [0.5, 0.25]}


def other_value(spec):
    """A valid value of `spec` other than its default."""
    d = spec.default
    if spec.type == "bool":
        return not d
    if spec.choices is not None and spec.type != "list":
        return next(c for c in spec.choices if c != d)
    if spec.type == "list":
        if spec.choices is not None:
            return [next(c for c in spec.choices if c not in d)]
        return [0.9 * d[0]] + list(d[1:])
    if spec.type == "integer":
        return d + 1 if spec.hi is None or d + 1 <= spec.hi else d - 1
    if spec.type == "number":
        v = 1.1 * d if d else (0.25 * spec.hi if spec.hi else 1.0)
        return v if spec._in_range(v) else 0.5 * (d + (spec.lo or 0.0))
    raise AssertionError(f"no other value for a {spec.type} spec (add it to SPECIAL)")


def value_for(key, spec, base):
    return SPECIAL[key](base) if key in SPECIAL else other_value(spec)


def get(cfg, key):
    for k in key.split("."):
        cfg = cfg[k]
    return cfg


def nested(key, value):
    out = value
    for k in reversed(key.split(".")):
        out = {k: out}
    return out


def merge(a, b):
    out = dict(a)
    for k, v in b.items():
        out[k] = merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


CASES = [(name, key, spec) for name, m in SCENES.items()
         for key, spec in list(walk(COMMON)) + list(walk(m.SCHEMA, "scene.")) if key != "scene.type"]


def build(raw):
    """resolve + the scene's build and output recorders: the config the run records afterwards (run.dataset
    writes json.dumps(cfg) as the file's `config` attribute)."""
    cfg = resolve(raw)
    scene = add_output_recorders(SCENES[cfg["scene"]["type"]].build(cfg), cfg)
    return cfg, scene


@pytest.mark.parametrize("name,key,spec", CASES, ids=[f"{n}:{k}" for n, k, _ in CASES])
def test_every_given_key_is_recorded_or_refused(name, key, spec):
    base = merge({"scene": {"type": name}}, BASE[name])
    value = value_for(key, spec, base)
    assert value != spec.default
    raw = merge(base, nested(key, value))
    try:
        cfg, scene = build(raw)
    except ConfigError as e:
        assert any(msg.startswith(key + ":") or msg.startswith(key + " and ") or f" and {key}:" in msg
                   for msg in e.errors), e.errors          # the documented refusal: it names the key
        return
    recorded = json.loads(json.dumps(cfg, sort_keys=True))
    assert get(recorded, key) == pytest.approx(value) if isinstance(value, float) else get(recorded, key) == value
    m = scene.model
    if hasattr(m, "fluid"):                  # the fluid the run has is the one the config records
        assert (m.fluid.rho, m.fluid.mu) == (cfg["fluid"]["rho"], cfg["fluid"]["mu"])


# the keys each scene does not read (no grid / no structure): refused when given, never silently dropped
IGNORED = {"taylor_green": ["fluid.kernel", "grid.offset", "output.markers", "output.markers_every", "time.safety"],
           "fhn_cable": ["grid.n", "grid.length", "grid.height", "grid.layout", "grid.precision", "grid.offset", "fluid.rho",
                         "fluid.mu", "fluid.kernel", "fluid.mean_mode", "time.scheme", "time.cfl", "time.safety",
                         "time.u_scale", "output.fields", "output.fields_every", "output.markers",
                         "output.markers_every", "output.keep_last"],
           "ellipse": [], "racetrack": []}


@pytest.mark.parametrize("name", sorted(SCENES))
def test_ignored_keys_are_refused(name):
    """Each key a scene does not read is refused when given, naming it and the scene (and the scene declares
    exactly these in IGNORES)."""
    assert sorted(getattr(SCENES[name], "IGNORES", {})) == sorted(IGNORED[name])
    specs = dict(walk(COMMON))
    base = merge({"scene": {"type": name}}, BASE[name])
    for key in IGNORED[name]:
        raw = merge(base, nested(key, value_for(key, specs[key], base)))
        with pytest.raises(ConfigError) as e:
            resolve(raw)
        assert any(m.startswith(f"{key}: not used by scene.type {name}") for m in e.value.errors), e.value.errors


def test_fhn_cable_accepts_the_threads_the_workflow_passes():
    resolve({"scene": {"type": "fhn_cable"}, "grid": {"threads": 2}})


RT = {"scene": {"type": "racetrack"}, "grid": {"n": 48}}


def test_racetrack_mu_and_womersley_give_one():
    """fluid.mu and scene.womersley set one μ: both given is refused naming both; fluid.mu alone is the μ of the
    model and the recorded Wo is derived from it; neither (the default study) derives μ from the default Wo."""
    from solver.scenes.racetrack import mu_from_womersley
    with pytest.raises(ConfigError) as e:
        resolve(merge(RT, {"fluid": {"mu": 0.5}, "scene": {"womersley": 3.0}}))
    assert e.value.errors[0].startswith("fluid.mu and scene.womersley: both set the viscosity")
    cfg, scene = build(merge(RT, {"fluid": {"mu": 0.5}}))
    assert scene.model.fluid.mu == 0.5 == cfg["fluid"]["mu"]
    assert mu_from_womersley(cfg["scene"]["womersley"], 0.1, 1.0, 1.0) == pytest.approx(0.5, rel=1e-12)
    cfg, scene = build(merge(RT, {"scene": {"womersley": 3.0}}))
    assert scene.model.fluid.mu == mu_from_womersley(3.0, 0.1, 1.0, 1.0) == cfg["fluid"]["mu"]
    cfg = resolve(RT)
    assert cfg["fluid"]["mu"] == mu_from_womersley(1.0, 0.1, 1.0, 1.0) and cfg["scene"]["womersley"] == 1.0


def test_racetrack_refuses_a_config_changed_after_resolve():
    """build_model reads fluid.mu; a Wo changed after resolve (μ not derived again) is refused, not ignored."""
    cfg = resolve(RT)
    cfg["scene"]["womersley"] = 3.0
    with pytest.raises(ConfigError, match="fluid.mu and scene.womersley: disagree"):
        build_cfg(cfg)


def build_cfg(cfg):
    return SCENES[cfg["scene"]["type"]].build(cfg)


@pytest.mark.parametrize("extra,first", [
    ({"scene": {"muscle": {"k_m": 2000.0, "k_ref": 4000.0}}}, "scene.muscle.k_ref and scene.muscle.k_m"),
    ({"scene": {"muscle": {"k_m": 2000.0, "viscous_exponent": 0.5}}}, "scene.muscle.viscous_exponent and "
                                                                      "scene.muscle.k_m"),
    ({"scene": {"perturbation": {"seed": 3}}}, "scene.perturbation.seed and scene.perturbation.amplitude"),
    ({"time": {"dt": 1e-4, "cfl": 0.3}}, "time.cfl and time.dt"),
    ({"time": {"dt": 1e-4, "safety": 0.5}}, "time.safety and time.dt"),
    ({"output": {"fields_every": 10}}, "output.fields_every"),
    ({"output": {"markers_every": 10}}, "output.markers_every"),
    ({"output": {"keep_last": 1.0}}, "output.keep_last"),
])
def test_keys_switched_off_by_another_are_refused(extra, first):
    with pytest.raises(ConfigError) as e:
        resolve(merge(RT, extra))
    assert e.value.errors[0].startswith(first + ":"), e.value.errors


@pytest.mark.parametrize("extra", [
    {"scene": {"muscle": {"k_m": 2000.0, "stiffness_exponent": 1.0}}},     # the exponent applies to any k_m
    {"scene": {"muscle": {"k_m": "auto", "k_ref": 4000.0}}},
    {"scene": {"perturbation": {"seed": 3, "amplitude": 0.1}}},
    {"time": {"dt": "auto", "cfl": 0.3}},
    {"output": {"markers": True, "markers_every": 10, "keep_last": 1.0}},
])
def test_keys_that_are_used_together_are_accepted(extra):
    resolve(merge(RT, extra))


def test_exit_2_names_both_keys(run_cli):
    p, out = run_cli({**RT, "time": {"t_end": 0.01}}, "--set", "fluid.mu=0.5", "--set", "scene.womersley=2.0")
    assert p.returncode == 2 and "Traceback" not in p.stderr, p.stderr
    assert "fluid.mu and scene.womersley" in p.stderr and not out.exists()
