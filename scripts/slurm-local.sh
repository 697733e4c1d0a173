#!/usr/bin/env bash
# A single-node Slurm (with munge) on this machine, for trying and testing `refshape sweep --engine
# slurm`: Debian 12 as root, without systemd (the daemons are started and stopped here, by pid).
#
#   bash scripts/slurm-local.sh start    installs the packages if absent, configures one node (this
#                                        host, 127.0.0.1, its CPUs, 90 % of its memory), starts its
#                                        munged, slurmctld and slurmd, waits until the node is idle
#   bash scripts/slurm-local.sh stop     stops the daemons it started (SIGTERM, SIGKILL after 15 s)
#   bash scripts/slurm-local.sh status   prints the node state; exit 0 if it is up
#   bash scripts/slurm-local.sh env      prints `export SLURM_CONF=...`: the client commands
#                                        (sbatch, squeue, ...) talk to this Slurm only with it
#
# Everything it writes is its own, so it runs beside a Slurm or munge that is already configured
# or running on the machine and never changes them: /var/lib/refshape-slurm-local (slurm.conf,
# state, spool, logs, its munge key), /run/refshape-slurm-local (pid files, its munge socket); its
# ports are 16817/16818 (or the next free ones when it is first configured). /etc/slurm and
# /etc/munge are never read or written. Only /etc/hosts may get a line for this host's name, if
# that name does not resolve (slurmd needs it). Idempotent: `start` on a running one leaves it
# running (and waits for the node); `stop` when nothing runs does nothing.
set -euo pipefail
cd "$(dirname "$0")/.."
SLURM_SCRIPT=slurm-local
source scripts/slurm-lib.sh

readonly STATE=/var/lib/refshape-slurm-local
readonly RUN=/run/refshape-slurm-local
readonly CONF=$STATE/slurm.conf
readonly MARK="# written by refshape scripts/slurm-local.sh"

node_name() { hostname -s; }

configure() {
  local node cpus mem ctld_port slurmd_port
  node=$(node_name)
  getent hosts "$node" >/dev/null || echo "127.0.0.1 $node  $MARK" >>/etc/hosts
  install -d -m 0755 "$STATE" "$STATE/spool" "$RUN"
  munge_setup "$STATE" "$RUN"
  # slurmctld runs as the slurm user: its state and logs are written as slurm.
  install -d -o slurm -g slurm -m 0755 "$STATE/ctld" "$STATE/log" "$RUN/slurm"
  if [[ -e $CONF ]] && ! grep -qF "$MARK" "$CONF"; then
    die "$CONF exists and was not written by this script; not replaced"
  fi
  # The ports chosen when it was first configured (a running slurmctld holds them now).
  ctld_port=$(sed -n 's/^SlurmctldPort=//p' "$CONF" 2>/dev/null || true)
  slurmd_port=$(sed -n 's/^SlurmdPort=//p' "$CONF" 2>/dev/null || true)
  [[ -n $ctld_port ]] || ctld_port=$(free_port 16817)
  [[ -n $slurmd_port ]] || slurmd_port=$(free_port $((ctld_port + 1)))
  cpus=$(nproc)
  # Declaring more memory than the host has drains the node: 90 % of what slurmd measures.
  mem=$(slurmd -C 2>/dev/null | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p')
  mem=$(( ${mem:-1024} * 9 / 10 ))
  local conf
  conf=$(cat <<EOC
$MARK
ClusterName=refshape-local
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
$(slurm_conf_common '')
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOC
)
  : >"$STATE/plugstack.conf"  # no SPANK plugins (not the machine's /etc/slurm/plugstack.conf)
  # Rewritten only when it changed (a running slurmctld keeps the one it read).
  if [[ ! -e $CONF ]] || [[ $(cat "$CONF") != "$conf" ]]; then
    printf '%s\n' "$conf" >"$CONF.tmp.$$" && mv -f "$CONF.tmp.$$" "$CONF"
  fi
}

start_slurm() {
  export SLURM_CONF=$CONF
  live_pid "$RUN/slurm/slurmctld.pid" slurmctld >/dev/null || slurmctld -f "$CONF"
  live_pid "$RUN/slurmd.pid" slurmd >/dev/null || slurmd -f "$CONF"
  local node state
  node=$(node_name)
  for _ in $(seq 100); do scontrol ping 2>/dev/null | grep -q UP && break; sleep 0.1; done
  scontrol ping | grep -q UP || die "slurmctld does not answer (see $STATE/log/slurmctld.log)"
  local resumed=0
  for _ in $(seq 200); do
    state=$(sinfo -h -n "$node" -o %t 2>/dev/null | head -1)
    case $state in
      idle|mix|alloc) say "node $node $state (SLURM_CONF=$CONF)"; return 0 ;;
      drain*|down*)
        if ((resumed == 0)); then scontrol update nodename="$node" state=resume || true; resumed=1; fi ;;
    esac
    sleep 0.1
  done
  die "node $node is '$state', not idle (see $STATE/log/slurmd.log)"
}

[[ ${1:-} == env ]] && { echo "export SLURM_CONF=$CONF"; exit 0; }
[[ $(id -u) == 0 ]] || die "must run as root (it installs packages and starts daemons)"
case ${1:-} in
  start)
    install_slurm_packages
    configure
    munge_start "$STATE" "$RUN"
    start_slurm
    ;;
  stop)
    stop_pidfile "$RUN/slurmd.pid" slurmd
    stop_pidfile "$RUN/slurm/slurmctld.pid" slurmctld
    munge_stop "$RUN"
    say "stopped"
    ;;
  status)
    live_pid "$RUN/slurm/slurmctld.pid" slurmctld >/dev/null || die "slurmctld is not running"
    SLURM_CONF=$CONF sinfo -h -n "$(node_name)" -o '%n %t %c CPUs'
    ;;
  *)
    echo "usage: bash scripts/slurm-local.sh start|stop|status|env" >&2
    exit 2
    ;;
esac
