# shellcheck shell=bash
# Shared by scripts/slurm-local.sh (one node) and scripts/slurm-hosts.sh (two hosts made of Linux
# namespaces): the packages, a munged of its own, and process helpers. Sourced, not run.
#
# A test Slurm of these scripts never touches the machine's own Slurm or munge: its slurm.conf is
# its own file ($SLURM_CONF, under its state folder, never /etc/slurm), and so are its munge key and
# socket, its ports, its pid files and its state. It runs beside a Slurm that is already configured
# or running here.

die() { echo "$SLURM_SCRIPT: $*" >&2; exit 1; }
say() { echo "$SLURM_SCRIPT: $*" >&2; }

install_slurm_packages() {
  local missing=()
  for p in slurm-wlm slurmctld slurmd slurm-client munge; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
  done
  ((${#missing[@]} == 0)) && return 0
  say "installing ${missing[*]}"
  # The packages' maintainer scripts would start the machine's daemons through invoke-rc.d; without
  # systemd that must not happen (ours are started by the scripts). policy-rc.d exit 101 forbids it.
  local made_policy=0
  if [[ ! -e /usr/sbin/policy-rc.d ]]; then
    printf '#!/bin/sh\nexit 101\n' >/usr/sbin/policy-rc.d
    chmod 0755 /usr/sbin/policy-rc.d
    made_policy=1
  fi
  DEBIAN_FRONTEND=noninteractive apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  ((made_policy)) && rm -f /usr/sbin/policy-rc.d
  return 0
}

# True if process `pid` exists and is not a zombie (a killed daemon whose parent never reaps it, as
# when PID 1 is not an init, stays a zombie: it is dead).
alive() {
  local state
  state=$(ps -o stat= -p "$1" 2>/dev/null) || return 1
  [[ -n $state && $state != Z* ]]
}

# The pid in a pid file if that process is alive and is `name`; else nothing.
live_pid() {
  local file=$1 name=$2 pid
  [[ -s $file ]] || return 1
  pid=$(<"$file")
  [[ $pid =~ ^[0-9]+$ ]] && [[ -r /proc/$pid/comm ]] && [[ $(</proc/$pid/comm) == "$name" ]] || return 1
  alive "$pid" || return 1
  echo "$pid"
}

# Stops the process of a pid file (SIGTERM, SIGKILL after 15 s) and removes the file.
stop_pidfile() {
  local file=$1 name=$2 pid
  pid=$(live_pid "$file" "$name") || { rm -f "$file"; return 0; }
  kill -TERM "$pid" 2>/dev/null || true
  for _ in $(seq 150); do alive "$pid" || break; sleep 0.1; done
  if alive "$pid"; then
    say "$name (pid $pid) did not stop in 15 s: SIGKILL"
    kill -KILL "$pid" 2>/dev/null || true
  fi
  rm -f "$file"
}

# A munged of our own: key, socket, pid, log and seed under STATE and RUN (folders owned by munge,
# as munged checks). munge_setup STATE RUN; then $MUNGE_SOCKET is its socket.
munge_setup() {
  local state=$1 run=$2
  install -d -o munge -g munge -m 0700 "$state/munge"
  install -d -o munge -g munge -m 0755 "$run/munge"
  if [[ ! -s $state/munge/munge.key ]]; then
    mungekey --create --keyfile="$state/munge/munge.key.new" && mv -f "$state/munge/munge.key.new" "$state/munge/munge.key"
  fi
  chown munge:munge "$state/munge/munge.key"
  chmod 0400 "$state/munge/munge.key"
  MUNGE_SOCKET=$run/munge/munge.socket
}

munge_start() {
  local state=$1 run=$2
  if live_pid "$run/munge/munged.pid" munged >/dev/null; then return 0; fi
  rm -f "$MUNGE_SOCKET" "$MUNGE_SOCKET.lock" "$run/munge/munged.pid"  # left by a killed munged
  runuser -u munge -- munged --socket="$MUNGE_SOCKET" --key-file="$state/munge/munge.key" \
    --pid-file="$run/munge/munged.pid" --log-file="$state/munge/munged.log" \
    --seed-file="$state/munge/munged.seed"
  for _ in $(seq 50); do [[ -s $run/munge/munged.pid ]] && break; sleep 0.1; done
  munge --socket="$MUNGE_SOCKET" -n | unmunge --socket="$MUNGE_SOCKET" >/dev/null ||
    die "munge does not work (see $state/munge/munged.log)"
}

munge_stop() { stop_pidfile "$1/munge/munged.pid" munged; }

# A TCP port that nothing listens on here, from `first` up (ss: iproute2).
free_port() {
  local p=$1
  while ss -Hltn "sport = :$p" 2>/dev/null | grep -q .; do p=$((p + 1)); done
  echo "$p"
}

# slurm_conf_common SUFFIX: the slurm.conf lines both test Slurms share (munge on our own socket, one
# CPU per task, no cgroups, state, pid and log files under $STATE and $RUN). SUFFIX '' for one slurmd
# (slurmd.pid, spool/), '-%n' for a slurmd per node (slurmd-node1.pid, spool/node1/).
slurm_conf_common() {
  local suffix=$1 spool=$STATE/spool
  [[ -n $suffix ]] && spool=$STATE/spool/%n
  cat <<EOC
AuthType=auth/munge
AuthInfo=socket=$MUNGE_SOCKET
CredType=cred/munge
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobCompType=jobcomp/filetxt
JobCompLoc=$STATE/log/jobcomp.txt
MailProg=/bin/true
ReturnToService=2
SlurmUser=slurm
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$spool
SlurmctldPidFile=$RUN/slurm/slurmctld.pid
SlurmdPidFile=$RUN/slurmd$suffix.pid
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd$suffix.log
PlugStackConfig=$STATE/plugstack.conf
EOC
}
