# Default study: the paper's sweeps at the default resolution (N = 128), sized to finish within about an
# hour on a 2-core machine with `snakemake --cores 2`. Every key is described in config/README.md and in
# analysis/study/plan.py (the study keys) and the solver schema.

# Base racetrack configuration shared by every sweep point (any solver key; validated by the solver).
base:
  scene:
    type: racetrack
    muscle: {k_m: auto}
    beats: {min: 4, tol: 0.05, average: 2, transient: 1}
  grid: {n: 128, height: 0.625}     # the fitted box: 128 × 80 cells (the racetrack spans 0.8 × 0.45; 0.175 to its
                                    # periodic image in y); measured against the square box: analysis/README.md
  time: {dt: auto, t_end: 21.0, checkpoint_every: 120.0}   # t_end = the maximum number of beats (a run that
                                  # is not periodic by then gets a batch-means interval over its last 20 beats)
  output: {every: 10}

# Named sweeps: each is the product of its lists; the union is simulated once per unique point.
sweeps:
  wo_sweep:                       # U* against Wo, and the U*(t) figures
    D: [0.1, 1.0, 10.0, 100.0]
    Wo: [0.1, 0.3, 0.8, 1.0, 3.0, 10.0, 30.0]
    stiffness: [1.0]
  stiffness_sweep:                # U* against the stiffness multiplier in the suction-like regime
    D: [0.1, 0.25, 0.5, 0.75, 1.0]
    Wo: [1.0]
    stiffness: [0.25, 0.5, 1.0, 2.0, 4.0]
  fixed_occlusion:                # the stiffness sweep unconfounded: k_m ∝ stiffness (same static occlusion)
    D: [0.1, 1.0]
    Wo: [1.0]
    stiffness: [0.25, 0.5, 2.0, 4.0]
    set: {scene.muscle.stiffness_exponent: 1.0}
  pacemaker_only:                 # stimulus against wave: only the pacemaker-region muscles contract
    D: [0.1, 1.0, 10.0, 100.0]
    Wo: [1.0]
    stiffness: [1.0]
    set: {scene.muscle.region: pacemaker}

# Per-point overrides of any base key: `match` selects points (all given axes equal), `set` overrides.
# Wo >= 10 flows are not periodic: always 21 beats and a batch-means interval over the last 20.
overrides:
  - {match: {Wo: 10.0}, set: {scene.beats.min: 21, scene.beats.statistics: batch}}
  - {match: {Wo: 30.0}, set: {scene.beats.min: 21, scene.beats.statistics: batch}}

# Statistics where the flow is not periodic: a second realisation (perturbed initial wall) of every point
# with Wo >= replicate_from_wo; the two must agree within their 95 % intervals to count as reproducible.
statistics:
  replicate_from_wo: 10.0
  perturbation: {amplitude: 0.1, seed: 1}   # wall displacement, grid cells

# The bifurcation map (`snakemake regime_map`, its own target): D on a log grid, 4 points per decade.
regime_map:
  D: [0.1, 0.178, 0.316, 0.562, 1.0, 1.78, 3.16, 5.62, 10.0, 17.8, 31.6, 56.2, 100.0, 178.0, 316.0, 562.0, 1000.0]
  Wo: [0.3, 1.0, 3.0]
  stiffness: 1.0
  electro_D: [0.133, 0.237, 0.422, 0.75, 1.33, 2.37, 4.22, 7.5, 13.3, 23.7, 42.2, 75.0, 133.0, 237.0, 422.0, 750.0]

# The FHN travelling-wave figure (fhn_cable scene: no fluid, no structure).
fhn_waves:
  D: [0.1, 1.0, 10.0, 100.0]
  beats: 1.0

# Which runs the time-series figures show.
figures:
  ustar_time_D: [0.1, 100.0]          # one figure per D, lines for ustar_time_Wo
  ustar_time_Wo: [0.1, 1.0, 10.0]
  ustar_diff_Wo: [0.1, 10.0]          # one figure per Wo, lines for ustar_diff_D
  ustar_diff_D: [0.1, 1.0, 10.0, 100.0]
  stiffness_Wo: 1.0
  beats_shown: 1                      # beats in the zoomed inset (the U*(t) figures show the whole run)

# Error against run time (`snakemake convergence`).
convergence:
  cases:                              # reference cases (default stiffness); per case n, dt_factors, beats
    - {D: 100.0, Wo: 1.0}
    - {D: 0.1, Wo: 1.0}
    - {D: 100.0, Wo: 3.0}             # the periodic Wo = 3 rows get their own case (else Wo = 10 bounds them)
    - {D: 0.1, Wo: 3.0}
    - {D: 100.0, Wo: 10.0, n: [128, 256], dt_factors: [1.0], beats: 21, statistics: batch}
  n: [64, 128, 256]
  dt_factors: [1.0, 0.5, 0.25]        # × the auto step, at the default N
  beats: 3                            # fixed beat count for every refinement run
  threads_from_n: 512                 # 2 threads buy nothing at N = 256 (ab3): one core per run below 512
  fhn_dx: [4.0, 2.0, 1.0, 0.5, 0.25]  # FHN cable refinement (D = 100 and D = 1, FHN length units)
  fhn_dt: [0.1, 0.05, 0.025, 0.0125]  # FHN step (FHN time units)

# Stability on stiff and extreme cases (`snakemake stability`).
stability:
  stiffness: [1.0, 10.0, 100.0, 1000.0]
  Wo: [0.1, 30.0, 100.0]
  D: [0.1, 100.0, 1000.0]
  beats: 0.25                         # simulated beats per probe
  bisection_steps: 5                  # bisection iterations for the largest stable fixed dt
  bisection_D: 100.0
  spacing: [0.25, 0.5, 1.0]           # extra bisections at stiffness 1 (Lagrangian spacing / h)
  membrane: {n: [64, 128], layout: [staggered, collocated]}   # the rubber-band membrane

# The resolved tier (`snakemake resolved`, opt-in; analysis/study/tier_runs.py): every point on the grid ladder n with the
# study's own beat rule; the N = 128 rung is the default study's run itself. Unlisted keys: their defaults
# (config/README.md).
resolved:
  # four levels for every point: the least-squares error holds the limit in >= 98 % of synthetic 4-level ladders,
  # while 3 levels cannot see a ladder that turns (analysis/README.md, coverage). The ladder the coverage bench and
  # the budget chose (python -m analysis.study.ladder; analysis/README.md, "Which ladder"), priced at the cost
  # model's bias measured per grid size on a clean-clone tier: one sub-grid offset per level; more offsets at
  # N = 128 (4/2/1/1) narrow the error but cost 2.87 h, over the 2.5 h budget.
  n: [128, 168, 216, 288]
  offsets: [1, 1, 1, 1]
  fine: []                            # no rung beyond the ladder
  stiffness_points:                   # the d-claims: D = 0.1, 1 at s = 2, 4 in the base and fixed-occlusion sweeps
    - {D: 0.1, stiffness: 2.0, variant: base}
    - {D: 0.1, stiffness: 4.0, variant: base}
    - {D: 1.0, stiffness: 2.0, variant: base}
    - {D: 1.0, stiffness: 4.0, variant: base}
    - {D: 0.1, stiffness: 2.0, variant: fixed_occlusion}
    - {D: 0.1, stiffness: 4.0, variant: fixed_occlusion}
    - {D: 1.0, stiffness: 2.0, variant: fixed_occlusion}
    - {D: 1.0, stiffness: 4.0, variant: fixed_occlusion}
  square_check: [{D: 100.0, Wo: 1.0}, {D: 0.1, Wo: 3.0}, {D: 100.0, Wo: 10.0}]   # fitted vs square box, N = 128
  replicate: []                       # none: the D = 100 replicates at N = 432 measured 1.02 core-h, over the
                                      # 2.5 h budget (workflow/README.md); the report prices each fine point's one
