#!/usr/bin/env bash
# SIGINT and SIGTERM as a user or a batch system sends them: the run stops
# after the current step with exit code 130/143, a final checkpoint (when
# configured), a valid PVD that lists only whole files, summary.json with
# "status": "interrupted", and one line on stderr; the checkpoint resumes.
# Usage: interruption_test.sh LAMELLA_BINARY SOURCE_DIR
set -u
lamella=$1
src=$2
source "$(dirname "$0")/shell_checks.sh"

scene=$src/prm/capillary_waves_square.prm
dt=0.01
# A run far longer than the test: only a signal ends it.
long_run=(-s "Simulation/End time=1000" -s "Mesh/Rectangle/Subdivisions=24,24"
          -s "Output/Interval=20" -s "Images/Interval=0")

# The PVD is complete and every file it lists exists whole (a VTU cut short
# lacks its closing tag).
pvd_valid() {
  local pvd=$1 dir f n=0
  dir=$(dirname "$pvd")
  tail -c 200 "$pvd" | grep -q "</VTKFile>" || return 1
  for f in $(grep -o 'file="[^"]*"' "$pvd" | sed 's/file="//; s/"$//'); do
    tail -c 100 "$dir/$f" 2> /dev/null | grep -q "</VTKFile>" || return 1
    n=$((n + 1))
  done
  [ $n -gt 0 ]
}

json_field() { # json_field FILE KEY: a top-level number or string of summary.json
  sed -n "s/^  \"$2\": \"\{0,1\}\([^\",]*\)\"\{0,1\},\{0,1\}\$/\1/p" "$1"
}

final_step() { # the step of summary.json's "final" row
  sed -n 's/^  "final": {"step": \([0-9]*\),.*/\1/p' "$1"
}

# wait_for FILE: up to 60 s for the run to have written FILE.
wait_for() {
  for _ in $(seq 600); do
    [ -e "$1" ] && return 0
    sleep 0.1
  done
  return 1
}

# interrupt NAME SIGNAL CODE CHECKPOINT_INTERVAL
interrupt() {
  local name=$1 signal=$2 code=$3 interval=$4 dir=$work/$1
  "$lamella" "$scene" -s "Output/Directory=$dir" -s "Output/Checkpoint interval=$interval" \
    "${long_run[@]}" > "$work/$name.out" 2> "$work/$name.err" &
  local pid=$!
  if ! wait_for "$dir/capillary_waves_square.pvd"; then
    fail "$name: the run never wrote its first output"
    kill -KILL $pid
    return
  fi
  sleep 1
  kill -"$signal" $pid
  wait $pid
  local rc=$?
  local lines
  lines=$(wc -l < "$work/$name.err")
  if [ $rc -eq "$code" ] && [ "$lines" -eq 1 ] && grep -q "interrupted by SIG$signal after step" "$work/$name.err"; then
    pass "$name: exit $rc, one line: $(cat "$work/$name.err")"
  else
    fail "$name: exit $rc (want $code), $lines stderr line(s):"
    cat "$work/$name.err"
  fi
  [ "$(json_field "$dir/summary.json" status)" = interrupted ] && pass "$name: summary.json status interrupted" \
    || fail "$name: summary.json status is '$(json_field "$dir/summary.json" status)'"
  pvd_valid "$dir/capillary_waves_square.pvd" && pass "$name: PVD valid, every listed VTU whole" \
    || fail "$name: PVD or a VTU it lists is broken"
  local steps last_row
  steps=$(json_field "$dir/summary.json" steps)
  last_row=$(tail -1 "$dir/diagnostics.csv" | cut -d, -f1)
  [ "$last_row" = "$steps" ] && pass "$name: diagnostics.csv ends at the stopping step $steps" \
    || fail "$name: diagnostics.csv ends at step $last_row, the run stopped at $steps"
  [ "$(final_step "$dir/summary.json")" = "$steps" ] \
    && pass "$name: summary.json final row is the stopping step" || fail "$name: summary.json final row"
  ls "$dir"/*.tmp > /dev/null 2>&1 && fail "$name: temporary files left: $(ls "$dir"/*.tmp)" \
    || pass "$name: no temporary files left"
  if [ "$interval" -gt 0 ]; then
    local more=$((steps + 7))
    "$lamella" --resume "$dir" -s "Simulation/End time=$(awk "BEGIN { print $more * $dt }")" \
      > "$work/$name.resume" 2>&1
    rc=$?
    [ $rc -eq 0 ] && [ "$(json_field "$dir/summary.json" steps)" = "$more" ] \
      && [ "$(json_field "$dir/summary.json" resumed_from_step)" = "$steps" ] \
      && pass "$name: resumed from step $steps to $more" \
      || { fail "$name: resume exit $rc"; cat "$work/$name.resume"; }
  else
    grep -q "no checkpoint written" "$work/$name.err" && pass "$name: says no checkpoint was configured" \
      || fail "$name: does not say that there is no checkpoint"
  fi
}

interrupt sigterm TERM 143 25
interrupt sigint INT 130 25
interrupt sigterm_without_checkpoint TERM 143 0

finish
