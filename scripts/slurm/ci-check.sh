#!/usr/bin/env bash
# CI: a sharded study through a real Slurm. Starts scripts/slurm/local-cluster.sh,
# submits a 3-of-14 chain study (exhaustive, 364 placements) as 4 array tasks
# and a merge through scripts/slurm/submit.sh, waits (at most
# QUELL_SLURM_TIMEOUT seconds, default 300), and checks that the merged
# results.json is byte-identical to a one-process `quell study` of the same
# config (results.json holds no timing fields). The cluster is stopped on
# every exit, failed checks included.
#
# The binary: $QUELL, else `cargo build -p quell-cli` (debug, which `cargo
# test --workspace` has already built). Needs root, or slurm-wlm and munge
# installed; the cluster lives in a fresh temporary folder unless
# QUELL_SLURM_DIR is set, on the first free pair of ports from 6817/6818 up
# unless QUELL_SLURMCTLD_PORT/QUELL_SLURMD_PORT are set.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
timeout_s=${QUELL_SLURM_TIMEOUT:-300}
shards=4
started=$SECONDS

say() { printf 'slurm ci-check: %s\n' "$*" >&2; }

if [[ -z ${QUELL:-} ]]; then
	say "building quell (cargo build -p quell-cli)"
	(cd "$root" && cargo build --quiet -p quell-cli)
	target=$(cd "$root" && cargo metadata --format-version 1 --no-deps |
		sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
	QUELL=$target/debug/quell
fi
[[ -x $QUELL ]] || {
	say "error: QUELL=$QUELL is not an executable"
	exit 1
}
export QUELL

work=$(mktemp -d "${TMPDIR:-/tmp}/quell-slurm-ci.XXXXXX")
# munged needs the folders above its socket searchable by all.
chmod 0755 "$work"
export QUELL_SLURM_DIR=${QUELL_SLURM_DIR:-$work/cluster}
# Free ports, so that a local cluster already running (on 6817/6818) is no obstacle.
if [[ -z ${QUELL_SLURMCTLD_PORT:-} && -z ${QUELL_SLURMD_PORT:-} ]]; then
	for ((port = 6817; port < 6917; port += 2)); do
		if [[ -z $(ss -Hltn "( sport = :$port or sport = :$((port + 1)) )" 2>/dev/null) ]]; then
			export QUELL_SLURMCTLD_PORT=$port QUELL_SLURMD_PORT=$((port + 1))
			break
		fi
	done
fi
ok=0
cleanup() {
	"$here/local-cluster.sh" stop || say "warning: local-cluster.sh stop failed"
	if ((ok)); then
		rm -rf "$work"
	else
		say "FAILED; the study's logs, then the cluster's (all kept in $work):"
		for f in "$work"/out/logs/* "$QUELL_SLURM_DIR"/log/*.log; do
			[[ -f $f ]] || continue
			echo "--- $f" >&2
			tail -n 30 "$f" >&2
		done
	fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# 13 masses between two walls: 14 elements, 3 actuators, C(14, 3) = 364 placements.
cat >"$work/chain.json" <<'EOF'
{
  "plant": {
    "chain": {
      "masses": [5, 4, 3, 3, 2, 2, 2, 2, 2, 3, 3, 4, 5],
      "stiffness": [1000, 900, 800, 700, 600, 500, 500, 500, 500, 600, 700, 800, 900, 1000],
      "damping": [0.5, 0.45, 0.4, 0.35, 0.3, 0.25, 0.25, 0.25, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5]
    }
  },
  "actuators": {"candidates": [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14], "count": 3},
  "control": {"dt": 0.001, "q": 1, "r": 0.01},
  "simulation": {"horizon": 2.0, "initial_state": [0.001, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, -0.001,
                                                   0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]},
  "criterion": "sum_abs_displacement",
  "search": {"strategy": "exhaustive"}
}
EOF

# Not eval "$(…)" directly: that would hide a failed start from set -e.
exports=$("$here/local-cluster.sh" start)
eval "$exports"

ids=$("$here/submit.sh" "$work/chain.json" "$work/out" "$shards" --time=10)
array=$(sed -n 's/^array //p' <<<"$ids")
merge=$(sed -n 's/^merge //p' <<<"$ids")
[[ -n $array && -n $merge ]] || {
	say "error: submit.sh printed no job ids: $ids"
	exit 1
}
say "submitted array job $array ($shards tasks) and merge job $merge"
deadline=$((SECONDS + timeout_s))

# While the one-process reference runs, Slurm works through the jobs.
(cd "$work" && "$QUELL" study --quiet --config chain.json --out one)

while [[ -n $(squeue -h -j "$array,$merge" -o %i 2>/dev/null) ]]; do
	if ((SECONDS >= deadline)); then
		squeue >&2 || true
		say "error: jobs not finished after ${timeout_s} s"
		exit 1
	fi
	sleep 1
done

state=$(scontrol show job "$merge" | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
if [[ $state != COMPLETED ]]; then
	scontrol -o show job "$array" |
		sed -n 's/.*ArrayTaskId=\([^ ]*\).*JobState=\([^ ]*\).*ExitCode=\([^ ]*\).*/task \1: \2, exit code \3/p' >&2 || true
	say "error: merge job $merge ended $state (not COMPLETED)"
	exit 1
fi
for ((i = 0; i < shards; i++)); do
	grep -q '"shard"' "$work/out/parts/$i/results.json" || {
		say "error: part $i has no shard results"
		exit 1
	}
done
if ! cmp "$work/out/results.json" "$work/one/results.json"; then
	diff "$work/out/results.json" "$work/one/results.json" | head -n 40 >&2 || true
	say "error: the merged results.json differs from the one-process run's"
	exit 1
fi
[[ -s $work/out/report.html && -s $work/out/table.md ]] || {
	say "error: the merge wrote no report.html or table.md"
	exit 1
}
ok=1
say "ok: $shards Slurm shards merged = one process (364 placements), $((SECONDS - started)) s"
