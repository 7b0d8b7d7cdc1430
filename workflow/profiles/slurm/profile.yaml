# Opt-in SLURM profile (needs `pip install -e .[slurm]`):
#   snakemake --workflow-profile workflow/profiles/slurm --configfile config/paper.yaml --jobs 200
executor: slurm
jobs: 200
latency-wait: 60
retries: 1
rerun-incomplete: true
printshellcmds: true
default-resources:
  slurm_partition: "standard"
  runtime: 60
  mem_mb: 2000
# bundle many short sweep runs into one allocation
# (a group job asks for all its members at once, e.g. simulate=4 -> 4 CPUs, 8000 MB; on nodes with fewer CPUs pass
#  --cores N so Snakemake runs the group in layers of N: the job otherwise stays PENDING, Reason=PartitionConfig)
# no cpus_per_task default: it would override each rule's threads (the local-cluster test checks this)
group-components:
  - "simulate=4"
  - "stability=20"
# the run rules' runtime and mem_mb come from the cost model (analysis/study/cost.py) in the rules themselves
set-resources:
  reduce: {runtime: 20, mem_mb: 8000}
