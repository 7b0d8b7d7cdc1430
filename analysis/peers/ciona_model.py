"""The Ciona model of Waldrop & Miller's C program (lwaldrop/pericardium, `electro_heart_tube_peri_ciona.c`,
commit ec1e435) as numbers, and heartpump's keys that mirror it at a grid size N.

Facts read from the C source (none of its code is used): SI units, a square periodic box of side 0.015 m on an
M = N grid (its own N = 512), collocated velocities, the cosine kernel, Lagrangian spacing ds = L/(2N) on every
wall. Its walls are a racetrack whose straight runs along its second coordinate; the bottom-straight points are
i = 0 … Nact−1 with Nact = floor(Ltube/ds), each half circle has Nside = floor(π R_o/ds) points, the outer wall
(R_o = 2.4 mm) and the inner (R_o − d) have WI = 2 Nact + 2 Nside points each, the pericardium Np = floor(0.7 d/ds)
points off each wall. Several of its quantities depend on N through ds:

* its stretching force density per link is ks·(|ΔX| − ds) (ks = 4.108e8), i.e. a tension per strain ks·ds²,
* its straight is Nact·ds long, its pericardium Np·ds off the walls, its FHN spacing 1000/Nact.

Its target (kb = ks/100), muscle (ks/100·max(v, 0)⁴) and bending (EI) constants are densities and do not."""
import functools
import math

# ---- facts of the C program (as written in its source) ---------------------------------------------------------
BOX = 0.015                 # length = width (m)
DIAMETER = 0.0006957        # tube diameter d (m)
R_OUTER = 0.0024            # R2, the outer wall's radius (m); R1 = R2 - d
STRAIGHT = 0.00791          # Ltube (m); the built straight is floor(Ltube/ds)·ds
FREQUENCY = 0.554           # Hz
RHO = 1025.0                # kg m-3
MU = 0.001002               # Pa s
KS = 410848865.94           # stretching constant (force density per link extension)
KB = KS / 100               # target constant (force density per displacement); also the muscles' k_m
EI = 0.00000000000233795    # bending rigidity
INNER_FACTOR = 4.0          # the inner wall's stretching constant is 4 ks
CONTRACTED = 0.749          # percont: the muscles' rest length is (1 − 0.749) d
PERICARDIUM = 0.7           # ap = 0.7 d
STEPS_PER_BEAT = 131250     # its dt = 8 T / 1 050 000 for its 8-beat run
OWN_N = 512
FHN = {"v_a": 0.01, "epsilon": 0.01, "gamma": 0.5, "stimulus": 0.75, "fhn_per_beat": 128.0,
       "stimulus_duration": 128.0 / 200, "length": 1000.0, "excitable": [0.075, 0.85],
       "pacemaker": [0.175, 0.225], "ends": "dirichlet"}
D_FHN = 100.0


def womersley(mu=MU):
    """Wo = (d/2)√(2πfρ/μ) of the C model (0.656 at its μ)."""
    return 0.5 * DIAMETER * math.sqrt(2 * math.pi * FREQUENCY * RHO / mu)


class Layout:
    """The C program's discrete layout at M = N = n (the same floor() arithmetic as its source)."""

    def __init__(self, n):
        self.n = int(n)
        self.h = BOX / self.n
        self.ds = BOX / (2 * self.n)
        self.nact = math.floor(STRAIGHT / self.ds)
        self.nside = math.floor(math.pi * R_OUTER / self.ds)
        self.np = math.floor(PERICARDIUM * DIAMETER / self.ds)
        self.wi = 2 * self.nact + 2 * self.nside
        self.corner = math.floor(0.5 * self.n) * self.ds          # the straight's start (both coordinates)
        self.dt = 1.0 / FREQUENCY / STEPS_PER_BEAT

    @property
    def straight_length(self):
        return self.nact * self.ds

    @property
    def fhn_dx(self):
        return FHN["length"] / self.nact

    @property
    def stretching(self):
        """Tension per strain of the outer wall: ks·ds² (the inner wall's is INNER_FACTOR times it)."""
        return KS * self.ds ** 2

    def fhn_nodes(self):
        """(first, last + 1) excitable node and (first, last + 1) pacemaker node of its cable."""
        e0, e1 = (math.floor(x * self.nact) for x in FHN["excitable"])
        p0, p1 = (math.floor(x * self.nact) for x in FHN["pacemaker"])
        return (e0, e1), (p0, p1)


def mirror_scene(n):
    """heartpump's scene keys (nested) for the C model as the C builds it at grid size n (its N-dependent
    stretching constant, straight, pericardium and FHN spacing), without the sweep axes (D, Wo, stiffness).
    config/ciona.yaml holds mirror_scene(OWN_N): the model at the C's own resolution. Differences the keys
    cannot express: solver/README.md, 'Still not expressible'."""
    lay = Layout(n)
    return {
        "frequency": FREQUENCY, "diameter": DIAMETER, "inner_radius": R_OUTER - DIAMETER,
        "straight_length": lay.straight_length, "flexible_spans_straight": True,
        "pericardium_offset": lay.np * lay.ds, "spacing": 0.5,
        "stretching_stiffness": lay.stretching, "bending_stiffness": EI, "target_stiffness": KB,
        "rigid_support": False, "outer_stretching_factor": 1.0, "inner_stretching_factor": INNER_FACTOR,
        "rigid_loop_springs": 1.0, "axial_tether_stiffness": KB,
        "muscle": {"k_m": KB, "rest_length": round(1 - CONTRACTED, 12), "activation": "point"},
        "fhn": {**{k: (list(v) if isinstance(v, list) else v) for k, v in FHN.items()}, "dx": lay.fhn_dx},
    }


def c_grid_offset(n):
    """grid.offset (cells, each in [-0.5, 0.5]) that puts the mirror's walls on the C's sub-grid position at grid
    size n: the C starts its bottom straight's outer wall at (corner, corner), heartpump centres the racetrack in
    the box, so the two differ by a fraction of a cell (along the tube 0 or ½ cell at n = 128 and 192, which the
    walls' spacing ½ h nearly repeats, but ¼ cell at n = 256; across it 0.04–0.5 cell). A whole cell is an exact
    symmetry of the periodic grid, so only the fraction matters."""
    lay = Layout(n)
    a_mirror = 0.5 * BOX - 0.5 * lay.straight_length       # the centred straight's start
    c_mirror = 0.5 * BOX - R_OUTER                          # its bottom outer wall
    frac = lambda x: (x / lay.h + 0.5) % 1.0 - 0.5          # noqa: E731
    return [round(frac(lay.corner - a_mirror), 12), round(frac(lay.corner - c_mirror), 12)]


def _merge(base, extra):
    """base with extra's keys set on top (nested mappings merged)."""
    out = dict(base)
    for k, v in extra.items():
        out[k] = _merge(out.get(k, {}), v) if isinstance(v, dict) else v
    return out


# the C code's remaining differences, each as the keys that express it (solver/README.md, "Side by side with the C
# code"); "all" mirrors every one of them
VARIANTS = {
    "integrator": {"time": {"scheme": "euler"}},              # first order: forces at Xⁿ, markers moved with uⁿ⁺¹
    "rest_length": {"scene": {"spring_rest_length": "spacing"}},   # rest length ds on every link: its prestress
    "held_nodes": {"scene": {"fhn": {"ends": "held_node"}}},  # v = 0 held one node spacing outside the cable
    "end_targets": {"scene": {"flexible_held_start": 1}},     # its targets on its first two straight points
}
VARIANTS["all"] = functools.reduce(_merge, VARIANTS.values(), {})


def mirror_config(n, beats, frame_steps, variant=None, D=D_FHN):
    """The whole raw solver config of the mirror run: the C's D (or `D`), μ and dt at grid size n, `beats` beats,
    grid fields u, v and the markers every `frame_steps` steps (the C's frame interval, 2625 for 50 frames a
    beat), the scalar series (U*, occlusion) 25 times and the stations' FHN potential 5 times as often (when
    frame_steps divides). variant: None, or a name in VARIANTS whose keys are set on top."""
    if variant is not None and variant not in VARIANTS:
        raise ValueError(f"mirror variant {variant!r}: choose one of {', '.join(VARIANTS)}")
    lay = Layout(n)
    fs = int(frame_steps)
    scene = {"type": "racetrack", "D": float(D), **mirror_scene(n),
             "beats": {"min": max(1, math.ceil(beats - 1e-9)), "average": 1, "transient": 0},
             "v_every": fs // 5 if fs % 5 == 0 else fs}
    cfg = {"scene": scene, "grid": {"n": lay.n, "length": BOX, "layout": "collocated"},
           "fluid": {"rho": RHO, "mu": MU, "kernel": "cosine"},
           "time": {"dt": lay.dt, "t_end": beats / FREQUENCY},
           "output": {"every": fs // 25 if fs % 25 == 0 else fs, "fields": ["u", "v"], "fields_every": fs,
                      "markers": True, "markers_every": fs, "units": "SI"}}
    return _merge(cfg, VARIANTS[variant]) if variant else cfg
