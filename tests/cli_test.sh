#!/usr/bin/env bash
# The lamella executable as a user meets it: help, parameter listing, the
# one-line error for every kind of bad input, exit codes, and the files a
# run writes. Usage: cli_test.sh LAMELLA_BINARY SOURCE_DIR
set -u
lamella=$1
src=$2
source "$(dirname "$0")/shell_checks.sh"

# expect_error NAME EXIT_CODE NEEDLE ARGS...: exit code, exactly one line on
# stderr, containing NEEDLE, nothing on stdout but the banner, no output dir.
expect_error() {
  local name=$1 code=$2 needle=$3
  shift 3
  "$lamella" "$@" > "$work/out" 2> "$work/err"
  local rc=$? lines
  lines=$(wc -l < "$work/err")
  if [ "$rc" -eq "$code" ] && [ "$lines" -eq 1 ] && grep -qF -- "$needle" "$work/err"; then
    pass "$name: $(cat "$work/err")"
  else
    fail "$name: exit $rc (want $code), $lines stderr line(s) (want 1), want '$needle' in:"
    cat "$work/err"
  fi
}

scene() { # scene FILE TEXT: a small valid scene with TEXT appended
  cat > "$1" <<PRM
subsection Simulation
  set Time step = 0.01
  set End time  = 0.05
end
subsection Output
  set Directory = $work/out-$(basename "$1" .prm)
end
$2
PRM
}

# --- help and parameters -----------------------------------------------------
"$lamella" --help | grep -q "usage: lamella" && pass "--help" || fail "--help"
"$lamella" --print-parameters > "$work/all.prm" && pass "--print-parameters exits 0" || fail "--print-parameters"
for entry in "Time step" "Stages" "Flow tension" "Source" "Refinement level" "File name" \
             "Function constants" "Integrator" "Mass matrix" "Fixed-thickness wires" \
             "Check stability limit" "Method" "Formats" "Diagnostics interval" "Environment" \
             "Samples per pixel" "Aperture" "Movie formats"; do
  grep -q "set $entry *=" "$work/all.prm" || fail "--print-parameters lacks '$entry'"
done
# The listing is itself a valid scene: every printed default parses.
"$lamella" "$work/all.prm" -s "Output/Directory=$work/defaults" -s "Simulation/End time=0.001" \
  > /dev/null 2> "$work/err" && pass "the printed defaults run as a scene" \
  || { fail "the printed defaults do not run"; cat "$work/err"; }

# --- bad input: one line, file and line, exit 1 --------------------------------
scene "$work/bad_value.prm" "subsection Physics
  set Density = heavy
end"
expect_error "malformed value names file:line" 1 "bad_value.prm:9:" "$work/bad_value.prm"
expect_error "malformed value names the entry" 1 "Density" "$work/bad_value.prm"

scene "$work/unknown.prm" "subsection Physics
  set Densty = 1000
end"
expect_error "unknown entry" 1 "Densty" "$work/unknown.prm"

scene "$work/range.prm" "subsection Physics
  set Flow tension = -1
end"
expect_error "value out of range" 1 "Flow tension" "$work/range.prm"

scene "$work/zero_dt.prm" ""
expect_error "zero time step" 1 "must be positive" "$work/zero_dt.prm" -s "Simulation/Time step=0"

scene "$work/nomesh.prm" "subsection Mesh
  set Source = file
  subsection File
    set File name = does/not/exist.msh
  end
end"
expect_error "missing mesh file names file:line" 1 "nomesh.prm:11" "$work/nomesh.prm"

printf 'v 0 0 0\nv 1 0 0\nf 1 2 3\n' > "$work/broken.obj"
scene "$work/brokenmesh.prm" "subsection Mesh
  set Source = file
  subsection File
    set File name = $work/broken.obj
  end
end"
expect_error "broken mesh file" 1 "broken.obj:3" "$work/brokenmesh.prm"

scene "$work/expr.prm" "subsection Initial conditions
  set Thickness = 500 + cos(
end"
expect_error "bad expression" 1 "Initial conditions/Thickness" "$work/expr.prm"

scene "$work/negative.prm" "subsection Initial conditions
  set Thickness = 500 - 10000*x
end"
expect_error "negative initial thickness" 1 "must be positive" "$work/negative.prm"

# Remeshing: the stage order and the T1 hysteresis are refused in one line.
merge="$src/prm/double_bubble_merge.prm"
expect_error "remesh after normal motion" 1 "'remesh' must be listed before 'normal motion'" "$merge" \
  -s "Simulation/Stages=normal motion, remesh" -s "Output/Directory=$work/never"
expect_error "T1 length without hysteresis" 1 "Remeshing/T1 length" "$merge" -s "Remeshing/T1 length=0.6" \
  -s "Output/Directory=$work/never"
expect_error "adaptive lengths out of order" 1 "Remeshing/Maximum length" "$merge" -s "Remeshing/Adaptive=true" \
  -s "Remeshing/Minimum length=3" -s "Output/Directory=$work/never"
[ ! -e "$work/never" ] && pass "refused remeshing scenes wrote nothing" || fail "a refused scene made its output folder"

# Non-finite fields: every expression entry is evaluated where the model
# samples it at t = 0; +-inf and NaN are refused with file:line.
nonfinite() { # nonfinite NAME NEEDLE TEXT [ARGS...]
  local name=$1 needle=$2 text=$3
  shift 3
  scene "$work/$name.prm" "$text"
  expect_error "non-finite $name" 1 "$needle" "$work/$name.prm" "$@"
}
nonfinite thickness_inf "thickness_inf.prm:9: Initial conditions/Thickness" "subsection Initial conditions
  set Thickness = 500 + exp(1000)
end"
nonfinite rate_nan "rate_nan.prm:9: Initial conditions/Thickness rate" "subsection Initial conditions
  set Thickness rate = sqrt(-1-x)
end"
nonfinite velocity_inf "velocity_inf.prm:12: Initial conditions/Velocity = 'log(0*x); 0; 0': not finite" "subsection Simulation
  set Stages = film flow
end
subsection Initial conditions
  set Velocity = log(0*x); 0; 0
end"
nonfinite force_inf "force_inf.prm:12: Film flow/Force" "subsection Simulation
  set Stages = film flow
end
subsection Film flow
  set Force = 0; 0; 1/(0*y)
end"
nonfinite transport_nan "transport_nan.prm:12: Transport/Velocity" "subsection Simulation
  set Stages = transport
end
subsection Transport
  set Velocity = 0; 0/(0*x); 0
end"
nonfinite analytic_inf "analytic_inf.prm:9: Analytic solution/Thickness" "subsection Analytic solution
  set Thickness = 500 + 1/(0*x)
end"
nonfinite constant_inf "constant_inf.prm:9: Initial conditions/Function constants" "subsection Initial conditions
  set Function constants = h0=inf
  set Thickness = h0
end"
nonfinite override_nan "command line (-s 'Film flow/Force=...'): Film flow/Force" "subsection Simulation
  set Stages = film flow
end" -s "Film flow/Force=0; sqrt(-1); 0"

# Found by fuzz_parameters: muParser's own exception for a constant it
# cannot define used to end lamella with std::terminate.
scene "$work/constant_name.prm" "subsection Initial conditions
  set Function constants = h0=500, e-1=20
end"
expect_error "constant that is no name" 1 "constant_name.prm:9: Initial conditions/Function constants = 'h0=500, e-1=20': 'e-1' is no name for a constant" \
  "$work/constant_name.prm"

# Environment maps: a missing, broken or unsupported file stops the run in
# one line naming the file's line, the entry and the problem, before anything
# is written; a map beside the scene is found from any working directory.
scene "$work/missing_map.prm" "subsection Images
  set Interval    = 1
  set Environment = $work/missing.hdr
end"
expect_error "missing environment map" 1 \
  "missing_map.prm:10: Images/Environment = '$work/missing.hdr': cannot read HDR file '$work/missing.hdr': No such file or directory" \
  "$work/missing_map.prm"
printf 'P6\n2 1\n255\n' > "$work/not_hdr.hdr"
scene "$work/broken_map.prm" "subsection Images
  set Interval    = 1
  set Environment = $work/not_hdr.hdr
end"
expect_error "broken environment map" 1 "broken_map.prm:10: Images/Environment = '$work/not_hdr.hdr': cannot read HDR file '$work/not_hdr.hdr': not a Radiance HDR file" \
  "$work/broken_map.prm"
scene "$work/exr_map.prm" "subsection Images
  set Interval    = 1
  set Environment = sunset.exr
end"
expect_error "OpenEXR environment map" 1 "exr_map.prm:10: Images/Environment = 'sunset.exr': OpenEXR maps are not read" \
  "$work/exr_map.prm"
mkdir -p "$work/map_scene" "$work/elsewhere"
# 2 x 1 pixels, flat RGBE: (1, 0.5, 0.25) and (0.25, 0.5, 1).
printf '#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 2\n\200\100\040\201\040\100\200\201' > "$work/map_scene/tiny.hdr"
cat > "$work/map_scene/mapped.prm" <<PRM
subsection Simulation
  set Time step = 0.01
  set End time  = 0.01
end
subsection Output
  set Directory = $work/out-mapped
  set Formats   =
end
subsection Images
  set Interval    = 1
  set Width       = 32
  set Height      = 24
  set Environment = tiny.hdr
end
PRM
(cd "$work/elsewhere" && "$lamella" ../map_scene/mapped.prm > "$work/out" 2> "$work/err")
rc=$?
[ $rc -eq 0 ] && [ "$(ls "$work/out-mapped/scene_images" | wc -l)" -eq 2 ] \
  && pass "a map beside the scene, named relative to it, is read from another folder: 2 images" \
  || { fail "mapped scene: exit $rc"; cat "$work/err"; }

scene "$work/unbalanced.prm" "subsection Physics
  set Density = 1000"
expect_error "missing 'end'" 1 "unbalanced.prm" "$work/unbalanced.prm"

expect_error "missing parameter file" 1 "cannot open" "$work/none.prm"
scene "$work/good.prm" ""
expect_error "override of an unknown entry" 1 "Nope" "$work/good.prm" -s "Physics/Nope=1"
expect_error "override with a bad value" 1 "Density" "$work/good.prm" -s "Physics/Density=-3"
expect_error "malformed override" 1 "Section/Entry=value" "$work/good.prm" -s "Physics"
expect_error "unknown option" 1 "--frobnicate" --frobnicate
for f in bad_value unknown range nomesh brokenmesh expr negative unbalanced thickness_inf rate_nan \
         velocity_inf force_inf transport_nan analytic_inf constant_inf override_nan missing_map broken_map \
         exr_map; do
  [ -e "$work/out-$f" ] && fail "bad input '$f' left an output folder"
done

# --- runs: files, exit codes ----------------------------------------------------
"$lamella" "$src/prm/capillary_waves_square.prm" -s "Output/Directory=$work/run" \
  -s "Simulation/End time=0.1" -s "Output/Formats=vtu,hdf5" -s "Output/Interval=5" > "$work/out" 2>&1
rc=$?
[ $rc -eq 0 ] && pass "square scene runs" || { fail "square scene exit $rc"; cat "$work/out"; }
for f in capillary_waves_square.pvd capillary_waves_square_00000.vtu capillary_waves_square.xdmf \
         capillary_waves_square_00000.h5 diagnostics.csv summary.json; do
  [ -s "$work/run/$f" ] && pass "run wrote $f" || fail "run did not write $f"
done
[ "$(grep -c '<DataSet' "$work/run/capillary_waves_square.pvd")" -eq 3 ] && pass "pvd lists 3 steps" \
  || fail "pvd does not list 3 steps"
grep -q '"status": "completed"' "$work/run/summary.json" && pass "summary.json: completed" || fail "summary status"
grep -q 'Name="colour"' "$work/run/capillary_waves_square_00000.vtu" && pass "VTU has the sRGB colour field" \
  || fail "VTU lacks the colour field"
grep -q 'Name="velocity_x"' "$work/run/capillary_waves_square_00000.vtu" && pass "VTU has the velocity" \
  || fail "VTU lacks the velocity"
n_png=$(ls "$work/run/capillary_waves_square_images/"*.png 2> /dev/null | wc -l)
[ "$n_png" -eq 2 ] && pass "images every 20 steps and the last: $n_png PNGs" || fail "expected 2 PNGs, found $n_png"
grep -q '"thickness waves"' "$work/run/summary.json" && pass "summary.json: stage timing" || fail "summary timing"
[ "$(head -1 "$work/run/diagnostics.csv")" = "step,time,mass_kg,relative_mass_drift,min_thickness_nm,max_thickness_nm,wave_energy,max_speed,l2_error_nm,solver_iterations,solver_residual,mass_fixup,air_volume_drift,max_normal_speed,remesh_edits_total,t1_events_total,borders_not_three,junctions_not_four,clearance_limited,slivers_held" ] \
  && pass "diagnostics.csv header" || fail "diagnostics.csv header"

expect_error "explicit dt above the stability limit" 1 "exceeds the stability limit" \
  "$src/prm/capillary_waves_square.prm" -s "Output/Directory=$work/unstable" \
  -s "Thickness waves/Integrator=symplectic euler" -s "Simulation/Time step=0.1"
expect_error "blow-up is stopped with a diagnosis" 3 "stage 'thickness waves'" \
  "$src/prm/capillary_waves_square.prm" -s "Output/Directory=$work/blowup" \
  -s "Thickness waves/Integrator=symplectic euler" -s "Simulation/Time step=0.1" \
  -s "Thickness waves/Check stability limit=false"
grep -q '"status": "numerical breakdown"' "$work/blowup/summary.json" \
  && pass "breakdown recorded in summary.json" || fail "breakdown not in summary.json"
if grep -qiE "nan|inf" "$work/blowup/diagnostics.csv"; then fail "diagnostics.csv has non-finite rows"; else pass "no garbage rows written"; fi

# --- no silent nonsense: conflicting stages, entries that would not act --------
scene "$work/twice.prm" "subsection Simulation
  set Stages = film flow, thickness waves
end"
expect_error "film flow + thickness waves refused" 1 "twice.prm:9: Simulation/Stages" "$work/twice.prm"
scene "$work/fixed_flow.prm" "subsection Simulation
  set Stages = film flow
end
subsection Thickness waves
  set Fixed-thickness wires = 0
end"
expect_error "fixed-thickness wires with film flow refused" 1 \
  "fixed_flow.prm:12: Thickness waves/Fixed-thickness wires = '0': only stage 'thickness waves' reads this entry" \
  "$work/fixed_flow.prm"
scene "$work/unlisted.prm" "subsection Film flow
  set Damping rate = 5
end"
expect_error "entry of an unlisted stage refused" 1 "unlisted.prm:9: Film flow/Damping rate" "$work/unlisted.prm"
expect_error "-s entry of an unlisted stage refused" 1 "command line (-s 'Evaporation/Rate=...')" \
  "$work/good.prm" -s "Evaporation/Rate=3"
scene "$work/scheme.prm" "subsection Simulation
  set Stages = film flow
end
subsection Split scheme
  set Mass correction = false
end"
expect_error "entry of an unselected flow scheme refused" 1 "Film flow/Scheme is 'coupled'" "$work/scheme.prm"
scene "$work/source.prm" "subsection Mesh
  subsection Icosphere
    set Radius = 0.02
  end
end"
expect_error "entry of an unselected mesh source refused" 1 "source.prm:10: Mesh/Icosphere/Radius" "$work/source.prm"
scene "$work/tension.prm" "subsection Physics
  set Surface tension = 0.03
end"
expect_error "surface tension without normal motion refused" 1 "Physics/Surface tension" "$work/tension.prm"
scene "$work/velocity.prm" "subsection Initial conditions
  set Velocity = 0; 0.01; 0
end"
expect_error "initial velocity without film flow refused" 1 "Initial conditions/Velocity" "$work/velocity.prm"
# Defaults written out, and a -s that switches the module, are no conflict.
"$lamella" "$src/prm/newton_pattern.prm" -s "Output/Directory=" -s "Mesh/Source=rectangle" \
  -s "Simulation/End time=0.01" > /dev/null 2> "$work/err" \
  && pass "-s Mesh/Source=rectangle on a scene with a mesh file runs" \
  || { fail "-s Mesh/Source=rectangle refused"; cat "$work/err"; }

# --- entries that act on nothing, errors that mislead (issue 16) --------------
# A small bubble for the normal motion (icosphere level 1: 42 vertices).
bubble="subsection Simulation
  set Stages = normal motion
end
subsection Mesh
  set Source = icosphere
  subsection Icosphere
    set Refinement level = 1
  end
end"
scene "$work/nm_method.prm" "$bubble
subsection Linear solver
  set Method = amg
end"
expect_error "Linear solver/Method with only normal motion refused, naming the motion's own entry" 1 \
  "nm_method.prm:18: Linear solver/Method = 'amg': only stage 'film flow' or 'thickness waves' reads this entry, and Simulation/Stages does not list it (normal motion): it would have no effect; the normal motion's solver is Normal motion/Solver" \
  "$work/nm_method.prm"
scene "$work/nm_tolerance.prm" "$bubble"
"$lamella" "$work/nm_tolerance.prm" -s "Linear solver/Tolerance=1e-8" -s "Output/Directory=" > /dev/null 2> "$work/err" \
  && pass "Linear solver/Tolerance with normal motion runs (the motion's CG reads it)" \
  || { fail "Linear solver/Tolerance with normal motion refused"; cat "$work/err"; }
scene "$work/nm_solver.prm" "$bubble
subsection Normal motion
  set Integrator = symplectic euler
  set Solver     = amg
end"
expect_error "Normal motion/Solver under symplectic Euler refused" 1 \
  "nm_solver.prm:19: Normal motion/Solver = 'amg': read only when Normal motion/Integrator is 'semi-implicit', and it is 'symplectic euler' (" \
  "$work/nm_solver.prm"
scene "$work/nm_reuse.prm" "$bubble
subsection Normal motion
  set Integrator           = symplectic euler
  set Preconditioner reuse = 5
end"
expect_error "Preconditioner reuse under symplectic Euler refused" 1 \
  "nm_reuse.prm:19: Normal motion/Preconditioner reuse = '5': read only when Normal motion/Integrator is 'semi-implicit'" \
  "$work/nm_reuse.prm"
expect_error "Preconditioner reuse with Solver = cg refused" 1 \
  "Normal motion/Preconditioner reuse = '5': read only when Normal motion/Solver is 'amg', and it is 'cg'" \
  "$work/nm_reuse.prm" -s "Normal motion/Integrator=semi-implicit"
expect_error "Volume change time without Bubble volumes refused" 1 \
  "Normal motion/Volume change time = '2': read only when Normal motion/Bubble volumes is given" \
  "$work/nm_tolerance.prm" -s "Normal motion/Volume change time=2"
scene "$work/nm_impulse.prm" "$bubble
subsection Normal motion
  set Bubble volumes     = 1: 1e-4
  set Volume change time = 0
end"
expect_error "a volume change within one step refused" 1 \
  "error: $work/nm_impulse.prm:19: Normal motion/Volume change time = '0': the Bubble volumes would be reached within one step" \
  "$work/nm_impulse.prm"
scene "$work/nm_region.prm" "$bubble
subsection Normal motion
  set Bubble volumes = 5: 1e-5
end"
# (It was blamed on the line of Simulation/Time step.)
expect_error "Bubble volumes of no bubble blamed on its own line" 1 \
  "error: $work/nm_region.prm:18: Normal motion/Bubble volumes = '5: 1e-5': region 5 is no bubble of this mesh (its bubbles: 1)" \
  "$work/nm_region.prm"
scene "$work/nm_quality.prm" "subsection Simulation
  set Stages = normal motion
end
subsection Mesh
  subsection Rectangle
    set Subdivisions = 1, 100
  end
end"
expect_error "an input mesh below Minimum quality refused at start-up" 1 \
  "error: $work/nm_quality.prm (default value): Normal motion/Minimum quality = '0.05': the input mesh is below it before anything moved: 200 of 200 triangles" \
  "$work/nm_quality.prm"
# With relaxation the run may start (a jiggled mesh is evened out in a
# step); when the input's triangles stay below, the stop blames the input.
expect_error "an input mesh relaxation cannot lift: the stop blames the input" 3 \
  "has shape quality 0.0173188, below Normal motion/Minimum quality = 0.05: it was 0.0173188 in the input mesh (200 triangles were below) and Tangential relaxation has not lifted it" \
  "$work/nm_quality.prm" -s "Normal motion/Tangential relaxation=0.05"
scene "$work/twins.prm" "subsection Mesh
  set Source = bubble cluster
  subsection Bubble cluster
    set Bubbles = 0, 0, 0, 0.03; 0.05, 0, 0, 0.03; 0, 0, 0, 0.03
  end
end"
expect_error "two identical spheres named as bubbles" 1 \
  "twins.prm:11: Mesh/Bubble cluster/Bubbles = '0, 0, 0, 0.03; 0.05, 0, 0, 0.03; 0, 0, 0, 0.03': bubbles 1 and 3 are the same sphere" \
  "$work/twins.prm"
expect_error "nearly coinciding spheres: gmsh's slivers blamed on the two bubbles" 1 \
  "bubbles 2 and 3 come closest to touching or coinciding (their surfaces within 0.001 m of it, Mesh size 0.01 m)" \
  "$work/twins.prm" -s "Mesh/Bubble cluster/Bubbles=0, 0, 0, 0.03; 0.04, 0, 0, 0.03; 0.041, 0, 0, 0.03" \
  -s "Mesh/Bubble cluster/Mesh size=0.01"

# A scene for an older lamella: the moved entry's new place, with file:line.
scene "$work/old.prm" "subsection Film flow
  set Gravity = 0, 0, -9.81
end"
expect_error "a moved entry names its new place" 1 \
  "old.prm:9: Film flow/Gravity = '0, 0, -9.81': this entry is now Physics/Gravity" "$work/old.prm"
expect_error "a moved entry given by -s names its new place" 1 \
  "Film flow/Gravity: this entry is now Physics/Gravity" "$work/good.prm" -s "Film flow/Gravity=0, 0, 0"

# Evaporated away: the run stops, exit 4, whether the film is still or moves.
expect_error "a still film evaporated to nothing stops" 4 \
  "step 6 (t = 0.05 -> 0.06 s), stage 'evaporation': the film evaporated: thickness 0 at 289 of 289 vertices" \
  "$work/good.prm" -s "Simulation/Stages=thickness waves, evaporation" -s "Evaporation/Rate=9000" \
  -s "Simulation/End time=0.2" -s "Output/Directory=$work/evaporated"
grep -q '"status": "film evaporated"' "$work/evaporated/summary.json" \
  && grep -q '"final": {"step": 5, ' "$work/evaporated/summary.json" \
  && pass "summary.json: film evaporated, final = step 5 (the last whole film)" \
  || { fail "summary.json of the evaporated film"; grep -E 'status|final' "$work/evaporated/summary.json"; }
# (It used to end in the next step with "the velocity became non-finite":
# a vertex of no mass.)
expect_error "a moving film evaporated to nothing stops as evaporated" 4 \
  "step 3 (t = 0.02 -> 0.03 s), stage 'evaporation': the film evaporated" \
  "$work/nm_tolerance.prm" -s "Simulation/Stages=normal motion, evaporation" -s "Evaporation/Rate=20000" \
  -s "Simulation/End time=0.05" -s "Output/Directory="

# --- numerical stops name their cause; summary.json keeps the last valid state -
grep -q '"final": {"step": 2, ' "$work/blowup/summary.json" \
  && pass "summary.json final = step 2, the last valid state (stopped in step 3, no diagnostics row yet)" \
  || { fail "summary.json final is not step 2"; grep final "$work/blowup/summary.json"; }
swirl=("$src/prm/sphere_swirl.prm" -s "Mesh/Icosphere/Refinement level=3" -s "Images/Interval=0"
       -s "Output/Progress=false" -s "Output/Interval=0" -s "Output/Diagnostics interval=0")
expect_error "supersonic flow named as the cause" 3 "(supersonic: " "${swirl[@]}" \
  -s "Output/Directory=$work/supersonic" -s "Initial conditions/Function constants=R=0.05, W=40"
grep -q '"status": "numerical breakdown"' "$work/supersonic/summary.json" \
  && grep -q '"final": {"step": [0-9]*, "time": [0-9.e-]*, "mass_kg": [0-9.e-]*' "$work/supersonic/summary.json" \
  && pass "supersonic stop: summary.json with a finite final state" || fail "supersonic stop: summary.json"
# The coupled flux fails by Mach number, not by step size (doc/flow.md);
# a step above the split scheme's explicit limit is named as that, and the
# Courant/Mach note comes from the state before the step, not from the
# blown-up velocity (which read as "supersonic").
expect_error "split scheme's step above its limit named as the cause" 3 \
  "is at or above the stability limit ~0.00799859 s of the 'split' scheme" \
  "$src/prm/newton_pattern.prm" -s "Output/Directory=$work/split_limit" -s "Mesh/Source=rectangle" \
  -s "Mesh/Rectangle/Subdivisions=16,16" -s "Images/Interval=0" -s "Output/Progress=false" \
  -s "Film flow/Scheme=split" -s "Film flow/Check stability limit=false" -s "Simulation/Time step=0.05"
grep -q "supersonic" "$work/err" && fail "a still film's blow-up was called supersonic" \
  || pass "a still film's blow-up is not called supersonic"

finish
