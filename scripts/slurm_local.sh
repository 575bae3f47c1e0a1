#!/usr/bin/env bash
# Acceptance check for sharded Monte Carlo under Slurm: start a throw-away single-node Slurm
# (Debian's slurm-wlm and munge), run `launchopt montecarlo --shard k/4` as a 4-task job array
# and a dependent `launchopt merge`, and require the merged output set to be byte-identical to
# the one a single process writes.
#
#   [LAUNCHOPT=path/to/launchopt] scripts/slurm_local.sh   (default: target/release/launchopt)
#
# Exit 0: passed, or "slurm_local: skipped: <reason>" where Slurm cannot be installed or its
# daemons cannot start (not root, no apt, a container that forbids them, ...).
# Exit 1: the cluster ran, but a launchopt job failed or the outputs differ (a real failure).
#
# Everything (munge key and socket, slurm.conf, state, logs, outputs) lives in one temp dir;
# the daemons are private instances on their own socket/ports and are stopped on exit.
set -euo pipefail
# A LAUNCHOPT given by the caller is taken relative to the caller's directory.
[[ -n ${LAUNCHOPT:-} ]] && LAUNCHOPT=$(realpath -m -- "$LAUNCHOPT")
cd "$(dirname "$0")/.."
ROOT=$(pwd)
export PATH="$PATH:/usr/sbin:/sbin"

N=400        # Monte Carlo samples (~0.5 s of flying in total)
TASKS=4      # array size = shard count
CTLD_PORT=16817
SLURMD_PORT=16818

say()  { echo "slurm_local: $*"; }
skip() { say "skipped: $*"; exit 0; }
fail() { say "FAILED: $*"; exit 1; }

LAUNCHOPT=${LAUNCHOPT:-target/release/launchopt}
[[ -x $LAUNCHOPT ]] || fail "launchopt binary not found at $LAUNCHOPT (build it or set LAUNCHOPT)"
LAUNCHOPT=$(realpath "$LAUNCHOPT")
PROBLEM=$ROOT/problems/cochran1980_montecarlo.toml
[[ -f $PROBLEM ]] || fail "missing $PROBLEM"

[[ $(id -u) -eq 0 ]] || skip "needs root (slurmd runs jobs as root here)"

T=$(mktemp -d /tmp/slurm_local.XXXXXX)
chmod 755 "$T"
PIDS=()   # daemons we started, stopped in reverse order on exit

cleanup() {
    local rc=$?
    # Cancel whatever is left, then stop slurmd, slurmctld, munged (reverse start order).
    if [[ -f $T/slurm.conf ]] && ((${#PIDS[@]} > 1)); then
        timeout 10 scancel --quiet --user=root >/dev/null 2>&1 || true
    fi
    local i pid
    for ((i = ${#PIDS[@]} - 1; i >= 0; i--)); do
        pid=${PIDS[i]}
        kill "$pid" 2>/dev/null || continue
        for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
        { kill -9 "$pid" && wait "$pid"; } 2>/dev/null || true
    done
    rm -rf "$T"
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# Last lines of a log, indented, for a skip or failure message.
tail_of() { if [[ -f $1 ]]; then tail -n "${2:-15}" "$1" | sed 's/^/    /'; fi; }

# --- 1. Install slurm-wlm and munge if missing ----------------------------------------------
missing() { for c in munged mungekey slurmctld slurmd sbatch squeue sinfo scontrol; do
                command -v "$c" >/dev/null || return 0; done; return 1; }
if missing; then
    command -v apt-get >/dev/null || skip "slurm-wlm/munge not installed and no apt-get"
    say "installing slurm-wlm and munge with apt-get"
    export DEBIAN_FRONTEND=noninteractive
    install() { timeout 900 apt-get install -y --no-install-recommends slurm-wlm munge \
                    >>"$T/apt.log" 2>&1 </dev/null; }
    install || { timeout 600 apt-get update >>"$T/apt.log" 2>&1 </dev/null && install; } || {
        tail_of "$T/apt.log"; skip "apt-get install slurm-wlm munge failed"; }
    missing && skip "slurm-wlm/munge installed but a command is still missing"
fi
say "$(slurmctld -V 2>/dev/null || echo 'slurm ?'), $(munged --version 2>/dev/null | awk '{print $1; exit}')"

# --- 2. A private munged (own key and socket; run as the munge user if there is one) ---------
M=$T/munge
mkdir -p "$M"
MUNGE_USER=root
id munge >/dev/null 2>&1 && MUNGE_USER=munge
mungekey --create --keyfile="$M/munge.key" --bits=1024 2>/dev/null ||
    dd if=/dev/urandom of="$M/munge.key" bs=1 count=1024 status=none
chown -R "$MUNGE_USER:" "$M"
chmod 711 "$M"   # munged: clients need to reach the socket
chmod 400 "$M/munge.key"
SOCK=$M/munge.socket
# setpriv execs (unlike runuser), so $! is munged itself.
setpriv --reuid="$MUNGE_USER" --regid="$MUNGE_USER" --init-groups \
    munged --foreground --key-file="$M/munge.key" --socket="$SOCK" \
    --pid-file="$M/munged.pid" --seed-file="$M/munged.seed" --log-file="$M/munged.log" \
    >"$M/munged.out" 2>&1 &
PIDS+=($!)
for _ in $(seq 100); do [[ -S $SOCK ]] && break; sleep 0.1; done
timeout 10 munge --socket="$SOCK" -n 2>/dev/null | timeout 10 unmunge --socket="$SOCK" >/dev/null 2>&1 || {
    tail_of "$M/munged.out"; tail_of "$M/munged.log"; skip "munged did not start"; }

# --- 3. A minimal single-node slurm.conf, no cgroups (containers rarely allow them) ----------
HOST=$(hostname -s)
NCPU=$(nproc)
mkdir -p "$T/state" "$T/spool"
export SLURM_CONF=$T/slurm.conf
cat >"$SLURM_CONF" <<EOF
ClusterName=slurmlocal
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCK
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
ReturnToService=2
SlurmdParameters=config_overrides
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$NCPU RealMemory=1000 State=UNKNOWN
PartitionName=debug Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF

# --- 4. Start slurmctld and slurmd; wait until the node is idle ------------------------------
daemon_skip() {
    local d f
    for d in slurmctld slurmd; do   # the log file, or the daemon's stderr if it died before
        f=$T/$d.log; [[ -s $f ]] || f=$T/$d.out
        [[ -s $f ]] && { echo "  --- ${f##*/}"; tail_of "$f" 10; }
    done
    skip "$1"
}
slurmctld -D -i -f "$SLURM_CONF" >"$T/slurmctld.out" 2>&1 &
PIDS+=($!)
slurmd -D -N "$HOST" -f "$SLURM_CONF" >"$T/slurmd.out" 2>&1 &
PIDS+=($!)
state=
for _ in $(seq 60); do
    kill -0 "${PIDS[1]}" 2>/dev/null || daemon_skip "slurmctld exited at start"
    kill -0 "${PIDS[2]}" 2>/dev/null || daemon_skip "slurmd exited at start"
    state=$(timeout 5 sinfo -h -N -n "$HOST" -o %t 2>/dev/null || true)
    [[ $state == idle ]] && break
    sleep 1
done
[[ $state == idle ]] || daemon_skip "node not idle after 60 s (state '${state:-no answer}')"
say "single-node cluster up: node $HOST idle, $NCPU CPUs"

# A trivial job first: a cluster that cannot run /bin/true is an environment problem.
timeout 60 sbatch --wait --quiet --chdir="$T" --output="$T/smoke.out" --wrap=true >/dev/null 2>&1 ||
    daemon_skip "the cluster cannot run a trivial job"

# --- 5. Workload: 4-task shard array, then a dependent merge ---------------------------------
W=$T/work
mkdir -p "$W"
q() { printf %q "$1"; }
cat >"$W/shard.sbatch" <<EOF
#!/bin/bash
set -euo pipefail
exec $(q "$LAUNCHOPT") montecarlo $(q "$PROBLEM") --n $N --threads 1 \\
    --shard "\$SLURM_ARRAY_TASK_ID/$TASKS" --out $(q "$W")/shard-"\$SLURM_ARRAY_TASK_ID".json
EOF
shards=()
for ((k = 0; k < TASKS; k++)); do shards+=("$(q "$W/shard-$k.json")"); done
cat >"$W/merge.sbatch" <<EOF
#!/bin/bash
set -euo pipefail
exec $(q "$LAUNCHOPT") merge $(q "$W/merged") ${shards[*]}
EOF

show_jobs() {
    echo "  --- jobs"
    timeout 10 scontrol show job 2>/dev/null | grep -E 'JobId=|JobState=' | sed 's/^/    /' || true
    for f in "$W"/slurm-*.out; do [[ -e $f ]] && { echo "  --- ${f##*/}"; tail_of "$f" 20; }; done
}
array=$(timeout 30 sbatch --parsable --array=0-$((TASKS - 1)) --ntasks=1 --cpus-per-task=1 \
    --job-name=shard --chdir="$W" --output="$W/slurm-%A_%a.out" "$W/shard.sbatch") ||
    fail "sbatch of the shard array was refused"
array=${array%%;*}
say "submitted shard array $array (0-$((TASKS - 1))), merge after it"
# sbatch --wait returns when the merge job ends (or is cancelled: its dependency failed).
merge_rc=0
timeout 300 sbatch --wait --parsable --dependency=afterok:"$array" --kill-on-invalid-dep=yes \
    --ntasks=1 --job-name=merge --chdir="$W" --output="$W/slurm-%j_merge.out" \
    "$W/merge.sbatch" >"$W/merge.id" || merge_rc=$?
merge=$(head -n1 "$W/merge.id")
merge=${merge%%;*}
# Its exit code is 0 for a job cancelled before it ran, so check every job's final state.
states=$(for id in "$array" $merge; do timeout 10 scontrol show job -o "$id" 2>/dev/null; done |
    grep -o 'JobState=[A-Z_]*' | sort | uniq -c | tr -s ' \n' ' ' || true)
if ((merge_rc != 0)) || [[ $states != " $((TASKS + 1)) JobState=COMPLETED " ]]; then
    show_jobs
    fail "the shard array or the merge job did not complete (sbatch --wait exit $merge_rc; states:$states)"
fi

# --- 6. The same Monte Carlo in one process; compare every file ------------------------------
"$LAUNCHOPT" montecarlo "$PROBLEM" --n "$N" --out "$W/single" >"$W/single.log" 2>&1 || {
    tail_of "$W/single.log"; fail "the one-process run failed"; }
listing() { [[ -d $1 ]] && (cd "$1" && find . -type f -printf '%P\n' | sort); }
mapfile -t files < <(listing "$W/single")
if ! diff <(listing "$W/single") <(listing "$W/merged"); then
    show_jobs
    fail "merged and one-process runs wrote different file sets (< one process, > merged)"
fi
differ=()
for f in "${files[@]}"; do cmp -s "$W/single/$f" "$W/merged/$f" || differ+=("$f"); done
if ((${#differ[@]})); then
    for f in "${differ[@]}"; do cmp "$W/single/$f" "$W/merged/$f" || true; done
    show_jobs
    fail "${#differ[@]} of ${#files[@]} files differ: ${differ[*]}"
fi
count=${#files[@]}
((count > 0)) || fail "the one-process run wrote no files"
say "files compared: ${files[*]}"
say "$TASKS-task array merged byte-identical to one process ($count files)"
