# The Ciona model of Waldrop & Miller's C program (lwaldrop/pericardium, electro_heart_tube_peri_ciona.c) as a
# study of the same workflow rules, tables and report, in SI units (m, s, kg; per metre of depth):
#   snakemake --cores 2 -d results_ciona --configfile config/ciona.yaml
# The scene is analysis/ciona_model.mirror_scene(512): the C model as the C builds it at its own N = 512 (its
# stretching constant ks·ds², straight floor(Ltube/ds)·ds, pericardium floor(0.7 d/ds)·ds and FHN spacing
# 1000/Nact depend on its grid; tests/test_ciona_keys.py checks these numbers against that function). The sweep
# axes: Wo around the organism's 0.656 (μ = 2πfρ(d/2)²/Wo²: Wo = 0.656 is the C's μ = 1.002e-3 Pa s), D from
# 0.1 to 100 (the C: 100), stiffness 1. Its parameters against the C code's, and what still differs:
# solver/README.md, "Keys for the Ciona model of the C code" and "Side by side with the C code".
base:
  scene:
    type: racetrack
    frequency: 0.554                    # Hz
    diameter: 0.0006957                 # m
    inner_radius: 0.0017043             # R1 = R2 − d, R2 = 2.4 mm
    straight_length: 0.0078955078125    # floor(Ltube/ds)·ds at N = 512 (Ltube = 7.91 mm)
    flexible_spans_straight: true       # its muscles sit on the whole bottom straight
    pericardium_offset: 0.0004833984375 # floor(0.7 d/ds)·ds at N = 512
    spacing: 0.5                        # ds = h/2
    stretching_stiffness: 0.08815860255861283   # ks·ds² at N = 512 (ks = 4.108e8), N/m of depth
    bending_stiffness: 2.33795e-12      # EI
    target_stiffness: 4108488.6594      # kb = ks/100
    rigid_support: false                # its targets pull
    outer_stretching_factor: 1.0
    inner_stretching_factor: 4.0        # its inner wall: 4 ks
    rigid_loop_springs: 1.0             # springs along its whole loop
    axial_tether_stiffness: 4108488.6594   # it keeps the targets along the tube on the flexible straight
    muscle: {k_m: 4108488.6594, rest_length: 0.251, activation: point}   # ks/100 · max(v, 0)⁴, (1 − 0.749) d
    fhn:
      v_a: 0.01
      epsilon: 0.01
      gamma: 0.5
      stimulus: 0.75
      fhn_per_beat: 128.0
      stimulus_duration: 0.64           # FHpulse/200
      length: 1000.0
      excitable: [0.075, 0.85]
      pacemaker: [0.175, 0.225]
      ends: dirichlet
      dx: 1.8552875695732838            # 1000/Nact at N = 512
    beats: {min: 4, tol: 0.05, average: 2, transient: 1}
  grid: {n: 128, length: 0.015, layout: collocated}   # its square periodic box of 15 mm, collocated velocities
  fluid: {rho: 1025.0, kernel: cosine}
  time: {dt: auto, t_end: 14.440433212996389, checkpoint_every: 120.0}   # at most 8 beats (8/f s)
  output: {every: 10, units: SI}        # SI units in the files (UDUNITS strings, per metre of depth)
sweeps:
  ciona:
    D: [0.1, 1.0, 10.0, 100.0]
    Wo: [0.3, 0.656, 1.5]
    stiffness: [1.0]
overrides: []
statistics: {replicate_from_wo: 10.0}   # no point is replicated (all flows here are periodic)
fhn_waves: {D: [0.1, 1.0, 10.0, 100.0], beats: 1.0}
regime_map: {D: [0.1, 1.0, 10.0, 100.0], Wo: [0.656], stiffness: 1.0, electro_D: []}
figures:
  ustar_time_D: [0.1, 100.0]
  ustar_time_Wo: [0.3, 0.656, 1.5]
  ustar_diff_Wo: [0.656]
  ustar_diff_D: [0.1, 1.0, 10.0, 100.0]
  stiffness_Wo: 0.656
  beats_shown: 1
pictures:                               # the pump figures and movies: the C's D = 100 at Wo = 0.656
  D: [100.0]
  Wo: 0.656
  every: 295                            # about 40 frames a beat at the auto step of N = 128 (11 800 a beat)
  fields: [u, v, omega]
  keep_last: 1.8050541516245486         # one beat (1/f s)
convergence:                            # `snakemake convergence` (opt-in here; report.verification is off)
  cases: [{D: 100.0, Wo: 0.656}]
  n: [128, 192, 256]
  dt_factors: [1.0, 0.5]
  beats: 3
stability:
  stiffness: [1.0]
  Wo: [0.656]
  D: [100.0]
report: {verification: false}           # its convergence runs are opt-in here (`snakemake convergence`)
resolved:                               # `snakemake resolved` (opt-in): the square box, the Ciona sweep's points
  D: [0.1, 1.0, 10.0, 100.0]
  Wo: [0.3, 0.656, 1.5]
  n: [128, 192, 288]
  fine: [{D: 100.0, Wo: 0.656}]
  replicate: [{D: 100.0, Wo: 0.656}]
  stiffness_points: []
  stiffness_Wo: 0.656
  height: auto
  finer_t_end: 14.440433212996389
  square_check: []
