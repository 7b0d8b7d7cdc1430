#!/usr/bin/env bash
# Run the smoke study through the SLURM profile on a real single-node SLURM (slurmctld + slurmd + munged on this
# machine), check it against a local `--cores 2` run, then kill one sweep job with scancel and check the failure
# report and the rerun.  Every daemon it starts is stopped by pid on exit, also on failure.
#
#   tests/cluster/test-local-cluster.sh            # from the repository root, as root (apt-get installs slurm-wlm +
#                                                  # munge if they are missing)
#   tests/cluster/test-local-cluster.sh CMD ARGS   # only start the cluster, run CMD against it (SLURM_CONF exported),
#                                                  # stop it; exit status of CMD
# The profile under test is workflow/profiles/slurm (profile.yaml); this directory holds only the test tooling
# (this script, check_local_cluster.py, slurm.conf.in).
# Environment:
#   HEARTPUMP_CLUSTER_WORK=DIR   work directory (default: a new /tmp/heartpump-cluster.XXXXXX)
#   HEARTPUMP_CLUSTER_KEEP=1     keep the work directory also when everything passed (it is kept on failure)
#   HEARTPUMP_CLUSTER_STEPS="local cluster compare fault"   the steps to run (default: all four; "up" only
#                                starts the cluster and runs one trivial sbatch+srun job)
#   HEARTPUMP_CLUSTER_FAULT_T_END=T   t_end of the one long sweep run of the fault check (default 20, about 40 s
#                                of stepping at 0.5 ms/step; the smoke runs have 0.1)
# Exit status: 0 all checks passed, 1 a check failed, 77 SLURM/munge cannot be installed or started (a skip).
set -uo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/../.." && pwd)"
if [[ $# -gt 0 ]]; then STEPS="up"; else STEPS="${HEARTPUMP_CLUSTER_STEPS:-local cluster compare fault}"; fi
FAULT_T_END="${HEARTPUMP_CLUSTER_FAULT_T_END:-20}"
PARTITION=standard        # what workflow/profiles/slurm/profile.yaml asks for (default-resources.slurm_partition)
PY="${PYTHON:-python3}"
SMK=("$PY" -m snakemake)
CHECK=("$PY" "$HERE/check_local_cluster.py")
# the shared profile, plus what this cluster needs: squeue for job status (no slurmdbd, so no sacct), a short first
# status check and latency wait (one machine, no network file system), the SLURM logs of successful jobs kept as
# evidence, and --cores 2 so that Snakemake sizes group jobs (group-components simulate=4, stability=20) to fit
# one 2-CPU node: without it a group job asks for 4 CPUs and stays PENDING (Reason=PartitionConfig) for ever.
PROFILE_ARGS=(--workflow-profile "$REPO/workflow/profiles/slurm" --slurm-status-command squeue
              --slurm-init-seconds-before-status-checks 5 --slurm-keep-successful-logs --latency-wait 5 --cores 2)

T0=$(date +%s)
log() { printf '[%s +%4ss] %s\n' "$(date +%H:%M:%S)" "$(( $(date +%s) - T0 ))" "$*"; }
die() { log "FAIL: $*"; exit 1; }
skip() { log "SKIP: $*"; exit 77; }
has_step() { [[ " $STEPS " == *" $1 "* ]]; }

# ---------------------------------------------------------------------------------------------- packages
need=(munged mungekey slurmctld slurmd sbatch squeue scancel scontrol sinfo)
missing() { for c in "${need[@]}"; do command -v "$c" >/dev/null || { echo "$c"; return 0; }; done; return 1; }
if missing >/dev/null; then
    [[ $EUID -eq 0 ]] && command -v apt-get >/dev/null || skip "slurm-wlm/munge missing ($(missing)) and not root with apt-get"
    log "installing slurm-wlm munge (apt-get)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y --no-install-recommends slurm-wlm munge >/dev/null 2>&1 \
        || { apt-get update >/dev/null 2>&1 && apt-get install -y --no-install-recommends slurm-wlm munge >/dev/null 2>&1; } \
        || skip "apt-get install slurm-wlm munge failed"
    missing >/dev/null && skip "still missing after apt-get: $(missing)"
fi
[[ $EUID -eq 0 ]] || skip "the daemons run as root here (SlurmUser=root); run as root"
"$PY" -c "import snakemake_executor_plugin_slurm" 2>/dev/null || skip "snakemake-executor-plugin-slurm not installed (pip install -e .[slurm])"
log "slurm $(slurmctld -V 2>&1 | awk '{print $2}'), munge $(munged -V 2>&1 | awk '{print $1}' | sed 's/munge-//'), $("$PY" -m snakemake --version | head -1 | sed 's/^/snakemake /'), plugin $("$PY" -c 'import importlib.metadata as m; print(m.version("snakemake-executor-plugin-slurm"))')"

# ---------------------------------------------------------------------------------------------- work dir
if [[ -n "${HEARTPUMP_CLUSTER_WORK:-}" ]]; then W="$HEARTPUMP_CLUSTER_WORK"; mkdir -p "$W"; else W="$(mktemp -d /tmp/heartpump-cluster.XXXXXX)"; fi
W="$(cd "$W" && pwd)"
chmod 755 "$W"
mkdir -p "$W/munge" "$W/slurm/state" "$W/slurm/spool"
chmod 700 "$W/munge"
log "work directory $W"

# ---------------------------------------------------------------------------------------------- cleanup
PIDS=()            # "name:pid", stopped in reverse order
STEPD_BEFORE=" $(pgrep -x slurmstepd | tr '\n' ' ') "
SMK_BG=""
cleanup() {
    local rc=$?
    trap - EXIT INT TERM
    if [[ -n "$SMK_BG" ]] && kill -0 "$SMK_BG" 2>/dev/null; then   # Snakemake waits for its SLURM jobs on TERM
        kill -TERM "$SMK_BG"
        for _ in $(seq 30); do kill -0 "$SMK_BG" 2>/dev/null || break; sleep 1; done
        kill -0 "$SMK_BG" 2>/dev/null && kill -KILL "$SMK_BG"
        wait "$SMK_BG" 2>/dev/null
    fi
    if [[ ${#PIDS[@]} -gt 0 ]]; then
        # cancel whatever is still queued/running on *this* cluster (SLURM_CONF points at it)
        if scontrol ping >/dev/null 2>&1; then
            scancel --full --quiet --user="$(id -un)" 2>/dev/null
            for _ in $(seq 30); do [[ -z "$(squeue -h -t PD,R,CG 2>/dev/null)" ]] && break; sleep 1; done
        fi
        local i name pid
        for (( i=${#PIDS[@]}-1; i>=0; i-- )); do
            name="${PIDS[i]%%:*}"; pid="${PIDS[i]##*:}"
            if kill -0 "$pid" 2>/dev/null; then
                kill -TERM "$pid"
                for _ in $(seq 20); do kill -0 "$pid" 2>/dev/null || break; sleep 0.5; done
                kill -0 "$pid" 2>/dev/null && kill -KILL "$pid"
                wait "$pid" 2>/dev/null
                log "stopped $name (pid $pid)"
            fi
        done
        # job-step daemons this run started can outlive slurmd by a moment: give them 10 s, then kill the new
        # pids (only those, one by one)
        for _ in $(seq 20); do
            local left=""
            for pid in $(pgrep -x slurmstepd); do [[ "$STEPD_BEFORE" == *" $pid "* ]] || left+=" $pid"; done
            [[ -z "$left" ]] && break; sleep 0.5
        done
        for pid in $(pgrep -x slurmstepd); do
            [[ "$STEPD_BEFORE" == *" $pid "* ]] || { kill -KILL "$pid" 2>/dev/null && log "killed leftover slurmstepd $pid"; }
        done
    fi
    [[ -n "${RM_RUN_MUNGE:-}" ]] && rm -rf /run/munge
    [[ -n "${RM_RUN_SLURM:-}" ]] && rm -rf /run/slurm
    if [[ $rc -eq 0 && "${HEARTPUMP_CLUSTER_KEEP:-0}" != 1 && -z "${HEARTPUMP_CLUSTER_WORK:-}" ]]; then
        rm -rf "$W"
    else
        log "work directory kept: $W"
    fi
    log "exit $rc after $(( $(date +%s) - T0 )) s"
    exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# ---------------------------------------------------------------------------------------------- daemons
free_port() {   # first port >= $1 nobody listens on
    local p=$1
    while ss -Htln "sport = :$p" 2>/dev/null | grep -q .; do p=$((p + 1)); done
    echo "$p"
}
start_cluster() {
    local host cpus mem_mb margin ctld_port slurmd_port
    host="$(hostname -s)"
    cpus=$(( $(nproc) < 2 ? $(nproc) : 2 ))
    mem_mb=$(( $(awk '/^MemTotal/ {print $2}' /proc/meminfo) / 1024 ))
    margin=$(( mem_mb / 10 > 2048 ? mem_mb / 10 : 2048 ))
    mem_mb=$(( mem_mb - margin ))
    ctld_port=$(free_port 16817); slurmd_port=$(free_port $((ctld_port + 1)))
    sed -e "s|@WORK@|$W|g" -e "s|@HOST@|$host|g" -e "s|@CPUS@|$cpus|g" -e "s|@MEM_MB@|$mem_mb|g" \
        -e "s|@PARTITION@|$PARTITION|g" -e "s|@CTLD_PORT@|$ctld_port|g" -e "s|@SLURMD_PORT@|$slurmd_port|g" \
        "$HERE/slurm.conf.in" > "$W/slurm/slurm.conf"
    export SLURM_CONF="$W/slurm/slurm.conf"
    log "slurm.conf: node $host, $cpus CPUs, RealMemory $mem_mb MB, partition $PARTITION, ports $ctld_port/$slurmd_port"

    # munge: slurmd in configless mode authenticates before it has a slurm.conf, so munged must listen on the
    # default socket.  A munged already running there is used as it is; otherwise one is started with a private key.
    MUNGE_SOCKET=/run/munge/munge.socket.2
    if munge -n -S "$MUNGE_SOCKET" 2>/dev/null | unmunge -S "$MUNGE_SOCKET" >/dev/null 2>&1; then
        log "using the munged already running on $MUNGE_SOCKET"
    else
        [[ -e "$MUNGE_SOCKET" ]] && skip "$MUNGE_SOCKET exists but does not answer"
        [[ -d /run/munge ]] || { mkdir -p /run/munge && chmod 755 /run/munge && RM_RUN_MUNGE=1; }
        dd if=/dev/urandom of="$W/munge/munge.key" bs=1024 count=1 status=none && chmod 600 "$W/munge/munge.key"
        munged --foreground --force --socket="$MUNGE_SOCKET" --key-file="$W/munge/munge.key" \
            --pid-file="$W/munge/munged.pid" --log-file="$W/munge/munged.log" --seed-file="$W/munge/munge.seed" \
            >"$W/munge/munged.out" 2>&1 &
        PIDS+=("munged:$!")
        for _ in $(seq 50); do [[ -S "$MUNGE_SOCKET" ]] && break; sleep 0.2; done
        munge -n -S "$MUNGE_SOCKET" | unmunge -S "$MUNGE_SOCKET" >/dev/null 2>&1 \
            || skip "munged did not start: $(tail -3 "$W/munge/munged.log" "$W/munge/munged.out" 2>/dev/null)"
    fi

    [[ -e /run/slurm ]] || RM_RUN_SLURM=1      # slurmd (configless) links its config cache to /run/slurm/conf
    slurmctld -D -i -f "$SLURM_CONF" >"$W/slurm/slurmctld.out" 2>&1 &
    PIDS+=("slurmctld:$!")
    for _ in $(seq 60); do scontrol ping >/dev/null 2>&1 && break; sleep 0.5; done
    scontrol ping >/dev/null 2>&1 || skip "slurmctld did not start: $(tail -5 "$W/slurm/slurmctld.log" "$W/slurm/slurmctld.out" 2>/dev/null)"

    slurmd -D --conf-server "127.0.0.1:$ctld_port" -N "$host" >"$W/slurm/slurmd.out" 2>&1 &
    PIDS+=("slurmd:$!")
    local state=""
    for _ in $(seq 60); do
        state="$(sinfo -h -N -o %t 2>/dev/null | head -1)"; [[ "$state" == idle ]] && break; sleep 1
    done
    [[ "$state" == idle ]] || skip "node not idle (state '$state'): $(tail -5 "$W/slurm/slurmd.log" "$W/slurm/slurmd.out" 2>/dev/null)"
    local out
    out="$(sbatch --wait -p "$PARTITION" -t 1 --mem 100 -o "$W/slurm/hello.%j.out" --wrap 'srun -n1 hostname' 2>&1)" \
        || skip "a trivial sbatch+srun job failed: $out"
    log "cluster up: $(sinfo -h -o '%P %a %D %c CPUs %m MB %t') ; trivial sbatch+srun job ok ($out)"
}

# ---------------------------------------------------------------------------------------------- steps
if [[ $# -gt 0 ]]; then
    start_cluster
    log "running: $*"
    "$@"; rc=$?
    log "command exited $rc"
    exit $rc
fi

cd "$REPO" || die "no repository at $REPO"
SMOKE=(--configfile "$REPO/config/smoke.yaml" --replace-workflow-config)
STATUS=0

if has_step local; then
    log "local reference: snakemake --cores 2 (smoke) in $W/local"
    t=$(date +%s)
    "${SMK[@]}" --cores 2 -d "$W/local" "${SMOKE[@]}" >"$W/local.log" 2>&1 || die "local smoke run failed, see $W/local.log"
    log "local reference done in $(( $(date +%s) - t )) s"
fi

if has_step up || has_step cluster || has_step fault; then start_cluster; fi

if has_step cluster; then
    log "cluster: snakemake --workflow-profile workflow/profiles/slurm (smoke) in $W/cluster"
    t=$(date +%s)
    first_job=$(( $(scontrol show config | awk '/^NEXT_JOB_ID/ {print $3}') ))
    "${SMK[@]}" "${PROFILE_ARGS[@]}" -d "$W/cluster" "${SMOKE[@]}" >"$W/cluster.log" 2>&1 \
        || die "cluster smoke run failed, see $W/cluster.log (slurm logs: $W/cluster/.snakemake/slurm_logs)"
    log "cluster run done in $(( $(date +%s) - t )) s"
    scontrol show job -o >"$W/cluster.scontrol.txt" 2>&1
    "${CHECK[@]}" jobs --workdir "$W/cluster" --log "$W/cluster.log" --scontrol "$W/cluster.scontrol.txt" \
        --jobcomp "$W/slurm/jobcomp.txt" --first-job "$first_job" || STATUS=1
fi

if has_step compare; then
    [[ -d "$W/local/results" && -d "$W/cluster/results" ]] || die "compare needs the local and cluster steps"
    "${CHECK[@]}" compare "$W/local" "$W/cluster" || STATUS=1
fi

if has_step fault; then
    # the smoke study with one sweep run (D 100, Wo 1, stiffness 1: check_local_cluster.FAULT_POINT) made longer and
    # checkpointing every 3 s, and the convergence runs at n = 64 given threads 2 (a threaded rule whose CPUs must
    # reach sbatch)
    "${CHECK[@]}" fault-config "$REPO/config/smoke.yaml" "$W/fault.yaml" "$FAULT_T_END" || die "could not write $W/fault.yaml"
    FW="$W/fault"
    LONG="D~100.0_Wo~1.0_stiffness~1.0"
    FAULT=(--configfile "$W/fault.yaml" --replace-workflow-config results/tables/mean_velocity.csv
           results/convergence/runs/D~100.0_Wo~1.0_n~64_dts~1.0.nc results/convergence/runs/D~100.0_Wo~1.0_n~64_dts~0.5.nc)
    log "fault: sweep + reduce (+ 2 threads-2 convergence runs) with $LONG at t_end $FAULT_T_END; scancel it mid-run on each attempt (profile retries: 1)"
    t=$(date +%s)
    "${SMK[@]}" "${PROFILE_ARGS[@]}" -d "$FW" "${FAULT[@]}" >"$W/fault.log" 2>&1 &
    SMK_BG=$!
    cancelled=()
    # the SLURM job of the long run: a running job whose SLURM log names its output; cancel it once the run has
    # written a checkpoint (so it is really mid-run), on the first attempt and again on the retry
    deadline=$(( $(date +%s) + 900 ))
    while kill -0 "$SMK_BG" 2>/dev/null && [[ ${#cancelled[@]} -lt 2 && $(date +%s) -lt $deadline ]]; do
        sleep 2
        for jid in $(squeue -h -t R -o %i 2>/dev/null); do
            [[ " ${cancelled[*]-} " != *" $jid "* ]] || continue
            out="$(scontrol show job -o "$jid" 2>/dev/null | grep -o 'StdOut=[^ ]*' | cut -d= -f2)"
            [[ -f "$out" ]] || continue
            grep -q "results/runs/$LONG.nc" "$out" 2>/dev/null || continue   # the base run, not a variant's
            grep -q "checkpoint at step" "$FW/results/logs/simulate/$LONG.log" 2>/dev/null || continue
            # only a checkpoint written by this attempt counts
            [[ -n "$(find "$FW/results/runs" -maxdepth 1 -name "$LONG.nc.ckpt.npz" -newer "$out" 2>/dev/null)" ]] || continue
            scancel "$jid" && cancelled+=("$jid") && log "scancel $jid (attempt ${#cancelled[@]}: $(grep -c 'checkpoint at step' "$FW/results/logs/simulate/$LONG.log") checkpoint(s) in the run log)"
        done
    done
    wait "$SMK_BG"; frc=$?; SMK_BG=""
    log "fault run exited $frc after $(( $(date +%s) - t )) s; cancelled SLURM jobs: ${cancelled[*]-none}"
    scontrol show job -o >"$W/fault.scontrol.txt" 2>&1
    "${CHECK[@]}" fault --workdir "$FW" --log "$W/fault.log" --rc "$frc" --long "$LONG" --scontrol "$W/fault.scontrol.txt" \
        --cancelled "${cancelled[@]-}" || STATUS=1

    log "fault: rerun (same command)"
    t=$(date +%s)
    "${SMK[@]}" "${PROFILE_ARGS[@]}" -d "$FW" "${FAULT[@]}" >"$W/rerun.log" 2>&1; rrc=$?
    log "rerun exited $rrc after $(( $(date +%s) - t )) s"
    scontrol show job -o >"$W/rerun.scontrol.txt" 2>&1
    "${CHECK[@]}" rerun --workdir "$FW" --log "$W/rerun.log" --fault-log "$W/fault.log" --rc "$rrc" --long "$LONG" \
        --scontrol "$W/rerun.scontrol.txt" --reference "$W/local" --config "$W/fault.yaml" \
        --reference-config "$REPO/config/smoke.yaml" || STATUS=1
fi

[[ $STATUS -eq 0 ]] && log "ALL CHECKS PASSED" || log "SOME CHECKS FAILED"
exit $STATUS
