#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, for the Slurm recipe test of
# tests/farm.rs (see the README's "Farm rendering").
#
# Everything lives under one directory (default /tmp/glint-slurm, or
# $GLINT_SLURM_DIR): slurm.conf, a munge key and socket of its own, the
# daemons' state, spool, logs and pid files. Nothing in /etc is touched,
# and the ports (16817, 16818) are not Slurm's defaults, so a real Slurm on
# the machine is left alone. Clients find the cluster with
#   export SLURM_CONF=/tmp/glint-slurm/slurm.conf
#
# Run it again at will: when the daemons of this directory are up with the
# same configuration and the node answers, it does nothing; otherwise it
# stops them (by their pid files), clears their state and starts them
# afresh. tools/farm/slurm-down.sh stops them.
#
# Needs root (slurmd runs jobs as their user) and Debian's slurm-wlm and
# munge. No cgroups: ProctrackType=proctrack/linuxproc, TaskPlugin=task/none.
set -euo pipefail

dir=${GLINT_SLURM_DIR:-/tmp/glint-slurm}
conf=$dir/slurm.conf
say() { echo "slurm-up: $*" >&2; }
die() { say "error: $*"; exit 1; }

[ "$(id -u)" = 0 ] || die "must run as root (slurmd starts jobs as their user); try sudo $0"
for c in munged munge unmunge slurmctld slurmd sinfo scontrol; do
    command -v "$c" >/dev/null 2>&1 || die "$c not found: apt-get install slurm-wlm munge"
done

mkdir -p "$dir"
chmod 700 "$dir"

# The node as slurmd sees this machine (CPUs, sockets, cores, memory), named
# localhost so that a strange hostname does not matter.
hw=$(slurmd -C | head -n 1) || die "slurmd -C failed"
hw=${hw#NodeName=* }
hw=$(echo "$hw" | sed 's/ *UpTime=.*//')

new_conf=$(cat <<EOF
# Written by tools/farm/slurm-up.sh: a one-node test cluster.
ClusterName=glint
SlurmctldHost=localhost
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
ReturnToService=2
MinJobAge=600
MailProg=/bin/true
SlurmdTimeout=60
InactiveLimit=0
KillWait=5
NodeName=localhost NodeAddr=127.0.0.1 $hw State=UNKNOWN
PartitionName=glint Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
)
export SLURM_CONF=$conf

# Is the daemon of this pid file running (the pid may have been reused)?
alive() { [ -f "$dir/$1.pid" ] && [ "$(cat "/proc/$(cat "$dir/$1.pid")/comm" 2>/dev/null)" = "$1" ]; }
munge_ok() { munge -S "$dir/munge.socket" -n 2>/dev/null | unmunge -S "$dir/munge.socket" >/dev/null 2>&1; }
node_state() { sinfo -h -N -n localhost -o %T 2>/dev/null | head -n 1; }

if [ -f "$conf" ] && [ "$(cat "$conf")" = "$new_conf" ] \
    && alive munged && alive slurmctld && alive slurmd \
    && munge_ok && [ "$(node_state)" = idle ]; then
    say "already up: node localhost idle ($conf)"
    echo "export SLURM_CONF=$conf"
    exit 0
fi

# Anything else is started afresh: no state from an earlier run is kept.
"$(dirname "$0")/slurm-down.sh"
rm -rf "$dir/state" "$dir/spool"
mkdir -p "$dir/state" "$dir/spool"
printf '%s\n' "$new_conf" >"$conf"
chmod 644 "$conf"

if [ ! -s "$dir/munge.key" ]; then
    dd if=/dev/urandom of="$dir/munge.key" bs=1024 count=1 status=none
fi
chmod 400 "$dir/munge.key"
say "starting munged"
munged --force --socket="$dir/munge.socket" --key-file="$dir/munge.key" \
    --pid-file="$dir/munged.pid" --log-file="$dir/munged.log" \
    --seed-file="$dir/munged.seed" \
    || die "munged did not start: $(tail -n 3 "$dir/munged.log" 2>/dev/null)"
munge_ok || die "munge cannot encode and decode a credential: $(tail -n 3 "$dir/munged.log")"

say "starting slurmctld"
slurmctld -c -f "$conf" || die "slurmctld did not start: $(tail -n 5 "$dir/slurmctld.log")"
say "starting slurmd"
slurmd -N localhost -f "$conf" || die "slurmd did not start: $(tail -n 5 "$dir/slurmd.log")"

for i in $(seq 600); do
    state=$(node_state)
    case "$state" in
        idle) break ;;
        down* | drain* | fail*)
            if [ "$i" -gt 20 ]; then
                scontrol update nodename=localhost state=resume >/dev/null 2>&1 || true
            fi ;;
    esac
    [ "$i" = 600 ] && die "the node is not idle after 60 s (state '${state:-none}'); logs: $dir/slurmctld.log, $dir/slurmd.log"
    alive slurmctld || die "slurmctld died: $(tail -n 5 "$dir/slurmctld.log")"
    sleep 0.1
done
say "up: $(sinfo -h -N -o '%N %T %c CPUs %m MB')"
echo "export SLURM_CONF=$conf"
