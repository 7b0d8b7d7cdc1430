# Paper-resolution study for a cluster (SLURM profile):
#   snakemake --workflow-profile workflow/profiles/slurm --configfile config/paper.yaml --jobs 200
# N = 512 puts 51 grid cells across the tube (the paper: d / dx = 42); runs until periodic (≤ 30 beats).
base:
  scene:
    type: racetrack
    muscle: {k_m: auto}
    beats: {min: 6, tol: 0.02, average: 3, transient: 2}
  grid: {n: 512, height: 0.625}     # the fitted box: 512 × 320 cells
  time: {dt: auto, t_end: 30.0, checkpoint_every: 600.0}
  output: {every: 40}
sweeps:
  wo_sweep:
    D: [0.1, 1.0, 10.0, 100.0]
    Wo: [0.1, 0.2, 0.3, 0.5, 0.8, 1.0, 2.0, 3.0, 5.0, 10.0, 20.0, 30.0]
    stiffness: [1.0]
  stiffness_sweep:
    D: [0.1, 0.25, 0.5, 0.75, 1.0]
    Wo: [1.0]
    stiffness: [0.1, 0.25, 0.5, 1.0, 2.0, 4.0, 10.0]
overrides: []
fhn_waves: {D: [0.1, 1.0, 10.0, 100.0], beats: 1.0}
figures:
  ustar_time_D: [0.1, 100.0]
  ustar_time_Wo: [0.1, 1.0, 10.0]
  ustar_diff_Wo: [0.1, 10.0]
  ustar_diff_D: [0.1, 1.0, 10.0, 100.0]
  stiffness_Wo: 1.0
  beats_shown: 1
convergence:
  cases: [{D: 100.0, Wo: 1.0}, {D: 0.1, Wo: 1.0}]
  n: [128, 256, 512, 1024]
  dt_factors: [1.0, 0.5, 0.25]
  beats: 3
  fhn_dx: [4.0, 2.0, 1.0, 0.5, 0.25, 0.125]
  fhn_dt: [0.1, 0.05, 0.025, 0.0125, 0.00625]
stability:
  stiffness: [1.0, 10.0, 100.0, 1000.0]
  Wo: [0.1, 30.0, 100.0]
  D: [0.1, 100.0, 1000.0]
  beats: 0.5
  bisection_steps: 6
  bisection_D: 100.0
  spacing: [0.25, 0.5, 1.0]
  membrane: {n: [128, 256], layout: [staggered, collocated]}
report: {verification: true}
