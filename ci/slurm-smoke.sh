#!/usr/bin/env bash
# Slurm smoke test (the book's guide, "Studies and the cluster"): install Debian's slurm-wlm and munge, start a one-node cluster by
# hand (no systemd: munged -F as the munge user, slurmctld -D, slurmd -D, NodeAddr=127.0.0.1),
# submit a small study (8 tiny scenes, 4 shards) as a job array plus a dependent merge job
# through `icepic study --emit-slurm DIR --submit`, wait with a bounded timeout, check that the
# merged report equals the same sweep run locally, and stop the daemons (slurmd, slurmctld,
# munged, waiting for each). If the cluster cannot start, say why and exit non-zero.
#
# Needs root (apt-get, munged as the munge user). Everything it writes is under a /tmp folder,
# except the packages and munge's own key and runtime folders.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
WORK=$(mktemp -d /tmp/icepic-slurm.XXXXXX)
TIMEOUT_JOB=${SLURM_SMOKE_TIMEOUT:-600}
say() { echo "slurm-smoke: $*"; }
fail() {
    echo "slurm-smoke: FAIL: $*" >&2
    for f in "$WORK"/slurmctld.log "$WORK"/slurmd.log "$WORK"/munged.log; do
        [ -s "$f" ] && { echo "--- last lines of $f" >&2; tail -n 15 "$f" >&2; }
    done
    exit 1
}

[ "$(id -u)" = 0 ] || fail "needs root (apt-get, munged as the munge user, slurmd)"

# --- 1. packages ------------------------------------------------------------------------------
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v sbatch >/dev/null ||
    ! command -v munged >/dev/null; then
    say "installing slurm-wlm and munge"
    export DEBIAN_FRONTEND=noninteractive
    timeout 300 apt-get update -qq >"$WORK/apt.log" 2>&1 || fail "apt-get update failed (see $WORK/apt.log)"
    timeout 300 apt-get install -y -qq --no-install-recommends slurm-wlm munge >>"$WORK/apt.log" 2>&1 ||
        fail "apt-get install slurm-wlm munge failed (see $WORK/apt.log)"
fi
say "$(slurmctld -V), $(munged -V 2>&1 | head -n 1)"

# --- 2. the icepic binary (the test profile, already built by cargo test) ----------------------
cargo build -q --profile test --bin icepic
ICEPIC="$ROOT/target/debug/icepic"
[ -x "$ICEPIC" ] || fail "no icepic binary at $ICEPIC"

# --- 3. daemons -------------------------------------------------------------------------------
MUNGED_PID="" SLURMCTLD_PID="" SLURMD_PID=""
stop() {
    # One at a time, by the PIDs we started, waiting for each: slurmd, slurmctld, munged.
    for name in SLURMD SLURMCTLD MUNGED; do
        local var="${name}_PID"
        local pid="${!var}"
        [ -n "$pid" ] || continue
        if kill -0 "$pid" 2>/dev/null; then
            kill -TERM "$pid" 2>/dev/null || true
            for _ in $(seq 1 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
            kill -0 "$pid" 2>/dev/null && { kill -KILL "$pid" 2>/dev/null || true; }
        fi
        wait "$pid" 2>/dev/null || true
        say "stopped ${name,,} (pid $pid)"
        printf -v "$var" '%s' ""
    done
}
trap stop EXIT

# munge: key and runtime folders (the package creates the key when it can; make one if not).
install -d -o munge -g munge -m 0700 /etc/munge /var/lib/munge /var/log/munge
install -d -o munge -g munge -m 0755 /run/munge
if [ ! -s /etc/munge/munge.key ]; then
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
fi
chown munge:munge /etc/munge/munge.key
chmod 0400 /etc/munge/munge.key
setpriv --reuid=munge --regid=munge --init-groups munged -F >"$WORK/munged.log" 2>&1 &
MUNGED_PID=$!
for _ in $(seq 1 50); do
    munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break
    kill -0 "$MUNGED_PID" 2>/dev/null || fail "munged exited at start"
    sleep 0.2
done
munge -n | unmunge >/dev/null 2>&1 || fail "munge does not authenticate (munged pid $MUNGED_PID)"
say "munged up (pid $MUNGED_PID)"

HOST=$(hostname -s)
NODE=$(slurmd -C | head -n 1)
case "$NODE" in NodeName=*) ;; *) fail "slurmd -C gave no node line: $NODE" ;; esac
export SLURM_CONF="$WORK/slurm.conf"
mkdir -p "$WORK/state" "$WORK/spool"
cat >"$SLURM_CONF" <<CONF
ClusterName=icepic-smoke
SlurmctldHost=$HOST(127.0.0.1)
SlurmUser=root
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/slurmctld.log
SlurmdLogFile=$WORK/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
MpiDefault=none
MailProg=/bin/true
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
DependencyParameters=kill_invalid_depend
ReturnToService=2
$NODE NodeAddr=127.0.0.1
PartitionName=smoke Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF

slurmctld -D -f "$SLURM_CONF" >"$WORK/slurmctld.out" 2>&1 &
SLURMCTLD_PID=$!
for _ in $(seq 1 50); do
    timeout 5 scontrol ping 2>/dev/null | grep -q UP && break
    kill -0 "$SLURMCTLD_PID" 2>/dev/null || fail "slurmctld exited at start"
    sleep 0.2
done
timeout 5 scontrol ping 2>/dev/null | grep -q UP || fail "slurmctld does not answer scontrol ping"
slurmd -D -f "$SLURM_CONF" >"$WORK/slurmd.out" 2>&1 &
SLURMD_PID=$!
for _ in $(seq 1 100); do
    state=$(timeout 5 sinfo -h -o %T 2>/dev/null || true)
    [ "$state" = idle ] && break
    kill -0 "$SLURMD_PID" 2>/dev/null || fail "slurmd exited at start"
    sleep 0.2
done
[ "$state" = idle ] || fail "node not idle after 20 s (sinfo says '$state')"
say "cluster up: slurmctld pid $SLURMCTLD_PID, slurmd pid $SLURMD_PID, node $HOST idle"

# --- 4. the sweep as a job array --------------------------------------------------------------
SWEEP=(--resolution tiny --shape circle --shape square --vary h --set time.duration=20)
JOB="$WORK/job"
out=$("$ICEPIC" study "${SWEEP[@]}" --emit-slurm "$JOB" --shards 4 --submit) || fail "icepic --submit failed: $out"
echo "$out" | sed 's/^/  /'
ARRAY=$(echo "$out" | sed -n 's/^array job \([0-9]*\) .*merge job \([0-9]*\)$/\1/p')
MERGE=$(echo "$out" | sed -n 's/^array job \([0-9]*\) .*merge job \([0-9]*\)$/\2/p')
[ -n "$ARRAY" ] && [ -n "$MERGE" ] || fail "no job ids in: $out"

job_state() { timeout 5 scontrol -o show job "$1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | sort -u | tr '\n' ' ' | sed 's/ $//'; }
# Wait until job $1 has COMPLETED (every task); fail on any other end state or at the timeout.
wait_job() {
    local id=$1 what=$2 t0 st
    t0=$(date +%s)
    while :; do
        st=$(job_state "$id")
        case "$st" in
            COMPLETED) break ;;
            *FAILED* | *CANCELLED* | *TIMEOUT* | *NODE_FAIL* | *OUT_OF_MEMORY* | *DEADLINE*)
                fail "$what (job $id) ended $st; logs in $JOB/logs" ;;
        esac
        [ $(($(date +%s) - t0)) -lt "$TIMEOUT_JOB" ] || fail "timeout after $TIMEOUT_JOB s: $what (job $id) is '$st'"
        sleep 1
    done
    say "$what: job $id COMPLETED in $(($(date +%s) - t0)) s"
}
wait_job "$MERGE" "merge (after the array $ARRAY: $(job_state "$ARRAY"))"
say "array job $ARRAY: $(job_state "$ARRAY") (every task)"
grep -h '^merge: shard' "$JOB"/logs/merge-"$MERGE".out | sed 's/^/  /' || true

# A lost task: remove shard 2's results, check that the merge reports them missing, resubmit
# that task alone, merge again.
rm -rf "$JOB/results/shard-2"
if "$ICEPIC" study merge "$JOB/results" >"$WORK/partial.out" 2>&1; then fail "merge without shard 2 did not exit 1"; fi
grep -q 'missing (2)' "$WORK/partial.out" || fail "merge without shard 2 does not list 2 missing scenes"
RETRY=$(timeout 10 sbatch --parsable --array=2 "$JOB/study.sbatch") || fail "sbatch --array=2 failed"
RETRY=${RETRY%%;*}
REMERGE=$(timeout 10 sbatch --parsable --dependency=afterok:"$RETRY" "$JOB/merge.sbatch") || fail "sbatch merge failed"
REMERGE=${REMERGE%%;*}
say "resubmitted task 2 alone as job $RETRY, merge job $REMERGE"
wait_job "$REMERGE" "merge after the resubmitted task"
stop
trap - EXIT

# --- 5. the same sweep locally, and the comparison ---------------------------------------------
"$ICEPIC" study "${SWEEP[@]}" --out "$WORK/local" --threads 2 >"$WORK/local.out" 2>&1 ||
    fail "local run failed (see $WORK/local.out)"
cmp -s "$WORK/local/report.json" "$JOB/merged/report.json" ||
    fail "merged report $JOB/merged/report.json differs from the local $WORK/local/report.json"
n=$(ls "$JOB"/merged/scene-*.json | wc -l)
say "PASS: merged report of $n scenes from 4 array tasks equals the local run byte for byte"
say "work folder: $WORK"
