#!/usr/bin/env bash
# lamella --study as a user meets it: a 3-run convergence study of a
# standing thickness wave (mesh and time step refined together), its printed
# table, CSV, observed order and gnuplot chart; bad --study input gives one
# line and exit 1; the README's study examples are what lamella prints.
# Usage: study_test.sh LAMELLA_BINARY SOURCE_DIR
set -u
lamella=$(realpath "$1")
src=$2
source "$(dirname "$0")/shell_checks.sh"

# The (2,1) mode of a 10 cm square film, Crank-Nicolson: second order in h
# and dt, so refining both by 2 must show order ~2 in h.
cat > "$work/wave.prm" <<PRM
subsection Simulation
  set Stages    = thickness waves
  set Time step = 0.04
  set End time  = 0.8
end
subsection Physics
  set Flow tension = 1
end
subsection Mesh
  subsection Rectangle
    set First edge   = 0.1, 0, 0
    set Second edge  = 0, 0.1, 0
    set Subdivisions = 8, 8
  end
end
subsection Initial conditions
  set Function constants = h0=500, eps=20, L=0.1
  set Thickness = h0 + eps*cos(2*pi*x/L)*cos(pi*y/L)
end
subsection Analytic solution
  set Thickness = h0 + eps*cos(2*pi*x/L)*cos(pi*y/L)*cos(c*pi*sqrt(5)/L*t)
end
subsection Thickness waves
  set Integrator  = crank nicolson
  set Mass matrix = consistent
end
subsection Output
  set Directory = $work/wave
  set Formats   =
end
PRM

# --- a study ------------------------------------------------------------------
"$lamella" --study 'Mesh/Rectangle/Subdivisions=8,8;16,16;32,32' \
  --study 'Simulation/Time step=0.04;0.02;0.01' "$work/wave.prm" > "$work/out" 2> "$work/err"
rc=$?
[ $rc -eq 0 ] && pass "study exits 0" || { fail "study exit $rc"; cat "$work/err"; }
cat "$work/out"
[ "$(grep -c '^lamella: study run [123]/3 (Mesh/Rectangle/Subdivisions=.*RMS error' "$work/out")" -eq 3 ] \
  && pass "a progress line per run" || fail "expected 3 progress lines"
# The ConvergenceTable: a header, then rows "  1  8,8  0.04  81  20 ..." .
grep -q '^run .*RMS error \[nm\]' "$work/out" && pass "table header" || fail "no table header"
[ "$(grep -cE '^ *[123] +(8,8|16,16|32,32) ' "$work/out")" -eq 3 ] && pass "table has 3 rows" \
  || fail "table does not have 3 rows"

csv=$work/wave/study/convergence.csv
want='run,Mesh/Rectangle/Subdivisions,Simulation/Time step,vertices,steps,RMS error [nm],order,wall [s]'
[ "$(head -1 "$csv" 2> /dev/null)" = "$want" ] && pass "CSV columns" \
  || { fail "CSV header is '$(head -1 "$csv" 2> /dev/null)', want '$want'"; }
[ "$(tail -n +2 "$csv" | wc -l)" -eq 3 ] && pass "CSV has 3 rows" || fail "CSV rows"
# Columns as read with the quoted "8, 8" cell removed: error 6, order 7.
rows=$(tail -n +2 "$csv" | sed 's/"[^"]*"/S/')
if echo "$rows" | awk -F, 'NR == 1 && $7 != "" { bad = 1 }
                           NR > 1 { if (!($6 < prev / 3)) bad = 1 }
                           { prev = $6 } END { exit bad }'; then
  pass "the error falls by more than 3x per refinement"
else
  fail "the error does not fall: $rows"
fi
order=$(echo "$rows" | awk -F, 'END { print $7 }')
awk -v p="$order" 'BEGIN { exit !(p > 1.8 && p < 2.2) }' \
  && pass "observed order in h $order in (1.8, 2.2)" || fail "observed order in h '$order', want 1.8..2.2"
# Each run in its own study/run-K: its diagnostics.csv ends at its own step
# count (dt 0.04, 0.02, 0.01 over 0.8 s: 20, 40, 80 steps).
runs_ok=1
for k in 1 2 3; do
  want=$((10 << k))
  last=$(tail -1 "$work/wave/study/run-$k/diagnostics.csv" 2> /dev/null | cut -d, -f1)
  if [ "$last" != "$want" ]; then
    fail "run-$k: diagnostics.csv ends at step '$last', want $want"
    runs_ok=0
  fi
done
[ $runs_ok -eq 1 ] && pass "each run in study/run-K (diagnostics.csv to steps 20, 40, 80)"

if command -v gnuplot > /dev/null; then
  # lamella renders the chart itself when gnuplot is there, and says so.
  png=$work/wave/study/convergence.png
  if [ "$(od -An -tx1 -N8 "$png" 2> /dev/null | tr -d ' \n')" = 89504e470d0a1a0a ] &&
     grep -qF "; chart: $png (gnuplot $work/wave/study/convergence.gp redraws it)" "$work/out" &&
     [ ! -e "$png.tmp" ]; then
    pass "the study renders convergence.png and names it"
  else
    fail "the study did not render convergence.png (or does not name it)"
  fi
  rm -f "$png"
  (cd / && gnuplot "$work/wave/study/convergence.gp") 2> "$work/gp_err"
  if [ "$(head -c 4 "$work/wave/study/convergence.png" 2> /dev/null | tail -c 3)" = "PNG" ] &&
     [ ! -s "$work/gp_err" ]; then
    pass "gnuplot renders the chart"
  else
    fail "gnuplot did not render the chart:"
    cat "$work/gp_err"
  fi
fi

# Only the time step: the order is in dt, against the number of steps. A
# fine mesh and long steps, so that Crank-Nicolson's phase error dominates.
"$lamella" --study 'Simulation/Time step=0.4;0.2;0.1' "$work/wave.prm" \
  -s 'Mesh/Rectangle/Subdivisions=48,48' -s 'Simulation/End time=4' > "$work/out_dt" 2>&1
grep -q '^orders: order p of error ~ dt^p' "$work/out_dt" && pass "time-step study: order in dt" \
  || { fail "time-step study"; cat "$work/out_dt"; }
order=$(awk -F, 'END { print $6 }' "$work/wave/study/convergence.csv")
awk -v p="$order" 'BEGIN { exit !(p > 1.8 && p < 2.5) }' \
  && pass "observed order in dt $order in (1.8, 2.5)" || fail "observed order in dt '$order', want 1.8..2.5"

# --- bad input: one line, exit 1, no run -----------------------------------------
expect_error() { # expect_error NAME NEEDLE ARGS...
  local name=$1 needle=$2
  shift 2
  rm -rf "$work/wave"
  "$lamella" "$@" > "$work/out" 2> "$work/err"
  local rc=$? lines
  lines=$(wc -l < "$work/err")
  if [ "$rc" -eq 1 ] && [ "$lines" -eq 1 ] && grep -qF -- "$needle" "$work/err"; then
    pass "$name: $(cat "$work/err")"
  else
    fail "$name: exit $rc (want 1), $lines stderr line(s) (want 1), want '$needle' in:"
    cat "$work/err"
  fi
}
expect_error "unknown entry" "--study 'Mesh/Rectangle/Subdivisons=8,8;16,16'" \
  --study 'Mesh/Rectangle/Subdivisons=8,8;16,16' "$work/wave.prm"
[ -e "$work/wave" ] && fail "an unknown entry still ran"
expect_error "value against the pattern" "--study 'Simulation/Time step=0.02;-1'" \
  --study 'Simulation/Time step=0.02;-1' "$work/wave.prm"
expect_error "non-numeric value" "the value 'fine' is not a number" \
  --study 'Simulation/Time step=0.02;fine' "$work/wave.prm"
expect_error "one value" "at least two values" --study 'Simulation/Time step=0.02' "$work/wave.prm"
expect_error "no '='" "expected 'Section/Entry=value1;value2;...'" \
  --study 'Simulation/Time step' "$work/wave.prm"
expect_error "mismatched counts" "has 2 values but --study 'Mesh/Rectangle/Subdivisions=8,8;16,16;32,32' has 3" \
  --study 'Mesh/Rectangle/Subdivisions=8,8;16,16;32,32' --study 'Simulation/Time step=0.04;0.02' \
  "$work/wave.prm"
expect_error "the same entry twice" "is varied by another --study" \
  --study 'Simulation/Time step=0.04;0.02' --study 'Simulation/Time step=0.01;0.005' "$work/wave.prm"
grep -v 'set Thickness = h0 + eps\*cos(2\*pi\*x/L)\*cos(pi\*y/L)\*cos' "$work/wave.prm" > "$work/no_exact.prm"
expect_error "scene without an analytic solution" "has none" \
  --study 'Simulation/Time step=0.04;0.02' "$work/no_exact.prm"
grep -q "Analytic solution/Thickness" "$work/err" || fail "the message does not name the entry"
expect_error "no scene" "--study needs a scene file" --study 'Simulation/Time step=0.04;0.02'
expect_error "a run that fails names the run" \
  "study run 2/2 (Simulation/Time step=10): command line (-s 'Simulation/Time step=...'): Simulation/Time step = 10 s exceeds the stability limit" \
  --study 'Simulation/Time step=0.01;10' "$work/wave.prm" -s 'Thickness waves/Integrator=symplectic euler' \
  -s 'Simulation/End time=0.02'

# --- the README's examples ("Convergence studies") --------------------------------
printed=()
readme_example() { # readme_example NAME ARGS...: lamella's last stderr line is in the README
  local name=$1 line
  shift
  line=$("$@" 2>&1 > /dev/null | tail -1)
  printed+=("$line")
  [ -n "$line" ] && grep -qxF -- "$line" "$src/README.md" && pass "README shows $name" \
    || fail "README does not show $name: $line"
}
newton=$src/prm/newton_pattern.prm
readme_example "the unknown entry" "$lamella" --study 'Mesh/File/Mesh size factr=2;1' "$newton"
readme_example "the non-number" "$lamella" --study 'Simulation/Time step=0.005;small' "$newton"
readme_example "the counts" "$lamella" --study 'Mesh/File/Mesh size factor=2;1;0.5' \
  --study 'Simulation/Time step=0.01;0.005' "$newton"
readme_example "the scene without a solution" \
  bash -c 'cd "$1" && "$2" --study "Simulation/Time step=0.01;0.005" prm/sphere_swirl.prm' _ "$src" "$lamella"
readme_example "the failed run" "$lamella" --study 'Simulation/Time step=0.005;0.5' "$newton" \
  -s 'Images/Interval=0' -s "Output/Directory=$work/newton"
# ... and the README has no study error this test does not re-make.
while IFS= read -r line; do
  found=0
  for p in "${printed[@]}"; do [ "$p" = "$line" ] && found=1; done
  [ $found -eq 1 ] || fail "README study example not re-made here (stale?): $line"
done < <(grep -E "^lamella: (error|stopped): (--study|study run)" "$src/README.md")

finish
