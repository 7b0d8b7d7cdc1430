"""Keys a run would accept and then not use. Every key the user gives (schema.given_keys: the config file and
--set overrides, not the schema defaults) either does what it says or is refused here, naming it and the key
that makes it unused; where two keys set one quantity the user gives one of them and the scene derives the other
(the scene's `derive(cfg, given)`), which the resolved config then records.

A scene declares `IGNORES = {dotted key: why the scene does not read it}` and, optionally,
`derive(cfg, given) -> [error, ...]` (it may fill derived values into cfg)."""


def common_conflicts(cfg, given):
    """Keys of the common sections that another key switches off."""
    t, o = cfg["time"], cfg["output"]
    errs = []
    if t["dt"] != "auto":
        for k in ("cfl", "safety"):
            if f"time.{k}" in given:
                errs.append(f"time.{k} and time.dt: both set the time step (time.{k} is used only by time.dt: auto; "
                            f"got time.dt = {t['dt']!r}); give one of them")
    if not o["fields"] and "output.fields_every" in given:
        errs.append("output.fields_every: no field is stored (output.fields is empty); give output.fields or remove "
                    "output.fields_every")
    if not o["markers"] and "output.markers_every" in given:
        errs.append("output.markers_every: no marker is stored (output.markers is false); set output.markers: true "
                    "or remove output.markers_every")
    if not o["fields"] and not o["markers"] and "output.keep_last" in given:
        errs.append("output.keep_last: applies to stored fields and markers, and neither is stored (output.fields "
                    "empty, output.markers false); store one or remove output.keep_last")
    return errs


def ignored(module, cfg, given):
    """Given keys that the scene does not read (module.IGNORES)."""
    stype = cfg["scene"]["type"]
    return [f"{key}: not used by scene.type {stype} ({why}); remove it"
            for key, why in getattr(module, "IGNORES", {}).items() if key in given]


def conflicts(module, cfg, given):
    """Every refusal of this module (common keys, the scene's IGNORES, its derive hook), one message per key."""
    errs = common_conflicts(cfg, given) + ignored(module, cfg, given)
    if not errs and hasattr(module, "derive"):
        errs += module.derive(cfg, given)
    return errs
