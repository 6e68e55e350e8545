#!/usr/bin/env bash
# The README's example messages are what lamella prints today: each example
# is re-made (same scene lines, same overrides) and the line lamella prints
# must appear in README.md exactly; every "lamella: error|stopped" line of
# its "When something is wrong" must be one of them. Usage: readme_examples_test.sh LAMELLA SOURCE_DIR
set -u
lamella=$(realpath "$1")
src=$(realpath "$2")
readme=$src/README.md
source "$(dirname "$0")/shell_checks.sh"
cd "$work"
printed=()

# example NAME ARGS...: runs lamella in the scratch folder, its one stderr
# line must be a line of the README.
example() {
  local name=$1
  shift
  "$lamella" "$@" > /dev/null 2> err
  local line
  line=$(head -1 err)
  printed+=("$line")
  if grep -qxF -- "$line" "$readme"; then
    echo "PASS $name: $line"
    passed=$((passed + 1))
  else
    echo "FAIL $name: lamella prints a line the README does not show:"
    echo "  $line"
    failed=$((failed + 1))
  fi
}

# The README's scene.prm: a malformed density on line 9, a missing mesh
# file on line 11.
cat > scene.prm <<'PRM'
subsection Simulation
  set Time step = 0.01
  set End time  = 0.05
end
subsection Output
  set Directory =
end
subsection Physics
  set Density = heavy
end
PRM
example "malformed value" scene.prm

cat > scene.prm <<'PRM'
subsection Simulation
  set Time step = 0.01
  set End time  = 0.05
end
subsection Output
  set Directory =
end
subsection Mesh
  set Source = file
  subsection File
    set File name = frame.msh
  end
end
PRM
example "missing mesh file" scene.prm

# Stages that do the same physics twice, an entry no listed stage reads.
printf 'subsection Simulation\n  set Stages = film flow, thickness waves\nend\n' > scene.prm
example "conflicting stages" scene.prm
printf 'subsection Simulation\n  set Stages = film flow\nend\nsubsection Thickness waves\n  set Fixed-thickness wires = 1, 2\nend\n' > scene.prm
example "entry of an unlisted stage" scene.prm

printf 'subsection Simulation\n  set Stages = normal motion\nend\nsubsection Normal motion\n  set Integrator = symplectic euler\n  set Solver = amg\nend\n' > scene.prm
example "entry its stage reads only with another setting" scene.prm
printf 'subsection Film flow\n  set Gravity = 0, 0, -9.81\nend\n' > scene.prm
example "moved entry" scene.prm

square=("$src/prm/capillary_waves_square.prm" -s "Output/Directory=" -s "Output/Progress=false"
        -s "Thickness waves/Integrator=symplectic euler" -s "Simulation/Time step=0.1")
example "explicit step above the limit" "${square[@]}"
example "blow-up stopped with its cause" "${square[@]}" -s "Thickness waves/Check stability limit=false"
example "film evaporated" "$src/prm/capillary_waves_square.prm" -s "Output/Directory=" -s "Output/Progress=false" \
  -s "Simulation/Stages=thickness waves, evaporation" -s "Evaporation/Rate=1000"

# Every example line of the README's "When something is wrong" is one of
# those printed above.
while IFS= read -r line; do
  found=0
  for p in "${printed[@]}"; do [ "$p" = "$line" ] && found=1; done
  if [ $found -eq 1 ]; then
    passed=$((passed + 1))
  else
    echo "FAIL README example not re-made by this test (stale?): $line"
    failed=$((failed + 1))
  fi
done < <(sed -n '/^### When something is wrong/,/^##/p' "$readme" | grep -E '^lamella: (error|stopped): ')

finish
