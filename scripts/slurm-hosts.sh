#!/usr/bin/env bash
# A two-host Slurm cluster on this one machine, made of Linux namespaces, for testing `refshape
# sweep` across hosts (scripts/slurm-hosts-test.sh; run by .ci/run): Debian 12 as root.
#
#   bash scripts/slurm-hosts.sh start    the network, the hosts, munged, slurmctld, two slurmd;
#                                        waits until both nodes are idle (~1-2 s once installed)
#   bash scripts/slurm-hosts.sh stop     stops every process it started and removes the namespaces
#   bash scripts/slurm-hosts.sh status   the nodes' states; exit 0 if the cluster is up
#   bash scripts/slurm-hosts.sh env      prints `export SLURM_CONF=...`
#   bash scripts/slurm-hosts.sh on HOST COMMAND...   runs COMMAND on host ctl, node1 or node2 (its
#                                        network namespace and its host name), with SLURM_CONF set
#
# The hosts: three network namespaces, refshape-ctl (host name ctl: slurmctld, and where commands
# are submitted), refshape-node1 and refshape-node2 (node1, node2: a slurmd each, CPUs = this
# machine's, each task in its host's network and UTS namespace). A bridge inside refshape-ctl joins
# them: addresses 10.213.57.1 (ctl), .11 (node1), .12 (node2), which exist only inside these
# namespaces; the machine's own network namespace gets no address, route or traffic. The hosts
# share this machine's filesystem (the shared filesystem of a cluster: flock reaches every host),
# its PID space and its boot id; only the host names differ.
#
# Its own slurm.conf ($SLURM_CONF), munge key and socket, pid files and state, under
# /var/lib/refshape-slurm-hosts and /run/refshape-slurm-hosts; /etc/slurm, /etc/munge and
# /etc/hosts are never written, and a Slurm already running here (scripts/slurm-local.sh, or the
# machine's own) is not touched: other addresses, other namespaces. `slurmd` cannot start under
# `ip netns exec` (which remounts /sys without /sys/fs/cgroup), so hosts are entered with nsenter.
set -euo pipefail
readonly CALLER_PWD=$PWD  # `on` runs the command where it was called
cd "$(dirname "$0")/.."
SLURM_SCRIPT=slurm-hosts
source scripts/slurm-lib.sh

readonly STATE=/var/lib/refshape-slurm-hosts
readonly RUN=/run/refshape-slurm-hosts
readonly CONF=$STATE/slurm.conf
readonly NET=10.213.57
readonly -A ADDR=([ctl]=$NET.1 [node1]=$NET.11 [node2]=$NET.12)
readonly NODES="node1 node2"
readonly MARK="# written by refshape scripts/slurm-hosts.sh"

ns_of() { echo "refshape-$1"; }

# on HOST COMMAND...: COMMAND in HOST's network namespace, with its host name, SLURM_CONF set.
on_host() {
  local host=$1
  shift
  [[ -n ${ADDR[$host]:-} ]] || die "unknown host '$host'; allowed: ctl, node1, node2"
  [[ -e /run/netns/$(ns_of "$host") ]] || die "host $host is not up (bash scripts/slurm-hosts.sh start)"
  (cd "$CALLER_PWD" && SLURM_CONF=$CONF nsenter --net="/run/netns/$(ns_of "$host")" unshare --uts \
    sh -c 'hostname "$0"; exec "$@"' "$host" "$@")
}

make_network() {
  local ctl
  ctl=$(ns_of ctl)
  [[ -e /run/netns/$ctl ]] && return 0
  ip netns add "$ctl"
  ip -n "$ctl" link set lo up
  ip -n "$ctl" link add rsbr0 type bridge
  ip -n "$ctl" addr add "${ADDR[ctl]}/24" dev rsbr0
  ip -n "$ctl" link set rsbr0 up
  local host ns i=0
  for host in $NODES; do
    i=$((i + 1))
    ns=$(ns_of "$host")
    ip netns add "$ns"
    ip -n "$ns" link set lo up
    # Both ends are made inside the namespaces: nothing of it appears in this machine's own.
    ip -n "$ns" link add eth0 type veth peer name "rsv$i" netns "$ctl"
    ip -n "$ctl" link set "rsv$i" master rsbr0 up
    ip -n "$ns" addr add "${ADDR[$host]}/24" dev eth0
    ip -n "$ns" link set eth0 up
  done
}

configure() {
  install -d -m 0755 "$STATE" "$STATE/spool" "$RUN"
  munge_setup "$STATE" "$RUN"
  install -d -o slurm -g slurm -m 0755 "$STATE/ctld" "$STATE/log" "$RUN/slurm"
  local cpus mem
  cpus=$(nproc)
  mem=$(slurmd -C 2>/dev/null | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p')
  mem=$(( ${mem:-1024} * 4 / 10 ))  # two nodes on one machine: 40 % each
  : >"$STATE/plugstack.conf"
  cat >"$CONF.tmp.$$" <<EOC
$MARK
ClusterName=refshape-hosts
SlurmctldHost=ctl(${ADDR[ctl]})
SlurmctldPort=16827
SlurmdPort=16828
$(slurm_conf_common '-%n')
SlurmdTimeout=20
NodeName=node1 NodeAddr=${ADDR[node1]} CPUs=$cpus RealMemory=$mem State=UNKNOWN
NodeName=node2 NodeAddr=${ADDR[node2]} CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOC
  mv -f "$CONF.tmp.$$" "$CONF"
  local host
  for host in $NODES; do install -d -m 0755 "$STATE/spool/$host"; done
}

start_daemons() {
  live_pid "$RUN/slurm/slurmctld.pid" slurmctld >/dev/null || on_host ctl slurmctld -f "$CONF"
  local host
  for host in $NODES; do
    live_pid "$RUN/slurmd-$host.pid" slurmd >/dev/null || on_host "$host" slurmd -f "$CONF" -N "$host"
  done
  for _ in $(seq 100); do on_host ctl scontrol ping 2>/dev/null | grep -q UP && break; sleep 0.1; done
  on_host ctl scontrol ping | grep -q UP || die "slurmctld does not answer (see $STATE/log/slurmctld.log)"
  local state resumed=0
  for _ in $(seq 300); do
    state=$(on_host ctl sinfo -h -N -o '%N=%t' 2>/dev/null | sort | paste -sd' ')
    if [[ $state =~ ^node1=(idle|mix|alloc)\ node2=(idle|mix|alloc)$ ]]; then
      say "up: $state (SLURM_CONF=$CONF)"
      return 0
    fi
    if [[ $state == *drain* || $state == *down* ]] && ((resumed == 0)); then
      on_host ctl scontrol update nodename=node1,node2 state=resume >/dev/null 2>&1 || true
      resumed=1
    fi
    sleep 0.1
  done
  die "nodes are '$state', not idle (see $STATE/log/)"
}

stop_all() {
  local host ns pids
  for host in $NODES; do stop_pidfile "$RUN/slurmd-$host.pid" slurmd; done
  stop_pidfile "$RUN/slurm/slurmctld.pid" slurmctld
  # What is left in the hosts (tasks, their runs, a slurmstepd): by pid, by namespace.
  for host in ctl $NODES; do
    ns=$(ns_of "$host")
    [[ -e /run/netns/$ns ]] || continue
    pids=$(ip netns pids "$ns" 2>/dev/null || true)
    [[ -n $pids ]] && kill -KILL $pids 2>/dev/null || true
  done
  munge_stop "$RUN"
  for host in $NODES ctl; do
    ns=$(ns_of "$host")
    [[ -e /run/netns/$ns ]] && ip netns del "$ns"
  done
  rm -f "$RUN"/slurmd-*.pid
  say "stopped"
}

case ${1:-} in
  env) echo "export SLURM_CONF=$CONF"; exit 0 ;;
esac
[[ $(id -u) == 0 ]] || die "must run as root (it installs packages, makes namespaces, starts daemons)"
case ${1:-} in
  start)
    install_slurm_packages
    make_network
    configure
    munge_start "$STATE" "$RUN"
    start_daemons
    ;;
  stop) stop_all ;;
  status)
    live_pid "$RUN/slurm/slurmctld.pid" slurmctld >/dev/null || die "slurmctld is not running"
    on_host ctl sinfo -h -N -o '%N %t %c CPUs'
    ;;
  on)
    shift
    (($# >= 2)) || die "usage: bash scripts/slurm-hosts.sh on ctl|node1|node2 COMMAND..."
    on_host "$@"
    ;;
  *)
    echo "usage: bash scripts/slurm-hosts.sh start|stop|status|env|on HOST COMMAND..." >&2
    exit 2
    ;;
esac
