#!/usr/bin/env bash
# Renders one image on a single-node Slurm cluster on this machine, the way docs/cluster.md
# describes, and checks it against the same image rendered without Slurm.
#
#   bash scripts/slurm-demo.sh            # the demo; the cluster is left running
#   bash scripts/slurm-demo.sh --cluster  # only set up the cluster and run a `hostname` array
#   bash scripts/slurm-demo.sh --stop     # stop slurmd, slurmctld and munged
#
# In order, idempotently (a second run reuses what the first one set up):
#  1. installs Debian's slurm-wlm and munge with apt-get, if slurmctld is missing;
#  2. creates a munge key if there is none and starts munged;
#  3. writes /etc/slurm/slurm.conf for one node, this host (CPUs from nproc), starts
#     slurmctld and slurmd as daemons (no systemd) and waits for the node to be idle;
#  4. builds weft (cargo build --release --locked -p weft-cli; CARGO_TARGET_DIR is honoured);
#  5. submits a job array of N tiles (`weft render SCENE --tile I/N`) and a merge job
#     (`weft merge`, --dependency=afterok on the array), and waits for both;
#  6. renders the same image on this machine without Slurm and compares the two EXRs with
#     cmp. Prints PASS or FAIL with the times taken; exits 1 on FAIL.
# With INTERRUPT=1, step 5 also sends SIGTERM to every running tile (as a preemption or the
# end of a time limit would): weft checkpoints and exits 0, the batch script requeues the
# task, and the task resumes from its checkpoint; the merged image must still be identical.
#
# Not run in CI: it needs root, apt-get and long-running daemons. Debian 12, as root.
# Duration on this machine (2 cores, shared with other builds), measured: apt-get 7 s on
# the first run; building weft-cli from an empty target directory 248 s, 0.2 s after that;
# then the 4 tiles and the merge 16 s and the single-machine render 14-20 s. A whole run
# once weft is built: 33-37 s. INTERRUPT=1: about 3 minutes (Slurm holds each requeued task
# for about 150 s before it may start again).
#
# Settings (environment): N=4 tiles, SCENE=scenes/cornell-box.xml, SPP=128,
# RESOLUTION=256x256, SEED=0, DEMO_DIR=/tmp/weft-slurm-demo (job scripts, parts, logs),
# TIMEOUT=600 seconds for the jobs, INTERRUPT=0, WEFT=path of a weft binary to use instead
# of building one.
#
# Problems met while setting this up on Debian 12 (Slurm 22.05, munge 0.5.15), and fixes:
#  - PID 1 is not systemd here (a VM/container init), and the image's /usr/sbin/policy-rc.d
#    exits 101, so apt-get installs the packages but starts no daemon: we start munged,
#    slurmctld and slurmd ourselves and stop them by the pids in their pid files.
#  - /run/munge does not exist without systemd (munge.service's RuntimeDirectory makes it):
#    munged fails to create its socket. We create it, owned by munge, mode 0755.
#  - munged must run as the munge user (it owns /etc/munge/munge.key): runuser -u munge.
#  - sacct answers "Slurm accounting storage is disabled" without slurmdbd (a database we
#    do not want here), so job states are read from `scontrol show job`; MinJobAge=3600
#    keeps finished jobs visible to it for an hour.
#  - A merge job whose array failed stays PENDING (Reason=DependencyNeverSatisfied) for ever
#    unless slurm.conf has DependencyParameters=kill_invalid_depend (then Slurm cancelled it
#    within 20 s here). Under SchedulerParameters, where older guides put it, 22.05 ignores
#    it silently. The wait loop also looks for that reason itself.
#  - `sbatch --signal=TERM@120` signals job steps (srun) only: a program started directly by
#    the batch script got nothing before the time limit. `--signal=B:TERM@120` signals the
#    batch shell only, and bash runs a trap only after its foreground child exits. So the
#    batch script starts weft in the background and forwards SIGTERM to it (tested here:
#    the signal arrives, weft checkpoints and exits 0, the job ends COMPLETED).
#  - A tile stopped by SIGTERM exits 0, so the task ends COMPLETED and afterok would start
#    the merge on an unfinished tile. The batch script requeues the task when the
#    checkpoint is still there (weft removes it when the spp target is reached).
#  - `scontrol requeue $SLURM_JOB_ID` in an array task whose job id equals the array's id
#    requeued the whole array, finished tasks included. Use ARRAYID_TASKID.
#  - slurmctld's pid file can outlive the daemon (seen after a kill), and Debian's slurmctld
#    prerm then runs scancel, fails, and `apt-get remove` stops halfway: --stop removes
#    the pid files of what it stopped.
#  - A requeued job is held (Reason=BeginTime) for about 120 s before it runs again.
#  - `scancel --batch --signal=TERM` on a tile that started a second or two earlier: the
#    signal was delivered, yet scancel got "Job can not be altered now, try again later" and
#    kept retrying for minutes while the task was requeued. INTERRUPT=1 bounds it.
#  - weft caught SIGTERM only once the scene was loaded: a SIGTERM before that killed it with
#    status 143 and no checkpoint (seen 10 ms after start). weft now catches it before
#    loading, which leaves only its first milliseconds; the batch script requeues on 143.
#  - Harmless slurmd log lines: "mpi/pmix: can not load PMIx library" (no libpmix; no MPI
#    used) and "Node reconfigured socket/core boundaries" (CPUs= only, no socket layout).
#  - RealMemory must not exceed what slurmd sees or the node is drained. Taken from
#    MemAvailable it could differ between runs (other builds share this machine), which
#    rewrites slurm.conf and restarts the daemons; so it is 90% of MemTotal in whole GiB.
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
N=${N:-4}
SCENE=${SCENE:-scenes/cornell-box.xml}
SPP=${SPP:-128}
RESOLUTION=${RESOLUTION:-256x256}
SEED=${SEED:-0}
DEMO_DIR=${DEMO_DIR:-/tmp/weft-slurm-demo}
TIMEOUT=${TIMEOUT:-600}
INTERRUPT=${INTERRUPT:-0}
case $SCENE in /*) scene=$SCENE ;; *) scene=$repo/$SCENE ;; esac
target_dir=${CARGO_TARGET_DIR:-$repo/target}
weft=${WEFT:-$target_dir/release/weft}
# The jobs run in other directories: a relative WEFT, CARGO_TARGET_DIR or DEMO_DIR means
# relative to where the script was started, so make them absolute now.
absolute() { case $1 in /*) printf '%s' "$1" ;; *) printf '%s/%s' "$PWD" "$1" ;; esac; }
target_dir=$(absolute "$target_dir")
weft=$(absolute "$weft")
DEMO_DIR=$(absolute "$DEMO_DIR")

conf=/etc/slurm/slurm.conf
marker="# Written by weft's scripts/slurm-demo.sh"
host=$(hostname -s)

log() { printf '[slurm-demo %s] %s\n' "$(date -u +%H:%M:%S)" "$*"; }
die() { printf '[slurm-demo] error: %s\n' "$*" >&2; exit 1; }
now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", b - a }'; }

# Sends SIGTERM to the process in a pid file and waits for it to go.
stop_pidfile() {
    local name=$1 file=$2 pid
    [ -f "$file" ] || return 0
    pid=$(cat "$file")
    if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then
        log "stopping $name (pid $pid)"
        kill "$pid"
        for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
    fi
    rm -f "$file"
}

stop_cluster() {
    stop_pidfile slurmd /run/slurmd.pid
    stop_pidfile slurmctld /run/slurmctld.pid
    stop_pidfile munged /run/munge/munged.pid
}

running() { [ -f "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null; }

install_packages() {
    if command -v slurmctld >/dev/null && command -v slurmd >/dev/null \
        && command -v sbatch >/dev/null && command -v munged >/dev/null; then
        return
    fi
    log "installing slurm-wlm and munge (apt-get)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q
    apt-get install -y -q --no-install-recommends slurm-wlm munge
}

start_munge() {
    if [ ! -s /etc/munge/munge.key ]; then
        log "creating /etc/munge/munge.key"
        mungekey --create --keyfile=/etc/munge/munge.key
    fi
    chown munge:munge /etc/munge/munge.key
    chmod 0600 /etc/munge/munge.key
    mkdir -p /run/munge
    chown munge:munge /run/munge
    chmod 0755 /run/munge
    if running /run/munge/munged.pid && munge -n | unmunge >/dev/null 2>&1; then
        return
    fi
    log "starting munged"
    runuser -u munge -- /usr/sbin/munged   # daemonizes; log in /var/log/munge/munged.log
    munge -n | unmunge >/dev/null || die "munge does not work: see /var/log/munge/munged.log"
}

write_conf() {
    local cpus mem new
    cpus=$(nproc)
    # RealMemory in MB: 90% of the total, in whole GiB, so a bit below what `free` shows
    # as free on an idle machine, and the same on every run (see the notes above).
    mem=$(awk '/^MemTotal:/ { g = int($2 * 0.9 / 1048576); if (g < 1) g = 1; print g * 1024 }' /proc/meminfo)
    new=$(mktemp)
    cat >"$new" <<EOF
$marker: a one-node cluster on this host.
ClusterName=weftdemo
SlurmctldHost=$host(127.0.0.1)
SlurmUser=slurm
AuthType=auth/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
DependencyParameters=kill_invalid_depend
MpiDefault=none
ReturnToService=2
MinJobAge=3600
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
    if [ -f "$conf" ] && ! grep -qF "$marker" "$conf"; then
        rm -f "$new"
        die "$conf exists and was not written by this script; not touching it"
    fi
    if [ -f "$conf" ] && cmp -s "$new" "$conf"; then
        rm -f "$new"
        return 1  # unchanged
    fi
    log "writing $conf ($cpus CPUs, RealMemory=$mem MB)"
    mkdir -p /etc/slurm
    install -m 0644 "$new" "$conf"
    rm -f "$new"
    return 0
}

start_slurm() {
    mkdir -p /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
    chown slurm:slurm /var/spool/slurmctld /var/log/slurm
    if write_conf; then
        # A changed node line needs both daemons restarted, not just `scontrol reconfigure`.
        stop_pidfile slurmd /run/slurmd.pid
        stop_pidfile slurmctld /run/slurmctld.pid
    fi
    if ! running /run/slurmctld.pid; then
        log "starting slurmctld"
        slurmctld   # daemonizes; log in /var/log/slurm/slurmctld.log
    fi
    if ! running /run/slurmd.pid; then
        log "starting slurmd"
        slurmd      # daemonizes; log in /var/log/slurm/slurmd.log
    fi
    log "waiting for node $host to be idle"
    local state=""
    for _ in $(seq 60); do
        state=$(sinfo -h -n "$host" -o %T 2>/dev/null || true)
        case $state in
            idle) log "node $host is idle"; return ;;
            mixed|allocated) log "node $host is up (busy with other jobs)"; return ;;
            down*|drain*|fail*)
                # e.g. after slurmd was restarted while jobs ran, or an old RealMemory.
                scontrol update NodeName="$host" State=RESUME 2>/dev/null || true ;;
        esac
        sleep 1
    done
    sinfo -N -l || true
    tail -n 20 /var/log/slurm/slurmctld.log /var/log/slurm/slurmd.log || true
    die "node $host is not idle after 60 s (state '${state:-none}'); logs above"
}

# Prints the job's output files (on failure).
show_logs() {
    local f
    for f in "$DEMO_DIR"/logs/*; do
        [ -f "$f" ] || continue
        echo "----- $f"
        tail -n 40 "$f"
    done
}

# One line per task: job id, array task, state, reason, exit code.
job_summary() {
    scontrol -o show job "$1" 2>/dev/null \
        | grep -oE '^JobId=[0-9]+|ArrayTaskId=[0-9]+|JobState=[A-Z_]+|Reason=[^ ]+|ExitCode=[0-9:]+' \
        | paste -sd' ' | sed 's/ JobId=/\nJobId=/g' || true
}

# JobState of every task of a job (one per line).
job_states() { scontrol -o show job "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2; }

# Waits until job $1 (and everything it waits for) has left the queue; fails on timeout or
# on a dependency that can never be satisfied.
wait_for() {
    local job=$1 deadline=$(( $(date +%s) + TIMEOUT ))
    while [ -n "$(squeue -h -j "$job" -o %i 2>/dev/null)" ]; do
        if squeue -h -j "$job" -o %r | grep -q DependencyNeverSatisfied; then
            scancel "$job" || true
            squeue || true
            show_logs
            die "job $job can never start: a job it depends on failed (outputs above)"
        fi
        if [ "$(date +%s)" -ge "$deadline" ]; then
            squeue || true
            job_summary "$job"
            show_logs
            scancel "$job" || true
            die "job $job not finished after $TIMEOUT s; cancelled it (outputs above)"
        fi
        sleep 2
    done
}

check_completed() {
    local job=$1 what=$2 bad
    bad=$(job_states "$job" | grep -vx COMPLETED || true)
    if [ -n "$bad" ] || [ -z "$(job_states "$job")" ]; then
        job_summary "$job"
        show_logs
        die "$what (job $job) did not complete: $(job_states "$job" | sort | uniq -c | xargs)"
    fi
}

smoke_test() {
    local dir job
    dir=$(mktemp -d)
    # shellcheck disable=SC2016  # expanded by the job, not here
    job=$(sbatch --parsable --chdir="$dir" --array=0-3 -o "$dir/hostname-%a.out" \
        --wrap 'echo "$(hostname) task $SLURM_ARRAY_TASK_ID"')
    log "submitted array job $job (sbatch --wrap hostname)"
    DEMO_DIR=$dir wait_for "$job"
    check_completed "$job" "the hostname array"
    cat "$dir"/hostname-*.out
    rm -rf "$dir"
}

# The two batch scripts: those of docs/cluster.md with this demo's paths and settings.
write_job_scripts() {
    cat >"$DEMO_DIR/render-tiles.sbatch" <<EOF
#!/bin/bash
#SBATCH --job-name=weft-tiles
#SBATCH --array=0-$((N - 1))
#SBATCH --cpus-per-task=1
#SBATCH --signal=B:TERM@120
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=logs/tile-%a.out
set -euo pipefail
N=$N
I=\$SLURM_ARRAY_TASK_ID
part=parts/part-\$I.exr
ckpt=parts/part-\$I.ckpt
echo "\$(date -u +%T) tile \$I/\$N on \$(hostname -s), restart \${SLURM_RESTART_COUNT:-0}"
# Slurm's SIGTERM (--signal=B:..., scancel --batch) reaches this shell only: pass it on to
# weft, which finishes its pass, writes the part and the checkpoint, and exits 0.
pid=
trap '[ -z "\$pid" ] || kill -TERM "\$pid" 2>/dev/null || true' TERM
if [ -f "\$ckpt" ]; then
    $weft render --resume "\$ckpt" -o "\$part" --checkpoint "\$ckpt" \\
        --threads "\$SLURM_CPUS_PER_TASK" &
else
    $weft render $scene --tile "\$I/\$N" --spp $SPP --resolution $RESOLUTION \\
        --seed $SEED -o "\$part" --checkpoint "\$ckpt" --checkpoint-every 1m \\
        --threads "\$SLURM_CPUS_PER_TASK" &
fi
pid=\$!
status=0
while kill -0 "\$pid" 2>/dev/null; do wait "\$pid" && status=0 || status=\$?; done
# 143: SIGTERM came in weft's first milliseconds, before it catches signals; nothing lost.
[ "\$status" -eq 0 ] || [ "\$status" -eq 143 ] || exit "\$status"
# weft removes the checkpoint when the spp target is reached: one left means the tile
# stopped early. Requeue this task (not \$SLURM_JOB_ID: that can name the whole array).
if [ "\$status" -eq 143 ] || [ -f "\$ckpt" ]; then
    echo "\$(date -u +%T) tile \$I stopped early; requeueing"
    scontrol requeue "\${SLURM_ARRAY_JOB_ID}_\$I"
    sleep 60   # the requeue ends this job
    exit 1
fi
EOF
    cat >"$DEMO_DIR/merge.sbatch" <<EOF
#!/bin/bash
#SBATCH --job-name=weft-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=logs/merge.out
set -euo pipefail
$weft merge parts/part-*.exr -o final.exr --png final.png
EOF
}

# SIGTERM to each tile once, about three seconds after it starts, as a preemption would.
interrupt_tiles() {
    local array=$1 deadline=$(( $(date +%s) + 120 )) t left
    local -A seen=() signalled=()
    while [ "$(date +%s)" -lt "$deadline" ]; do
        for t in $(squeue -h -r -j "$array" -t RUNNING -o %i); do
            [ -z "${signalled[$t]:-}" ] || continue
            if [ -z "${seen[$t]:-}" ]; then
                seen[$t]=$(date +%s)
            elif [ $(( $(date +%s) - seen[$t] )) -ge 3 ]; then
                log "SIGTERM to tile $t (scancel --batch --signal=TERM $t)"
                # The signal arrives at once, but scancel can be told "Job can not be
                # altered now" and then retries for minutes while the task is requeued:
                # bound it and do not wait for it here.
                timeout 20 scancel --batch --signal=TERM "$t" 2>/dev/null &
                signalled[$t]=1
            fi
        done
        left=0
        for t in $(squeue -h -r -j "$array" -o %i); do
            [ -n "${signalled[$t]:-}" ] || left=1
        done
        [ "$left" = 1 ] || break
        sleep 0.5
    done
    wait
}

run_demo() {
    cd "$repo"
    [ -f "$scene" ] || die "no scene $scene"
    if [ -z "${WEFT:-}" ]; then
        log "building weft (target dir $target_dir)"
        local t0 t1
        t0=$(now)
        cargo build --release --locked -p weft-cli
        t1=$(now)
        log "build: $(elapsed "$t0" "$t1") s"
    fi
    [ -x "$weft" ] || die "no weft binary at $weft"

    # A fresh directory each run: parts of an earlier run must not be merged.
    rm -rf "$DEMO_DIR"
    mkdir -p "$DEMO_DIR/parts" "$DEMO_DIR/logs" "$DEMO_DIR/single"
    write_job_scripts

    log "submitting $N tiles of $SCENE, $RESOLUTION, $SPP spp, seed $SEED"
    local array merge tc0 tc1 ts0 ts1
    tc0=$(now)
    array=$(sbatch --parsable --chdir="$DEMO_DIR" "$DEMO_DIR/render-tiles.sbatch")
    array=${array%%;*}
    merge=$(sbatch --parsable --chdir="$DEMO_DIR" --dependency=afterok:"$array" \
        "$DEMO_DIR/merge.sbatch")
    merge=${merge%%;*}
    log "array job $array, merge job $merge (afterok:$array)"

    [ "$INTERRUPT" = 1 ] && interrupt_tiles "$array"

    wait_for "$merge"
    tc1=$(now)
    check_completed "$array" "the tile array"
    check_completed "$merge" "the merge job"
    log "cluster (submit to merged): $(elapsed "$tc0" "$tc1") s"
    if grep -q 'requeueing' "$DEMO_DIR"/logs/tile-*.out; then
        log "requeued tiles: $(grep -l requeueing "$DEMO_DIR"/logs/tile-*.out | xargs -n1 basename | xargs)"
    fi

    log "rendering the same image on this machine, without Slurm"
    ts0=$(now)
    "$weft" render "$scene" --spp "$SPP" --resolution "$RESOLUTION" --seed "$SEED" \
        -o "$DEMO_DIR/single/full.exr"
    ts1=$(now)
    log "single machine: $(elapsed "$ts0" "$ts1") s"

    if cmp "$DEMO_DIR/final.exr" "$DEMO_DIR/single/full.exr"; then
        log "PASS: merged $DEMO_DIR/final.exr equals $DEMO_DIR/single/full.exr byte for byte" \
            "(cluster $(elapsed "$tc0" "$tc1") s, single machine $(elapsed "$ts0" "$ts1") s)"
    else
        log "FAIL: $DEMO_DIR/final.exr differs from $DEMO_DIR/single/full.exr"
        exit 1
    fi
}

[ "$(id -u)" = 0 ] || die "run as root (it installs packages and starts daemons)"
case ${1:-} in
    --stop) stop_cluster; exit 0 ;;
    --cluster|"") ;;
    *) die "unknown option $1 (options: --cluster, --stop)" ;;
esac

if [ "$(ps -o comm= -p 1)" = systemd ]; then
    log "note: systemd is PID 1 here; starting the daemons by hand anyway"
fi
install_packages
start_munge
start_slurm
if [ "${1:-}" = --cluster ]; then
    smoke_test
    log "cluster is up: sinfo, squeue, sbatch work; stop it with $0 --stop"
    exit 0
fi
run_demo
log "the cluster is still running; stop it with bash scripts/slurm-demo.sh --stop"
