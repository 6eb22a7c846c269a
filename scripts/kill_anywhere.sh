#!/usr/bin/env bash
# run.sh killed at any point and run again completes: on a fresh clone of this checkout (in
# DIR, default a new temporary folder), SIGKILL run.sh's whole process group at eight moments
# (setup, the paper analysis, the start of training, after the 200k and 500k checkpoints, as the
# final agent appears, during the evaluation, during the sizing), run it again after each, and
# finally let it run to the end. Takes about as long as run.sh plus a few minutes.
#   bash scripts/kill_anywhere.sh [DIR]
set -u
src="$(cd "$(dirname "$0")/.." && pwd)"
dir="${1:-$(mktemp -d)/clone}"
git clone -q "$src" "$dir" && cd "$dir" || exit 1
log="$dir/kill_anywhere.log"; : > "$log"
attempt() {  # $1: label; $2: a condition checked every 2 s: kill when it holds
  setsid bash run.sh > "$dir/run_$1.txt" 2>&1 &
  local pid=$! start; start=$(date +%s)
  while kill -0 $pid 2>/dev/null; do
    if eval "$2"; then
      kill -9 -- -$pid 2>/dev/null; wait $pid 2>/dev/null
      echo "killed at '$1' after $(( $(date +%s) - start )) s" | tee -a "$log"; return
    fi
    sleep 2
  done
  wait $pid; echo "'$1': run.sh ended by itself with status $?" | tee -a "$log"
}
latest=runs/default/checkpoints/latest.json
attempt setup  '[ -d .venv/lib ] && [ $(( $(date +%s) - start )) -ge 25 ]'
attempt paper  'pgrep -f "exo_rl.studies.paper" >/dev/null && sleep 15'
attempt start  '[ -f runs/default/config.yaml ]'
attempt ckpt   'grep -q "\"steps\": 200000" $latest 2>/dev/null'
attempt mid    'grep -q "\"steps\": 500000" $latest 2>/dev/null'
attempt final  '[ -f runs/default/final_model.zip ]'
attempt eval   'pgrep -f "evaluate.py --run" >/dev/null && sleep 10'
attempt sizing 'grep -q "sizing walks" "$dir/run_sizing.txt" 2>/dev/null'
setsid bash run.sh > "$dir/run_last.txt" 2>&1
status=$?
echo "the last run.sh: status $status" | tee -a "$log"
exit $status
