#!/usr/bin/env bash
# Every program does what its command line says, or refuses it: --help
# prints usage (exit 0) wherever it stands, and an unknown option, an
# option without its value, a bad value or a stray argument is refused with
# one line on stderr and a non-zero exit before any work. Nothing runs
# here: the programs are started from an empty folder, which must stay
# empty, and the tracked doc/data must not change (a benchmark writes CSV
# only where --csv/--csv-dir says).
# Usage: program_arguments_test.sh SOURCE_DIR PROGRAM...
set -u
src=$(cd "$1" && pwd)
shift
source "$(dirname "$0")/shell_checks.sh"
mkdir "$work/cwd"
data_sum() { (cd "$src/doc/data" && find . -type f -exec md5sum {} + | sort | md5sum); }
data_before=$(data_sum)

# launch PROGRAM ARGS...: run from the empty folder; a program that ignored
# its arguments and started working is stopped after 30 s.
launch() {
  (cd "$work/cwd" && timeout 30 "$@" > "$work/out" 2> "$work/err")
}

# expect_usage NAME PROGRAM ARGS...
expect_usage() {
  local name=$1
  shift
  launch "$@"
  local rc=$?
  if [ $rc -eq 0 ] && grep -q "^usage: " "$work/out"; then
    pass "$name: $(basename "$1") ${*:2}: usage, exit 0"
  else
    fail "$name: $(basename "$1") ${*:2}: exit $rc (want 0 and usage):"
    head -5 "$work/out" "$work/err"
  fi
}

# expect_refusal NAME PROGRAM ARGS...: one stderr line, non-zero, and no
# case, step or table on stdout.
expect_refusal() {
  local name=$1
  shift
  launch "$@"
  local rc=$?
  local lines
  lines=$(wc -l < "$work/err")
  if [ $rc -ne 0 ] && [ $rc -ne 124 ] && [ "$lines" -eq 1 ] && [ ! -s "$work/out" ]; then
    pass "$name: $(basename "$1") ${*:2}: exit $rc, $(cat "$work/err")"
  else
    fail "$name: $(basename "$1") ${*:2}: exit $rc (124: still running after 30 s), $lines stderr line(s) (want 1), stdout:"
    head -5 "$work/out" "$work/err"
  fi
}

for program in "$@"; do
  name=$(basename "$program")
  [ -x "$program" ] || { fail "$name: no such program $program"; continue; }
  case $name in
    lamella)
      expect_usage "help" "$program" --help
      expect_usage "help where --resume's value should be" "$program" --resume --help
      expect_refusal "unknown option" "$program" "$src/prm/newton_pattern.prm" --frobnicate
      expect_refusal "--resume without its folder" "$program" --resume
      expect_refusal "-s without its entry" "$program" "$src/prm/newton_pattern.prm" -s
      expect_refusal "--print-parameters with a scene" "$program" --print-parameters "$src/prm/newton_pattern.prm"
      ;;
    lamella-*)
      # The issue's case: a --help after a complete pair used to run the
      # whole benchmark and overwrite doc/data.
      valid=(--source-dir "$src")
      [ "$name" = lamella-benchmark ] && valid=(--max-vertices 1000)
      expect_usage "help after a valid option" "$program" "${valid[@]}" --help
      # The CSV option's default, as --help shows it from the variable: none.
      csv=$(grep -o -- "^  --csv[a-z-]* [A-Z]*" "$work/out" | sed 's/^  //')
      grep -A1 -- "^  $csv\$" "$work/out" | grep -q "(default: none)" \
        && pass "$name: '$csv' writes nothing unless given (default: none)" \
        || { fail "$name: the CSV option '$csv' has a default:"; grep -A1 -- "--csv" "$work/out"; }
      expect_refusal "unknown option" "$program" "${valid[@]}" --frobnicate
      expect_refusal "the CSV option without its value" "$program" "${valid[@]}" ${csv% *}
      ;;
    fuzz_replay_*)
      # One source (fuzz/replay_main.cc); the mesh readers' replays start
      # slowly under ASan, so only fuzz_replay_parameters is refused below.
      expect_usage "help" "$program" --help
      ;;
    *)
      # A test runner: an unknown argument must not run the known case
      # beside it either (runner_rejects_unknown_case: a bogus case name).
      expect_usage "help" "$program" --help
      first=$(sed -n 's/^cases: \([^ ]*\).*/\1/p' "$work/out")
      [ -n "$first" ] && pass "$name: --help lists the cases (first: $first)" || fail "$name: --help lists no cases"
      expect_refusal "unknown option beside a known case" "$program" "$first" --frobnicate
      ;;
  esac
done

# What the benchmarks share (benchmarks/benchmark_options.h), once.
flow=""
replay=""
for program in "$@"; do
  case $(basename "$program") in
    lamella-flow-benchmark) flow=$program ;;
    fuzz_replay_parameters) replay=$program ;;
  esac
done
if [ -n "$flow" ]; then
  expect_refusal "--source-dir without its value" "$flow" --source-dir --max-vertices 1000
  expect_refusal "a source folder that is none" "$flow" --source-dir "$work/cwd"
  expect_refusal "a stray argument" "$flow" "$src"
  expect_refusal "a bad number" "$flow" --source-dir "$src" --max-vertices lots
  expect_refusal "an unknown part to skip" "$flow" --source-dir "$src" --skip everything
fi
if [ -n "$replay" ]; then
  expect_refusal "unknown option" "$replay" --frobnicate "$src/fuzz/corpus"
  expect_refusal "nothing to replay" "$replay"
fi

left=$(ls -A "$work/cwd")
[ -z "$left" ] && pass "nothing was written into the working folder" || fail "written into the working folder: $left"
[ "$(data_sum)" = "$data_before" ] && pass "doc/data unchanged" || fail "doc/data changed"

finish
