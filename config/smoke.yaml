# CI smoke study: a tiny coarse grid, a fraction of a beat, every rule exercised. Use with
#   snakemake --cores 2 -d TMPDIR --configfile config/smoke.yaml
base:
  scene:
    type: racetrack
    beats: {min: 1, average: 1, transient: 0}
  grid: {n: 64}
  time: {dt: auto, t_end: 0.1}
  output: {every: 10}
sweeps:
  wo_sweep: {D: [0.1, 100.0], Wo: [0.1, 1.0, 10.0], stiffness: [1.0]}
  stiffness_sweep: {D: [0.1], Wo: [1.0], stiffness: [0.5, 1.0]}
  fixed_occlusion: {D: [0.1], Wo: [1.0], stiffness: [0.5], set: {scene.muscle.stiffness_exponent: 1.0}}
  pacemaker_only: {D: [100.0], Wo: [1.0], stiffness: [1.0], set: {scene.muscle.region: pacemaker}}
overrides:
  - {match: {Wo: 10.0}, set: {output.every: 5, scene.beats.statistics: batch}}
statistics: {replicate_from_wo: 10.0, perturbation: {amplitude: 0.1, seed: 1}}
fhn_waves: {D: [0.1, 100.0], beats: 0.2}
regime_map: {D: [1.0, 10.0, 100.0], Wo: [1.0], stiffness: 1.0, electro_D: [3.16]}
figures:
  ustar_time_D: [0.1, 100.0]
  ustar_time_Wo: [0.1, 1.0, 10.0]
  ustar_diff_Wo: [0.1, 10.0]
  ustar_diff_D: [0.1, 100.0]
  stiffness_Wo: 1.0
  beats_shown: 1
convergence:
  cases: [{D: 100.0, Wo: 1.0}, {D: 100.0, Wo: 10.0, n: [48, 64], dt_factors: [1.0], beats: 0.05, statistics: batch}]
  n: [48, 64]
  dt_factors: [1.0, 0.5]
  beats: 0.05
  fhn_dx: [2.0, 1.0]
  fhn_dt: [0.05, 0.025]
stability:                      # two cases: one runs, one (Wo = 2000 > 1000) must be refused cleanly
  stiffness: [1.0]
  Wo: [1.0, 2000.0]
  D: [100.0]
  beats: 0.02
  bisection_steps: 1
  bisection_D: 100.0
  membrane: {n: [32], layout: [staggered]}
report: {verification: true}
resolved:                       # the resolved tier on a tiny ladder: the default rung is the study's own run
  D: [0.1, 100.0]
  Wo: [1.0]
  n: [64, 96]
  offsets: [2, 1]               # two sub-grid positions at N = 64, one above
  fine: [{D: 100.0, Wo: 1.0}]
  replicate: [{D: 100.0, Wo: 1.0}]
  stiffness_points: [{D: 0.1, stiffness: 0.5, variant: fixed_occlusion}]
  height: auto                  # the study's own box: the N = 64 rung is the default study's file
  finer_t_end: 0.1              # as short as the default rung
  square_check: [{D: 100.0, Wo: 10.0}]
