"""Scene `racetrack`: the electro-mechanical heart tube (paper Fig. Model_Geometry_Electro).

Non-dimensional: box 1, ρ = 1, beat frequency f (default 1, so one beat is one time unit), μ from the
Womersley number Wo = (d/2)√(2πfρ/μ) (or Wo from a given fluid.mu: derive()). U* = U/(d·f). Positive along-tube velocity = the direction the
activation wave travels (pacemaker -> far end of the flexible section: +x at the bottom, −x at the top)."""
import math
from types import SimpleNamespace

import numpy as np

from ..fhn import MuscleDriver
from ..forces import AxisTargets, Beams, Springs, Targets
from ..grid import nearest_fft_heights
from ..model import IBModel, box_lengths, make_grid
from ..schema import ConfigError, Spec
from ..structure import Structure
from . import racetrack_output
from .fhn_cable import check_fhn, fhn_schema, make_cable
from .racetrack_geometry import Geometry
from .racetrack_stop import periodic_stop
from .scene import Scene

SCHEMA = {
    "D": Spec("number", 100.0, "FHN diffusivity D (sweep axis)", lo=0, lo_open=True, hi=1e4),
    "womersley": Spec("number", 1.0, "Womersley number Wo = (d/2)√(2πfρ/μ) (sweep axis; sets fluid.mu; give "
                      "this or fluid.mu, not both: the other is derived and recorded)",
                      lo=0, lo_open=True, hi=1e3),
    "stiffness": Spec("number", 1.0, "multiplier of the reference stretching and bending stiffness (sweep axis)",
                      lo=0, lo_open=True, hi=1e5),
    "frequency": Spec("number", 1.0, "beat frequency f (beats per time unit)", lo=0, lo_open=True, units="T-1"),
    "diameter": Spec("number", 0.1, "tube diameter d", lo=0, lo_open=True, units="L"),
    "inner_radius": Spec("number", 0.1, "inner-wall radius R_i of the half circles (R_o = R_i + d)", lo=0,
                         lo_open=True, units="L"),
    "straight_length": Spec("number", 0.4, "length of each straight section", lo=0, lo_open=True, units="L"),
    "flexible_length": Spec("number", 0.36, "length of the flexible part of the bottom straight section", lo=0,
                            lo_open=True, units="L"),
    "pericardium_offset": Spec("number", 0.05, "gap between flexible walls and pericardium ((Dp − d)/2, Dp = 2d)",
                               lo=0, lo_open=True, units="L"),
    "flexible_spans_straight": Spec("bool", False, "the flexible section spans the whole bottom straight (no rigid "
                                    "stubs; the pericardium's caps at the straight's ends; scene.flexible_length is "
                                    "then derived = scene.straight_length and recorded; the Ciona C code's model)"),
    "pericardium_caps": Spec("number", 0.5, "where each pericardium cap sits on its rigid stub, as a fraction of "
                             "the stub from the flexible section's end (0) to the half circle (1)", lo=0, hi=1),
    "spacing": Spec("number", 0.5, "Lagrangian point spacing as a fraction of h", lo=0.1, hi=1.0),
    "stretching_stiffness": Spec("number", 30.0, "reference wall stretching stiffness S (tension per strain)",
                                 lo=0, lo_open=True, units="M L T-2"),
    "bending_stiffness": Spec("number", 3.0e-4, "reference wall bending rigidity B", lo=0, lo_open=True,
                              units="M L3 T-2"),
    "target_stiffness": Spec("number", 1.0e6, "target-point stiffness κ (force per length per displacement)",
                             lo=0, lo_open=True, units="M L-1 T-2"),
    "rigid_support": Spec("bool", True, "the rigid parts take the load of the flexible walls tethered to them "
                          "(false: the tethers pull the target points, 0.18 h at κ = 1e6, N = 128)"),
    "outer_stretching_factor": Spec("number", 1.0, "the outer wall's stretching stiffness as a multiple of S "
                                    "(flexible section and, with rigid_loop_springs, the rigid loop)", lo=0,
                                    lo_open=True, hi=1e3),
    "inner_stretching_factor": Spec("number", 1.0, "the inner wall's stretching stiffness as a multiple of S "
                                    "(the Ciona C code: 4)", lo=0, lo_open=True, hi=1e3),
    "rigid_loop_springs": Spec("number", 0.0, "springs between neighbours along each wall's rigid loop (the part "
                               "held by targets, closing the loop), tension per strain = this × the wall's "
                               "stretching stiffness, rest length the initial spacing; 0: none; needs "
                               "rigid_support: false (supports take their load); the C code: 1", lo=0, hi=1e3),
    "axial_tether_stiffness": Spec("number", 0.0, "κ_x of tethers holding each flexible-wall point at its initial x "
                                   "(along the tube; y free), node stiffness κ_x times the flexible spacing; 0: "
                                   "none; the C code keeps these targets (= its target stiffness)", lo=0, units="M L-1 T-2"),
    "spring_rest_length": Spec("string", "initial", "rest length of every wall spring (the flexible chains and the "
                               "rigid-loop springs): initial (each link's built length, stress free) or spacing "
                               "(the Lagrangian spacing ds on every link: the C code's, a prestress wherever a link "
                               "is not ds long)", choices=["initial", "spacing"]),
    "flexible_held_start": Spec("integer", 0, "flexible points next to the straight's start station (the pacemaker "
                                "end) held by full targets (both coordinates, node stiffness target_stiffness times "
                                "the flexible spacing) on each wall; the C code: 1 (its targets on its first two "
                                "straight points)", lo=0, hi=16),
    "flexible_held_end": Spec("integer", 0, "the same next to the straight's end station; the C code: 0", lo=0,
                              hi=16),
    "muscle": {
        "k_m": Spec("number_or_auto", "auto", "muscle stiffness k_m (k_e = k_m·max(v,0)⁴); auto = k_ref·(μ/μ_ref)^α",
                    lo=0, lo_open=True, units="M L-1 T-2"),
        "k_ref": Spec("number", 5000.0, "k_m at Wo = womersley_ref when k_m is auto", lo=0, lo_open=True),
        "womersley_ref": Spec("number", 1.0, "Wo at which auto k_m equals k_ref", lo=0, lo_open=True),
        "viscous_exponent": Spec("number", 0.34, "α of the auto rule k_m = k_ref·max(1, μ/μ_ref)^α (fitted: equal occlusion at Wo = 0.1, 0.3, 1)", lo=0, hi=2),
        "stiffness_exponent": Spec("number", 0.0, "β: k_m is multiplied by stiffness^β (1: muscles scale with the "
                                   "walls, so the static occlusion is the same at every stiffness)", lo=0, hi=2),
        "rest_length": Spec("number", 0.25, "muscle rest length as a fraction of d", lo=0, hi=1),
        "activation": Spec("string", "average", "a in k_e = k_m·a: max(v,0)⁴ of v sampled at the station (point) or the "
                           "cable average of max(v,0)⁴ over the station's stretch (average: converges with N)",
                           choices=["point", "average"]),
        "region": Spec("string", "all", "which muscles contract: all, only those in the pacemaker (stimulus) region, "
                       "or only those outside it (the propagated wave)", choices=["all", "pacemaker", "wave"]),
    },
    "perturbation": {
        "amplitude": Spec("number", 0.0, "amplitude of a smooth random bend (3 sine modes) of each flexible wall, in grid cells h "
                          "(a second realisation of the same run)", lo=0, hi=0.5),
        "seed": Spec("integer", 0, "seed of the initial displacement", lo=0),
    },
    "fhn": {**fhn_schema(),
            "ends": Spec("string", "no_flux", "boundary condition at both ends of the cable (the excitable region's "
                         "bounds): no_flux (v_s = 0), dirichlet (v = 0 held at the end faces) or held_node (v = 0 held "
                         "at a node one spacing outside each end: the C code's)",
                         choices=["no_flux", "dirichlet", "held_node"])},
    "beats": {
        "min": Spec("integer", 3, "minimum number of beats", lo=1),
        "tol": Spec("number", 0.05, "periodic-state tolerance: |ΔŪ*| / max(|Ū*|, floor) between beats", lo=0),
        "floor": Spec("number", 0.05, "U* floor of the relative tolerance", lo=0, lo_open=True),
        "average": Spec("integer", 2, "number of final beats the reported means average over", lo=1),
        "transient": Spec("integer", 1, "beats always excluded from the means", lo=0),
        "spike": Spec("number", 0.1, "leading fraction of each beat excluded by the *_no_spike means", lo=0,
                      hi=0.9),
        "statistics": Spec("string", "auto", "window of the mean: auto = the final `average` beats when the run is "
                           "periodic, else every beat after the transient with a batch-means 95 % interval; batch = "
                           "always the latter", choices=["auto", "batch"]),
        "fhn_tol": Spec("number", 0.01, "the FHN state repeats when max |Δv|, |Δw| on the cable between the starts of "
                        "the last two beats is below this (recorded as fhn_periodic; the stop rule looks at U*)", lo=0),
    },
    "v_every": Spec("integer", 100, "steps between stored FHN potentials at the muscle stations", lo=1),
}


def mu_from_womersley(womersley, d, frequency, rho):
    """Wo = (d/2)·√(ωρ/μ), ω = 2πf  ->  μ = ωρ(d/2)²/Wo² (the only place μ is derived)."""
    return 2 * math.pi * frequency * rho * (0.5 * d) ** 2 / womersley**2


def womersley_from_mu(mu, d, frequency, rho):
    """Wo = (d/2)·√(2πfρ/μ): the inverse of mu_from_womersley (fluid.mu given instead of scene.womersley)."""
    return 0.5 * d * math.sqrt(2 * math.pi * frequency * rho / mu)


AUTO_K_M = ("k_ref", "womersley_ref", "viscous_exponent")      # the keys of the auto rule of scene.muscle.k_m


def derive(cfg, given):
    """The keys of one quantity: μ from scene.womersley, or Wo from fluid.mu (whichever is given; both given:
    refused), recorded in the resolved config; the auto k_m rule's keys only with k_m: auto; a perturbation seed
    only with a perturbation. `given`: the dotted keys the user wrote (schema.given_keys)."""
    sc, fl = cfg["scene"], cfg["fluid"]
    d, f, rho = sc["diameter"], sc["frequency"], fl["rho"]
    errs = []
    if "fluid.mu" in given and "scene.womersley" in given:
        errs.append(f"fluid.mu and scene.womersley: both set the viscosity (Wo = (d/2)√(2πfρ/μ); got fluid.mu = "
                    f"{fl['mu']!r}, scene.womersley = {sc['womersley']!r}); give one of them")
    elif "fluid.mu" in given:
        wo = womersley_from_mu(fl["mu"], d, f, rho)
        if not SCHEMA["womersley"]._in_range(wo):
            errs.append(f"fluid.mu: gives Wo = (d/2)√(2πfρ/μ) = {wo:.6g}, outside scene.womersley's range "
                        f"{SCHEMA['womersley'].range_text()} (got fluid.mu = {fl['mu']!r})")
        else:
            sc["womersley"] = wo
    else:
        fl["mu"] = mu_from_womersley(sc["womersley"], d, f, rho)
    if sc["muscle"]["k_m"] != "auto":
        errs += [f"scene.muscle.{k} and scene.muscle.k_m: scene.muscle.{k} sets the auto rule of k_m, which a given "
                 f"k_m = {sc['muscle']['k_m']!r} replaces; give one of them" for k in AUTO_K_M
                 if f"scene.muscle.{k}" in given]
    if sc["flexible_spans_straight"]:
        errs += [f"{k} and scene.flexible_spans_straight: {why} (got {k} = {sc[k.split('.')[1]]!r}); give one "
                 "of them" for k, why in (("scene.flexible_length", "the flexible section spans the whole straight"),
                                          ("scene.pericardium_caps", "there are no rigid stubs: the caps sit at "
                                           "the straight's ends")) if k in given]
        sc["flexible_length"] = sc["straight_length"]
    held = sc["flexible_held_start"] + sc["flexible_held_end"]
    if held:
        ds = sc["spacing"] * cfg["grid"]["length"] / cfg["grid"]["n"]
        free = max(4, math.ceil(sc["flexible_length"] / ds)) - 1          # the flexible points of each wall
        if held > free - 2:
            errs.append(f"scene.flexible_held_start and scene.flexible_held_end: hold {held} of the {free} flexible "
                        f"points of each wall at N = {cfg['grid']['n']}; leave at least 2 free (at most {free - 2})")
    if "scene.perturbation.seed" in given and sc["perturbation"]["amplitude"] <= 0:
        errs.append("scene.perturbation.seed and scene.perturbation.amplitude: the seed is used only by a "
                    "perturbation, and scene.perturbation.amplitude is 0; give both or neither")
    return errs


def muscle_k(sc, mu, rho):
    m = sc["muscle"]
    scale = sc["stiffness"] ** m["stiffness_exponent"]
    if m["k_m"] != "auto":
        return float(m["k_m"]) * scale
    mu_ref = mu_from_womersley(m["womersley_ref"], sc["diameter"], sc["frequency"], rho)
    return m["k_ref"] * max(1.0, mu / mu_ref) ** m["viscous_exponent"] * scale


def perturb(X, walls, p, h, modes=3):
    """A second realisation: bend each flexible wall (points ordered along it, ends tethered) by a smooth
    normal (y) displacement amplitude·h·Σ_k a_k sin(kπ s), k = 1..modes, a_k ~ N(0, 1/modes), seeded: a
    perturbation of the state, not grid-scale noise that would strain the springs."""
    if p["amplitude"] <= 0:
        return
    rng = np.random.default_rng(p["seed"])
    for g in walls:
        x = X[g, 0]
        s = (x - x.min()) / (x.max() - x.min())
        a = rng.standard_normal(modes) / math.sqrt(modes)
        X[g, 1] += p["amplitude"] * h * np.sin(np.pi * np.outer(s, np.arange(1, modes + 1))) @ a


def y_extent(sc):
    """Full y extent of the structure: the outer half circles (2 R_o) plus the pericardium below the bottom
    flexible wall (pericardium_offset)."""
    return 2 * (sc["inner_radius"] + sc["diameter"]) + sc["pericardium_offset"]


def check(cfg):
    sc, L = cfg["scene"], cfg["grid"]["length"]
    errs = check_fhn(sc["fhn"])
    if sc["flexible_length"] >= sc["straight_length"] and not sc["flexible_spans_straight"]:
        errs.append(f"scene.flexible_length: must be < scene.straight_length = {sc['straight_length']} "
                    f"(rigid stubs hold the pericardium caps; scene.flexible_spans_straight: true for a whole "
                    f"flexible straight) (got {sc['flexible_length']})")
    if sc["rigid_loop_springs"] > 0 and sc["rigid_support"]:
        errs.append(f"scene.rigid_loop_springs and scene.rigid_support: with rigid supports the rigid loop takes "
                    f"no load, so its springs would do nothing (got scene.rigid_loop_springs = "
                    f"{sc['rigid_loop_springs']!r}); set scene.rigid_support: false or scene.rigid_loop_springs: 0")
    R_o = sc["inner_radius"] + sc["diameter"]
    width = sc["straight_length"] + 2 * R_o
    height = 2 * R_o
    margin = 0.1 * L
    if width > L - margin:
        errs.append(f"scene.straight_length: racetrack width straight_length + 2(inner_radius + diameter) = "
                    f"{width:.4g} must be <= {L - margin:.4g} (grid.length minus 0.1 L of clearance)")
    square = cfg["grid"].get("height", "auto") == "auto"
    if square and (R_o + sc["pericardium_offset"] > 0.5 * L - 0.5 * margin or height > L - margin):
        errs.append(f"scene.pericardium_offset: inner_radius + diameter + pericardium_offset = "
                    f"{R_o + sc['pericardium_offset']:.4g} must be <= {0.5 * L - 0.5 * margin:.4g} to fit the box")
    if sc["pericardium_offset"] >= sc["inner_radius"]:
        errs.append(f"scene.pericardium_offset: must be < scene.inner_radius = {sc['inner_radius']} "
                    f"(the inner pericardium lies inside the racetrack hole) (got {sc['pericardium_offset']})")
    if not square:       # a fitted box: the structure and its clearance to the periodic image must fit in y
        Ly = box_lengths(cfg)[1]
        need = y_extent(sc) + margin
        if need > Ly * (1 + 1e-12):
            fit = nearest_fft_heights(cfg["grid"]["n"], L, need)[1]
            errs.append(f"grid.height: the box cuts the racetrack: its y extent 2(inner_radius + diameter) + "
                        f"pericardium_offset = {y_extent(sc):.4g} plus 0.1 grid.length = {margin:.4g} of clearance "
                        f"to its periodic image needs a height >= {need:.4g} (got {Ly:.4g}; the smallest valid "
                        f"height at grid.n = {cfg['grid']['n']} is {fit:.6g})")
    h = L / cfg["grid"]["n"]
    if sc["diameter"] < 4 * h:
        errs.append(f"scene.diameter: must span at least 4 grid cells (>= {4 * h:.4g} at grid.n = "
                    f"{cfg['grid']['n']}) (got {sc['diameter']})")
    return errs


def build_structure(cfg):
    sc, grid_len, n = cfg["scene"], cfg["grid"]["length"], cfg["grid"]["n"]
    ds = sc["spacing"] * grid_len / n
    box = grid_len if cfg["grid"].get("height", "auto") == "auto" else box_lengths(cfg)
    h = grid_len / n
    geo = Geometry(box, sc["diameter"], sc["inner_radius"], sc["straight_length"], sc["flexible_length"],
                   sc["pericardium_offset"], ds, sc["pericardium_caps"], sc["flexible_spans_straight"],
                   shift=tuple(float(o) * h for o in cfg["grid"]["offset"]))
    st = Structure(ds)
    idx = {}
    for wall, P, flex in (("outer", geo.outer, geo.outer_flex), ("inner", geo.inner, geo.inner_flex)):
        loop = np.empty(len(P), np.int64)
        rigid = np.nonzero(~flex)[0]
        loop[rigid] = st.add_group(f"rigid_{wall}", P[rigid])
        fl = np.nonzero(flex)[0]
        loop[fl] = st.add_group(f"flexible_{wall}", P[fl])
        idx[wall] = loop
        end = np.nonzero(geo.outer_end if wall == "outer" else geo.inner_end)[0]
        idx[wall + "_chain"] = loop[end[0]: end[1] + 1]                  # tethered end ... tethered end
        # clamped: one rigid point beyond each end (around the closed loop: with a whole flexible straight the
        # first point is the loop's start, and the one before it the left half circle's last)
        idx[wall + "_beam_chain"] = np.take(loop, np.arange(end[0] - 1, end[1] + 2), mode="wrap")
        idx[wall + "_rigid_loop"] = np.take(loop, np.arange(end[1], end[0] + len(loop) + 1), mode="wrap")
    st.add_group("pericardium", geo.pericardium)
    st.finalize()
    return geo, st, idx


def build_model(cfg):
    """The physics: grid, walls (springs + beams), held parts (targets), muscles and their FHN driver.
    Returns the IBModel and the parts its diagnostics need."""
    grid = make_grid(cfg)
    sc, rho, mu = cfg["scene"], cfg["fluid"]["rho"], cfg["fluid"]["mu"]     # μ and Wo: derive() at resolve
    wo = womersley_from_mu(mu, sc["diameter"], sc["frequency"], rho)
    if not math.isclose(wo, sc["womersley"], rel_tol=1e-9):
        raise ConfigError([f"fluid.mu and scene.womersley: disagree (fluid.mu = {mu!r} is Wo = {wo:.9g}, "
                           f"scene.womersley = {sc['womersley']!r}): a config changed after config.resolve"])
    geo, st, idx = build_structure(cfg)
    ds, d = st.ds, sc["diameter"]
    S = sc["stretching_stiffness"] * sc["stiffness"]
    S_wall = {w: S * sc[f"{w}_stretching_factor"] for w in ("outer", "inner")}
    B = sc["bending_stiffness"] * sc["stiffness"]
    held = np.concatenate([st.groups[g] for g in ("rigid_outer", "rigid_inner", "pericardium")])
    forces = [Targets(held, sc["target_stiffness"] * ds, st.X[held], name="targets",
                      support=sc["rigid_support"])]
    spacing_rest = sc["spring_rest_length"] == "spacing"     # the C code's rest length ds on every link
    for wall in ("outer", "inner"):
        ch = idx[wall + "_chain"]
        rest = ds if spacing_rest else np.linalg.norm(st.X[ch[1:]] - st.X[ch[:-1]], axis=1)
        forces.append(Springs(ch[:-1], ch[1:], S_wall[wall] / geo.ds_flex, rest, name=f"{wall}_springs"))
        bc = idx[wall + "_beam_chain"]
        # a whole flexible straight is clamped to points on the half circles: its rest shape there is the initial
        # one (otherwise straight, as with the collinear stubs)
        curv = (st.X[bc[:-2]] - 2 * st.X[bc[1:-1]] + st.X[bc[2:]]) if geo.full else None
        forces.append(Beams(bc[:-2], bc[1:-1], bc[2:], B / geo.ds_flex**3, curv, name=f"{wall}_beams"))
        if sc["rigid_loop_springs"] > 0:
            rl = idx[wall + "_rigid_loop"]
            built = np.linalg.norm(st.X[rl[1:]] - st.X[rl[:-1]], axis=1)
            forces.append(Springs(rl[:-1], rl[1:], sc["rigid_loop_springs"] * S_wall[wall] / built,
                                  ds if spacing_rest else built, name=f"{wall}_rigid_loop_springs"))
    fo, fi = st.groups["flexible_outer"], st.groups["flexible_inner"]
    a, b = sc["flexible_held_start"], sc["flexible_held_end"]
    if a or b:
        ends = np.concatenate([w[np.r_[0:a, len(w) - b:len(w)]] for w in (fo, fi)])
        forces.append(Targets(ends, sc["target_stiffness"] * geo.ds_flex, st.X[ends], name="flexible_end_targets"))
    if sc["axial_tether_stiffness"] > 0:
        tethered = np.concatenate([fo, fi])
        forces.append(AxisTargets(tethered, sc["axial_tether_stiffness"] * geo.ds_flex, st.X[tethered, 0], axis=0,
                                  name="axial_tethers"))
    k_m = muscle_k(sc, mu, rho)
    muscles = Springs(fi, fo, 0.0, sc["muscle"]["rest_length"] * d, name="muscles")
    f = sc["fhn"]
    cable = make_cable(sc["D"], f, 0.025)
    if f["ends"] != "no_flux":
        cable.set_ends(f["ends"])
    station_s = (geo.stations - f["excitable"][0]) * f["length"]
    pm = (geo.stations >= f["pacemaker"][0]) & (geo.stations <= f["pacemaker"][1])    # stimulus-region muscles
    region = sc["muscle"]["region"]
    active = None if region == "all" else (pm if region == "pacemaker" else ~pm)
    driver = MuscleDriver(cable, muscles, station_s, k_m * geo.ds_flex, 1.0 / sc["frequency"],
                          sc["muscle"]["activation"], active)
    forces.append(muscles)
    model = IBModel(grid, rho, mu, st, forces, kernel=cfg["fluid"]["kernel"], drivers=[driver],
                    scheme=cfg["time"]["scheme"])
    perturb(model.X, (fo, fi), sc["perturbation"], grid.h)
    parts = SimpleNamespace(geo=geo, structure=st, idx=idx, driver=driver, cable=cable, pacemaker=pm, mu=mu,
                            k_m=k_m, flexible_outer=fo, flexible_inner=fi)
    return model, parts


def build(cfg):
    """The scene: the model, its diagnostics (racetrack_output) and the periodic-state stop rule."""
    model, parts = build_model(cfg)
    sc = cfg["scene"]
    period = 1.0 / sc["frequency"]
    out = racetrack_output.Diagnostics(model, parts, cfg)
    series = out.recorders[0]
    return Scene(model, "electro-mechanical racetrack heart tube", out.recorders, out.coords,
                 [lambda sim: periodic_stop(sim, series, sc["beats"], period)],
                 u_scale=4.0 * sc["diameter"] * sc["frequency"], period=period, finish=out.provenance,
                 static=out.static)
