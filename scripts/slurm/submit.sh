#!/usr/bin/env bash
# One quell study as a Slurm array job of N shards, then its merge:
#
#   scripts/slurm/submit.sh CONFIG OUT N [sbatch options…]
#
# * array job `quell-study`, tasks 0 … N−1: each runs
#     quell study --quiet --config CONFIG --out OUT/parts/$SLURM_ARRAY_TASK_ID --shard auto
# * job `quell-merge`, --dependency=afterok on the whole array (cancelled if a
#   task fails): quell merge OUT/parts/0 … OUT/parts/N−1, whose outputs
#   (results.json, table.md, figures, trajectories, report.html) end up in OUT
#   beside parts/ and logs/.
#
# Both jobs run in CONFIG's folder and log to OUT/logs/ (an fe_model's file
# names are relative to CONFIG's folder wherever they run: the parts record it
# for the merge). CONFIG, OUT and
# the quell binary ($QUELL, else `quell` on PATH) are made absolute here, so
# they must be on a filesystem the compute nodes share. Extra arguments
# (--partition, --time, --cpus-per-task, --account, …) go to both sbatch calls.
# Each task runs RAYON_NUM_THREADS=$SLURM_CPUS_PER_TASK (1 without
# --cpus-per-task) search threads unless RAYON_NUM_THREADS is set.
#
# Prints `array <job id>` and `merge <job id>` on stdout.
# Exit status 2 on bad arguments, 1 when sbatch fails.
set -euo pipefail

usage() {
	echo "usage: $0 CONFIG OUT N [sbatch options…]" >&2
	[[ $# -eq 0 ]] || echo "error: $*" >&2
	exit 2
}

[[ $# -ge 3 ]] || usage "expected CONFIG, OUT and N"
config=$1 out=$2 n=$3
shift 3
[[ $n =~ ^[1-9][0-9]*$ ]] || usage "N must be a positive integer (the number of shards), got '$n'"
[[ -f $config && -r $config ]] || usage "config '$config' is not a readable file"
command -v sbatch >/dev/null || usage "sbatch not found: run this where Slurm's commands are (SLURM_CONF set?)"

quell=${QUELL:-quell}
if [[ $quell == */* ]]; then
	[[ -x $quell && -f $quell ]] || usage "QUELL='$quell' is not an executable file"
	quell=$(realpath "$quell")
else
	resolved=$(command -v "$quell") || usage "'$quell' is not on PATH: cargo install --path crates/cli, or set QUELL"
	quell=$(realpath "$resolved")
fi

config=$(realpath "$config")
workdir=$(dirname "$config")
mkdir -p "$out/parts" "$out/logs"
out=$(realpath "$out")

# The job scripts are written here with every path already quoted in, and
# given to sbatch on stdin.
study_script=$(
	cat <<EOF
#!/usr/bin/env bash
set -eu
export RAYON_NUM_THREADS=\${RAYON_NUM_THREADS:-\${SLURM_CPUS_PER_TASK:-1}}
exec $(printf '%q' "$quell") study --quiet --config $(printf '%q' "$config") \\
	--out $(printf '%q' "$out/parts")/"\$SLURM_ARRAY_TASK_ID" --shard auto
EOF
)
# quell merge replaces its --out folder whole (and refuses one that holds
# anything but a study), so it writes beside parts/ and logs/ into OUT/.merged,
# whose entries then replace their namesakes in OUT.
merge_script=$(
	cat <<EOF
#!/usr/bin/env bash
set -eu
out=$(printf '%q' "$out")
parts=()
for ((i = 0; i < $n; i++)); do parts+=("\$out/parts/\$i"); done
rm -rf "\$out/.merged" # left by an interrupted merge job
$(printf '%q' "$quell") merge --quiet --out "\$out/.merged" "\${parts[@]}"
for entry in "\$out"/.merged/*; do
	case \${entry##*/} in parts | logs)
		echo "error: quell merge wrote \$entry, which would replace OUT's own" >&2
		exit 1
		;;
	esac
	rm -rf "\$out/\${entry##*/}"
	mv "\$entry" "\$out/"
done
rmdir "\$out/.merged"
EOF
)

submit() {
	local id
	id=$(sbatch --parsable "$@") || exit 1
	# --parsable prints "id" or "id;cluster".
	echo "${id%%;*}"
}

array=$(submit --job-name=quell-study --array="0-$((n - 1))" --chdir="$workdir" \
	--output="$out/logs/study-%A_%a.out" "$@" <<<"$study_script")
if ! merge=$(submit --job-name=quell-merge --dependency="afterok:$array" --kill-on-invalid-dep=yes \
	--chdir="$workdir" --output="$out/logs/merge-%j.out" "$@" <<<"$merge_script"); then
	echo "error: the merge job was not submitted; cancelling array job $array" >&2
	scancel "$array" || true
	exit 1
fi
echo "array $array"
echo "merge $merge"
echo "logs in $out/logs; the merged study will be in $out" >&2
