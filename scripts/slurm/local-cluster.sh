#!/usr/bin/env bash
# A real single-node Slurm on localhost, for trying scripts/slurm/submit.sh and
# for CI (scripts/slurm/ci-check.sh):
#
#   eval "$(scripts/slurm/local-cluster.sh start)"   # prints: export SLURM_CONF=…
#   scripts/slurm/local-cluster.sh status
#   scripts/slurm/local-cluster.sh stop
#
# Debian's slurm-wlm and munge packages (installed with apt-get when missing).
# Everything — slurm.conf, the munge key and socket, spool and state, logs,
# pid files — lives under ${QUELL_SLURM_DIR:-/tmp/quell-slurm}; nothing in
# /etc is read or written. munged, slurmctld and slurmd run in the foreground
# of their own sessions; the pids this script records ($dir/pids/) are the
# daemons themselves, and `stop` signals exactly those. No cgroups
# (proctrack/linuxproc, task/none), so it runs in containers.
#
# Ports: QUELL_SLURMCTLD_PORT (6817) and QUELL_SLURMD_PORT (6818).
# `start` prints only the export line on stdout; everything else is stderr.
set -euo pipefail

dir=${QUELL_SLURM_DIR:-/tmp/quell-slurm}
# slurm.conf needs absolute paths.
[[ $dir == /* ]] || dir=$PWD/$dir
dir=${dir%/}
ctld_port=${QUELL_SLURMCTLD_PORT:-6817}
slurmd_port=${QUELL_SLURMD_PORT:-6818}
conf=$dir/slurm.conf
socket=$dir/munge/munge.socket
daemons=(munged slurmctld slurmd)

log() { printf 'local-cluster: %s\n' "$*" >&2; }
die() {
	log "error: $*"
	exit 1
}

usage() {
	echo "usage: $0 start|stop|status" >&2
	exit 2
}

# The pid recorded for a daemon if that process is still the daemon we started
# (same binary, our config folder on its command line; not a zombie).
running_pid() {
	local name=$1 pid state
	[[ -r $dir/pids/$name ]] || return 1
	pid=$(<"$dir/pids/$name")
	[[ $pid =~ ^[0-9]+$ ]] || return 1
	[[ -r /proc/$pid/cmdline ]] || return 1
	state=$(awk '{print $3}' "/proc/$pid/stat" 2>/dev/null) || return 1
	[[ $state != Z ]] || return 1
	local cmd
	cmd=$(tr '\0' ' ' 2>/dev/null <"/proc/$pid/cmdline") || return 1
	[[ $cmd == *"$name"* && $cmd == *"$dir"* ]] || return 1
	echo "$pid"
}

install_packages() {
	if command -v munged >/dev/null && command -v slurmctld >/dev/null &&
		command -v slurmd >/dev/null && command -v sbatch >/dev/null; then
		return
	fi
	[[ $(id -u) -eq 0 ]] || die "slurm-wlm and munge are not installed and this is not root: apt-get install slurm-wlm munge"
	log "installing slurm-wlm and munge with apt-get"
	export DEBIAN_FRONTEND=noninteractive
	if ! apt-cache show slurm-wlm munge >/dev/null 2>&1; then
		apt-get update -q >&2
	fi
	apt-get install -y -q --no-install-recommends slurm-wlm munge >&2
}

port_busy() {
	[[ -n $(ss -Hltn "sport = :$1" 2>/dev/null) ]]
}

write_config() {
	local node=$1 hw user
	# `slurmd -C`'s first line: NodeName=… CPUs=… Boards=… … RealMemory=…
	hw=$(slurmd -C | head -n 1 | sed 's/^NodeName=[^ ]* //')
	[[ $hw == *CPUs=* && $hw == *RealMemory=* ]] || die "cannot read this machine's CPUs and memory from 'slurmd -C'"
	user=$(id -un)
	cat >"$conf" <<EOF
# Written by scripts/slurm/local-cluster.sh; rewritten on every start.
ClusterName=quell-local
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
CredType=cred/munge
# auth/munge and cred/munge both use the munged this script starts.
AuthInfo=socket=$socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
# No cgroups: works inside containers.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
MailProg=/bin/true
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
ReturnToService=2
# A job whose dependency can no longer be met (a failed array) is cancelled,
# not left pending for ever.
DependencyParameters=kill_invalid_depend
NodeName=$node NodeAddr=127.0.0.1 $hw State=UNKNOWN
PartitionName=debug Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
}

# Starts a daemon (its argv) in the foreground of its own session, records its pid.
launch() {
	local name=$1
	shift
	# setsid does not fork here (a background child is not a group leader),
	# so $! is the daemon's pid.
	setsid "$@" </dev/null >>"$dir/log/$name.out" 2>&1 &
	echo $! >"$dir/pids/$name"
	started+=("$name")
	sleep 0.2
	running_pid "$name" >/dev/null ||
		die "$name did not start: $(tail -n 1 "$dir/log/$name.out") (all of it in $dir/log/$name.out)"
	log "$name started (pid $(<"$dir/pids/$name"))"
}

wait_for() {
	local what=$1 seconds=$2
	shift 2
	local deadline=$((SECONDS + seconds))
	until "$@" >/dev/null 2>&1; do
		((SECONDS < deadline)) || return 1
		sleep 1
	done
	log "$what"
}

munge_works() { munge -n -S "$socket" | unmunge -S "$socket"; }

no_jobs() { [[ -z $(squeue -h -o %i) ]]; }

node_idle() {
	[[ $(sinfo -h -n "$1" -o %T 2>/dev/null) == idle ]]
}

start() {
	# A Unix socket's path has at most 107 bytes.
	((${#socket} <= 107)) || die "QUELL_SLURM_DIR is too long for munged's socket ($socket); use a shorter one"
	install_packages
	local node ctld=1 slurmd=1
	node=$(hostname -s)
	export SLURM_CONF=$conf
	running_pid slurmctld >/dev/null && ctld=0
	running_pid slurmd >/dev/null && slurmd=0
	if ((ctld)) && port_busy "$ctld_port"; then
		die "port $ctld_port is in use (another slurmctld?); set QUELL_SLURMCTLD_PORT"
	fi
	if ((slurmd)) && port_busy "$slurmd_port"; then
		die "port $slurmd_port is in use (another slurmd?); set QUELL_SLURMD_PORT"
	fi
	mkdir -p "$dir"/{munge,state,spool,log,run,pids}
	# munged wants every folder above its socket searchable by all (the key
	# itself is 0400); mktemp -d makes 0700 ones.
	chmod 0755 "$dir" "$dir/munge"
	# A failed start stops what it started.
	trap 'if (($? != 0)); then stop_started; fi' EXIT

	if pid=$(running_pid munged); then
		log "munged already running (pid $pid)"
	else
		if [[ ! -s $dir/munge/munge.key ]]; then
			mungekey --create --keyfile="$dir/munge/munge.key" 2>/dev/null ||
				dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
			chmod 0400 "$dir/munge/munge.key"
		fi
		rm -f "$socket" "$socket.lock"
		launch munged munged --foreground --socket="$socket" \
			--key-file="$dir/munge/munge.key" --pid-file="$dir/run/munged.pid" \
			--log-file="$dir/log/munged.log" --seed-file="$dir/munge/munged.seed"
		wait_for "munged answers on $socket" 10 munge_works ||
			die "munged does not answer on $socket; see $dir/log/munged.log"
	fi

	# Only rewritten while both are down, so running ones keep their config.
	if ((ctld && slurmd)); then write_config "$node"; fi
	if ((ctld)); then
		launch slurmctld slurmctld -D -f "$conf"
	else
		log "slurmctld already running (pid $(running_pid slurmctld))"
	fi
	if ((slurmd)); then
		launch slurmd slurmd -D -f "$conf" -N "$node"
	else
		log "slurmd already running (pid $(running_pid slurmd))"
	fi

	wait_for "node $node is idle in partition debug" 60 node_idle "$node" || {
		sinfo -N -l >&2 || true
		die "node $node is not idle after 60 s; see $dir/log/"
	}
	trap - EXIT
	echo "export SLURM_CONF=$conf"
}

stop_daemon() {
	local name=$1 pid
	if ! pid=$(running_pid "$name"); then
		rm -f "$dir/pids/$name"
		return 0 # not bare: in an EXIT trap that returns the exit status
	fi
	kill -TERM "$pid" 2>/dev/null || true
	local deadline=$((SECONDS + 30))
	while running_pid "$name" >/dev/null; do
		if ((SECONDS >= deadline)); then
			log "$name (pid $pid) still running after 30 s: SIGKILL"
			kill -KILL "$pid" 2>/dev/null || true
			sleep 1
			break
		fi
		sleep 0.2
	done
	rm -f "$dir/pids/$name"
	log "$name stopped (pid $pid)"
}

# The daemons this invocation started, newest last (for a failed start).
started=()
stop_started() {
	local i
	for ((i = ${#started[@]} - 1; i >= 0; i--)); do
		stop_daemon "${started[i]}"
	done
}

stop() {
	export SLURM_CONF=$conf
	# Jobs still running would leave their slurmstepd behind slurmd.
	local jobs=()
	if running_pid slurmctld >/dev/null; then
		mapfile -t jobs < <(squeue -h -o %i 2>/dev/null)
	fi
	if ((${#jobs[@]})); then
		log "cancelling this cluster's jobs: ${jobs[*]}"
		scancel --full --quiet "${jobs[@]}" 2>/dev/null || true
		wait_for "no jobs left" 20 no_jobs || log "jobs still listed; stopping anyway"
	fi
	local i
	for ((i = ${#daemons[@]} - 1; i >= 0; i--)); do
		stop_daemon "${daemons[i]}"
	done
}

status() {
	local name pid down=0
	for name in "${daemons[@]}"; do
		if pid=$(running_pid "$name"); then
			log "$name running (pid $pid)"
		else
			log "$name not running"
			down=1
		fi
	done
	if ((!down)); then
		SLURM_CONF=$conf sinfo >&2 || down=1
		log "export SLURM_CONF=$conf"
	fi
	return "$down"
}

[[ $# -eq 1 ]] || usage
case $1 in
start) start ;;
stop) stop ;;
status) status ;;
*) usage ;;
esac
