#!/usr/bin/env bash
# Sweeps on a real Slurm: starts a single-node cluster on this machine (munge, slurmctld,
# slurmd from Debian's packages; proctrack/linuxproc, no cgroups), then
#
#  A. submits a small plan as a job array with a dependent merge (examples/slurm/submit.sh)
#     and checks that the merged table.csv is byte-identical to the unsharded sweep's;
#  B. submits it again, cancels one array task half way, resubmits that task, and checks
#     that it resumes without redoing the runs it had finished (their files untouched, its
#     log counting them done) and that the merge gives the same bytes.
#
# The daemons are stopped at the end. Where the packages cannot be installed the test is
# skipped with a message, and fails when CI is set (.ci/run sets it).
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$PWD
work=$root/target/slurm-test
host=$(hostname -s)
say() { echo "slurm test: $*"; }

if [ "$(id -u)" = 0 ]; then sudo=(); else sudo=(sudo); fi
need=()
for c in slurmctld:slurmctld slurmd:slurmd sbatch:slurm-client munged:munge; do
    command -v "${c%%:*}" >/dev/null || need+=("${c##*:}")
done
if [ ${#need[@]} -gt 0 ]; then
    say "installing ${need[*]} (Debian packages)"
    if ! { "${sudo[@]}" apt-get update -qq >/dev/null &&
        DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends \
            "${need[@]}" >/dev/null; }; then
        if [ -n "${CI:-}" ]; then
            say "FAILED: cannot install ${need[*]}; a CI run must test Slurm"; exit 1
        fi
        say "SKIPPED: cannot install ${need[*]} (apt-get failed); nothing was tested"; exit 0
    fi
fi

rm -rf "$work" && mkdir -p "$work"/{etc,state,spool,logs}
daemons=()
cleanup() {
    scontrol shutdown >/dev/null 2>&1 || true
    # slurmctld saves its state before it exits: give it time, then make sure.
    for _ in $(seq 40); do
        alive=0
        for p in "${daemons[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
        [ $alive = 0 ] && break
        sleep 0.25
    done
    for p in "${daemons[@]}"; do "${sudo[@]}" kill "$p" 2>/dev/null || true; done
}
trap cleanup EXIT

# munge: Debian's package makes the key; start the daemon as its user unless it runs.
if ! pgrep -x munged >/dev/null; then
    "${sudo[@]}" mkdir -p /run/munge /var/log/munge /var/lib/munge
    "${sudo[@]}" chown munge:munge /run/munge /var/log/munge /var/lib/munge
    [ -s /etc/munge/munge.key ] || "${sudo[@]}" mungekey --create --keyfile /etc/munge/munge.key
    "${sudo[@]}" chown munge:munge /etc/munge/munge.key && "${sudo[@]}" chmod 0400 /etc/munge/munge.key
    "${sudo[@]}" runuser -u munge -- /usr/sbin/munged
    daemons+=("$(pgrep -n -x munged)")
fi
munge -n | unmunge >/dev/null || { say "FAILED: munge does not authenticate"; exit 1; }

# One node with this machine's CPUs and memory, as slurmd reads them, on the loopback (the
# host name need not resolve).
node=$(slurmd -C | head -1 | sed 's/ UpTime=.*//')
cat > "$work/etc/slurm.conf" <<CONF
ClusterName=rockjoint-test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=$(id -un)
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/logs/slurmctld.log
SlurmdLogFile=$work/logs/slurmd.log
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$work/etc/slurm.conf
slurmctld -i
daemons+=("$(pgrep -n -x slurmctld)")
"${sudo[@]}" env SLURM_CONF="$SLURM_CONF" slurmd
daemons+=("$(pgrep -n -x slurmd)")
for _ in $(seq 60); do
    [ "$(sinfo -h -o %T 2>/dev/null)" = idle ] && break
    sleep 0.5
done
[ "$(sinfo -h -o %T)" = idle ] || { say "FAILED: the node is not idle"; tail "$work"/logs/*.log; exit 1; }
say "cluster up: $node"

# The plan: 8 short direct tests at coarse resolution, two shards of four.
cat > "$work/plan.toml" <<PLAN
[defaults]
resolution = "coarse"
max_disp_mm = 1.0
[grid]
angle_deg = [15.0, 30.0]
normal_stress_mpa = [1.0]
cycles = [0]
seed = [1, 2, 3, 4]
PLAN
export ROCKJOINT=$root/target/release/rockjoint
[ -x "$ROCKJOINT" ] || cargo build --release -p rockjoint
ROCKJOINT_CACHE=$work/cache-reference "$ROCKJOINT" sweep --plan "$work/plan.toml" \
    --out "$work/unsharded" --threads 2 2>/dev/null
# The jobs generate their own packings (a cold cache: each run takes seconds).
export ROCKJOINT_CACHE=$work/cache-jobs
cd "$work"

gone() { [ -z "$(squeue -h -j "$1" 2>/dev/null)" ]; }
wait_for() {
    for _ in $(seq 600); do
        gone "$1" && return 0
        sleep 0.5
    done
    say "FAILED: job $1 still queued after 5 minutes"; squeue; exit 1
}
same() {
    cmp "$1" "$work/unsharded/table.csv" ||
        { say "FAILED: $1 differs from the unsharded table"; diff "$1" "$work/unsharded/table.csv"; exit 1; }
}

# A: the array and its dependent merge.
ids=$("$root/examples/slurm/submit.sh" "$work/plan.toml" "$work/a" 2)
array=$(echo "$ids" | sed -n 's/^array \([0-9]*\), merge \([0-9]*\)$/\1/p')
merge=$(echo "$ids" | sed -n 's/^array \([0-9]*\), merge \([0-9]*\)$/\2/p')
say "A: $ids"
wait_for "$array" && wait_for "$merge"
same "$work/a/merged/table.csv"
say "A: the merged table is byte-identical to the unsharded sweep's"

# B: cancel task 1 (shard 2/2) once it has finished a run (a specimen's direct test, kept
# in directs/), then resubmit it alone. A cold cache again: each run generates its packing.
export ROCKJOINT_CACHE=$work/cache-b
array=$(sbatch --parsable --array=0-1 "$root/examples/slurm/sweep.sbatch" "$work/plan.toml" "$work/b")
array=${array%%;*}
finished=$work/b/shard-2/directs
for _ in $(seq 1200); do
    n=$(find "$finished" -name '*.json' 2>/dev/null | wc -l || true)
    [ "$n" -ge 1 ] && break
    sleep 0.1
done
scancel "${array}_1"
wait_for "${array}_1"
done_before=$(find "$finished" -name '*.json' | sort)
count=$(echo "$done_before" | grep -c . || true)
[ "$count" -ge 1 ] && [ "$count" -lt 4 ] && [ ! -e "$work/b/shard-2/table.csv" ] ||
    { say "FAILED: the cancel did not land half way ($count of 4 runs done)"; exit 1; }
inodes_before=$(for f in $done_before; do stat -c '%n %i' "$f"; done)
say "B: task ${array}_1 cancelled with $count of its 4 runs done"
wait_for "$array"
again=$(ROCKJOINT_SHARDS=2 sbatch --parsable --array=1 "$root/examples/slurm/sweep.sbatch" \
    "$work/plan.toml" "$work/b")
again=${again%%;*}
merge=$(sbatch --parsable --dependency=afterok:"$again" "$root/examples/slurm/merge.sbatch" "$work/b")
merge=${merge%%;*}
wait_for "$again" && wait_for "$merge"
log="$work/rockjoint-sweep-${again}_1.out"
grep -q "4 conditions in this shard, 0 done, 4 to run ($((4 - count)) direct peaks" "$log" ||
    { say "FAILED: the resubmitted task did not resume from $count done:"; cat "$log"; exit 1; }
inodes_after=$(for f in $done_before; do stat -c '%n %i' "$f"; done)
[ "$inodes_before" = "$inodes_after" ] ||
    { say "FAILED: finished runs were rewritten"; exit 1; }
same "$work/b/merged/table.csv"
say "B: resumed from $count done without rewriting them; merged table byte-identical"
say "passed"
