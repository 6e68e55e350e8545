#!/usr/bin/env bash
# What a run makes for people and other programs, read back by real tools:
# the movie (ffprobe: codec, even size, frame count and duration as asked,
# also of a run interrupted or broken down), diagnostics.png (a PNG of the
# size the script asks, with every measured quantity), the PLY export (read
# by tests/ply_check.py, Python's standard library only), and the one line
# that a bad entry, a missing or failing ffmpeg or gnuplot gives.
# Usage: media_test.sh LAMELLA_BINARY SOURCE_DIR
set -u
lamella=$1
src=$2
source "$(dirname "$0")/shell_checks.sh"

# A 10 cm film of 8x8 squares, ten steps of 0.01 s, an image of 65x49 pixels
# (odd: the movie pads to even sides) every step: 11 images.
cat > "$work/film.prm" <<PRM
subsection Simulation
  set Stages    = thickness waves
  set Time step = 0.01
  set End time  = 0.1
end
subsection Mesh
  subsection Rectangle
    set First edge   = 0.1, 0, 0
    set Second edge  = 0, 0.1, 0
    set Subdivisions = 8, 8
  end
end
subsection Initial conditions
  set Thickness = 400 + 2000*x + 1000*y
end
subsection Images
  set Interval          = 1
  set Width             = 65
  set Height            = 49
  set Camera target     = 0.05, 0.05, 0
  set Frames per second = 10
end
PRM

run() { # run NAME ARGS...: into $work/NAME, stdout/stderr in $work/NAME.out/.err
  local name=$1
  shift
  "$lamella" "$work/film.prm" -s "Output/Directory=$work/$name" "$@" > "$work/$name.out" 2> "$work/$name.err"
}

probe() { # probe MP4: "codec pix_fmt width height frames duration"
  ffprobe -v error -count_frames -select_streams v:0 \
    -show_entries stream=codec_name,pix_fmt,width,height,nb_read_frames -show_entries format=duration \
    -of default=nw=1:nk=1 "$1" 2> /dev/null | tr '\n' ' ' | sed 's/ $//'
}

expect_movie() { # expect_movie NAME MP4 FRAMES DURATION
  local got
  got=$(probe "$2")
  if [ "$got" = "h264 66 50 yuv420p $3 $4" ]; then
    pass "$1: ffprobe reads h264 66x50 yuv420p, $3 frames, $4 s"
  else
    fail "$1: ffprobe reads '$got', want 'h264 66 50 yuv420p $3 $4'"
  fi
}

no_leftovers() { # no_leftovers NAME DIR: no temporary file or frame folder stays
  local left
  left=$(find "$2" -name '*.tmp*')
  [ -z "$left" ] && pass "$1: no temporary files left" || fail "$1: left behind: $left"
}

one_warning() { # one_warning NAME NEEDLE: exit 0, one stderr line with NEEDLE
  local rc=$1 name=$2 needle=$3 err=$work/$2.err
  if [ "$rc" -eq 0 ] && [ "$(wc -l < "$err")" -eq 1 ] && grep -qF -- "$needle" "$err"; then
    pass "$name: exit 0, one line: $(cat "$err")"
  else
    fail "$name: exit $rc, want 0 and one stderr line with '$needle':"
    cat "$err"
  fi
}

# --- the movie, one frame per image, and the plot -------------------------------
run frames
rc=$?
[ $rc -eq 0 ] && [ ! -s "$work/frames.err" ] && pass "a run with images exits 0, nothing on stderr" \
  || { fail "run exit $rc"; cat "$work/frames.err"; }
expect_movie "one frame per image at 10 fps" "$work/frames/scene.mp4" 11 1.100000
no_leftovers "movie" "$work/frames"

# plot_ok NAME DIR: diagnostics.png is a PNG of the size diagnostics.gp asks
# for (the signature, then IHDR's big-endian width and height at bytes
# 16-23), and the script draws exactly the measured quantities that are not
# zero throughout in diagnostics.csv (the thickness range always).
plot_ok() {
  local name=$1 png=$2/diagnostics.png gp=$2/diagnostics.gp size want got
  size=$(sed -n 's/^set terminal pngcairo size \([0-9]*\),\([0-9]*\).*/\1 \2/p' "$gp" 2> /dev/null)
  got=$(od -An -tu1 -j16 -N8 "$png" 2> /dev/null | awk '{ print $3 * 256 + $4, $7 * 256 + $8 }')
  if [ "$(od -An -tx1 -N8 "$png" 2> /dev/null | tr -d ' \n')" = 89504e470d0a1a0a ] && [ -n "$size" ] &&
     [ "$got" = "$size" ] && [ "$(stat -c %s "$png")" -gt 5000 ]; then
    pass "$name: diagnostics.png is a PNG of ${size/ /x} pixels, $(stat -c %s "$png") bytes"
  else
    fail "$name: diagnostics.png is not the ${size/ /x} PNG diagnostics.gp asks for (IHDR: $got)"
  fi
  want=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) column[i] = $i; next }
                  { for (i = 1; i <= NF; i++) if ($i != "" && $i + 0 != 0) seen[column[i]] = 1 }
                  END { for (c in seen) print c; print "min_thickness_nm"; print "max_thickness_nm" }' \
           "$2/diagnostics.csv" |
         grep -xE 'relative_mass_drift|min_thickness_nm|max_thickness_nm|wave_energy|max_speed|max_normal_speed|air_volume_drift|l2_error_nm|remesh_edits_total|t1_events_total' |
         sort -u | tr '\n' ' ')
  got=$(grep -o "title '[a-z_]*'" "$gp" | sed "s/title '//; s/'//" | sort -u | tr '\n' ' ')
  [ -n "$got" ] && [ "$got" = "$want" ] && pass "$name: diagnostics.gp draws $got" \
    || fail "$name: diagnostics.gp draws '$got', diagnostics.csv has '$want'"
}
plot_ok "one frame per image" "$work/frames"
gp=$work/frames/diagnostics.gp
png=$work/frames/diagnostics.png
# The script redraws the chart from anywhere.
(cd / && gnuplot -e "out='$work/again.png'" "$gp") 2> "$work/gp.err" && cmp -s "$work/again.png" "$png" \
  && pass "gnuplot diagnostics.gp redraws the same chart" || { fail "diagnostics.gp does not redraw it"; cat "$work/gp.err"; }

# --- playback in simulated time: 0.05 s of film per second of video -----------
# 11 images 0.01 s apart, each shown 0.2 s: 2.2 s at 10 fps = 22 frames.
run slow -s "Images/Playback speed=0.05"
expect_movie "playback speed 0.05 s per s" "$work/slow/scene.mp4" 22 2.200000
# 40 s of film per second: the 11 images span 1/400 s, under a frame: one.
run fast -s "Images/Playback speed=40" -s "Images/Frames per second=40"
expect_movie "playback speed 40 s per s at 40 fps: one frame" "$work/fast/scene.mp4" 1 0.025000

# --- a resumed run's movie has the earlier session's images ---------------------
run resumed -s "Simulation/End time=0.05" -s "Output/Checkpoint interval=5"
"$lamella" --resume "$work/resumed" -s "Simulation/End time=0.1" > "$work/resumed.out" 2> "$work/resumed.err"
expect_movie "resumed at step 5 of 10" "$work/resumed/scene.mp4" 11 1.100000

# --- WebM beside the MP4: VP9, the same frames ------------------------------------
run webm -s "Images/Movie formats=mp4, webm"
expect_movie "mp4 of mp4, webm" "$work/webm/scene.mp4" 11 1.100000
got=$(probe "$work/webm/scene.webm")
[ "$got" = "vp9 66 50 yuv420p 11 1.100000" ] && pass "webm: ffprobe reads vp9 66x50 yuv420p, 11 frames, 1.1 s" \
  || fail "webm: ffprobe reads '$got', want 'vp9 66 50 yuv420p 11 1.100000'"
no_leftovers "webm" "$work/webm"

# --- switched off ----------------------------------------------------------------
run off -s "Images/Movie=false" -s "Output/Plots=false"
[ $? -eq 0 ] && [ ! -e "$work/off/scene.mp4" ] && [ ! -e "$work/off/diagnostics.png" ] && [ ! -s "$work/off.err" ] \
  && pass "Images/Movie = false, Output/Plots = false: neither made, nothing said" \
  || fail "switched off: $(ls "$work/off") $(cat "$work/off.err")"

# --- missing or failing tools: one line, the run goes on ---------------------------
# PATH without the tool: /usr/bin's other programs (MPI's start-up needs
# some), and a stand-in ffmpeg that fails as one without libx264 would.
without() { # without DIR PROGRAM
  mkdir -p "$1"
  ln -s /usr/bin/* "$1/" && rm "$1/$2"
}
without "$work/only_gnuplot" ffmpeg
without "$work/only_ffmpeg" gnuplot
without "$work/bad_ffmpeg" ffmpeg
printf '#!/bin/sh\necho "Unknown encoder libx264" >&2\nexit 1\n' > "$work/bad_ffmpeg/ffmpeg"
chmod +x "$work/bad_ffmpeg/ffmpeg"
# An ffmpeg built without libvpx-vp9 (a stand-in that refuses only it).
without "$work/no_vp9" ffmpeg
printf '#!/bin/sh\ncase "$*" in *libvpx-vp9*) echo "Unknown encoder libvpx-vp9" >&2; exit 1 ;; esac\nexec /usr/bin/ffmpeg "$@"\n' \
  > "$work/no_vp9/ffmpeg"
chmod +x "$work/no_vp9/ffmpeg"
PATH=$work/no_vp9 run no_vp9 -s "Images/Movie formats=mp4, webm"
one_warning $? no_vp9 "scene.webm not made: $work/no_vp9/ffmpeg failed (exit 1): Unknown encoder libvpx-vp9"
[ -e "$work/no_vp9/scene.mp4" ] && [ ! -e "$work/no_vp9/scene.webm" ] \
  && pass "no VP9 encoder: the MP4 made, no WebM" || fail "no VP9 encoder: $(ls "$work/no_vp9")"
no_leftovers "no VP9 encoder" "$work/no_vp9"
PATH=$work/only_gnuplot run no_ffmpeg
one_warning $? no_ffmpeg "lamella: warning: no ffmpeg on PATH: $work/no_ffmpeg/scene.mp4 not made"
[ ! -e "$work/no_ffmpeg/scene.mp4" ] && [ -e "$work/no_ffmpeg/diagnostics.png" ] \
  && pass "no ffmpeg: no movie, the plot still drawn" || fail "no ffmpeg: $(ls "$work/no_ffmpeg")"
PATH=$work/only_ffmpeg run no_gnuplot
one_warning $? no_gnuplot "lamella: warning: no gnuplot on PATH: $work/no_gnuplot/diagnostics.png not drawn"
[ -e "$work/no_gnuplot/scene.mp4" ] && [ ! -e "$work/no_gnuplot/diagnostics.png" ] \
  && pass "no gnuplot: no plot, the movie still made" || fail "no gnuplot: $(ls "$work/no_gnuplot")"
PATH=$work/bad_ffmpeg run failing_ffmpeg
one_warning $? failing_ffmpeg "scene.mp4 not made: $work/bad_ffmpeg/ffmpeg failed (exit 1): Unknown encoder libx264"
[ ! -e "$work/failing_ffmpeg/scene.mp4" ] && pass "failing ffmpeg: no movie" || fail "failing ffmpeg left a movie"
no_leftovers "failing ffmpeg" "$work/failing_ffmpeg"

# --- bad entries: one line naming the entry, exit 1, nothing written --------------------
expect_error() { # expect_error NAME NEEDLE ARGS...
  local name=$1 needle=$2
  shift 2
  run "$name" "$@"
  local rc=$?
  if [ $rc -eq 1 ] && [ "$(wc -l < "$work/$name.err")" -eq 1 ] && grep -qF -- "$needle" "$work/$name.err" &&
     [ ! -e "$work/$name" ]; then
    pass "$name: $(cat "$work/$name.err")"
  else
    fail "$name: exit $rc (want 1), want one line with '$needle', no output folder:"
    cat "$work/$name.err"
  fi
}
expect_error "negative frame rate" "Images/Frames per second = '-5': the frame rate must be positive" \
  -s "Images/Frames per second=-5"
expect_error "zero frame rate" "Images/Frames per second = '0': the frame rate must be positive" \
  -s "Images/Frames per second=0"
expect_error "negative playback speed" "Images/Playback speed = '-1'" -s "Images/Playback speed=-1"
expect_error "unknown output format" "Formats" -s "Output/Formats=vtu, obj"
expect_error "unknown movie format" "Movie formats" -s "Images/Movie formats=mp4, avi"
expect_error "no movie format" "Images/Movie formats = '': name mp4, webm or both" -s "Images/Movie formats="
expect_error "unknown PLY encoding" "PLY encoding" -s "Output/PLY encoding=hex"

# --- the frames so far: a run broken down or interrupted ------------------------------
# Far beyond the explicit wave step's limit, unchecked: thickness negative at step 6.
run broken -s "Thickness waves/Integrator=symplectic euler" -s "Thickness waves/Check stability limit=false" \
  -s "Simulation/Time step=0.1" -s "Simulation/End time=10" -s "Physics/Flow tension=10"
rc=$?
n=$(ls "$work/broken/scene_images" | wc -l)
[ $rc -eq 3 ] && [ "$(wc -l < "$work/broken.err")" -eq 1 ] && [ "$n" -ge 2 ] \
  && pass "broken down: exit 3, one line, $n images" || { fail "broken run: exit $rc, $n images"; cat "$work/broken.err"; }
plot_ok "broken down" "$work/broken"
expect_movie "broken down: a frame per image so far" "$work/broken/scene.mp4" "$n" "$(awk "BEGIN { printf \"%.6f\", $n / 10 }")"

"$lamella" "$work/film.prm" -s "Output/Directory=$work/stopped" -s "Simulation/End time=1000" \
  > "$work/stopped.out" 2> "$work/stopped.err" &
pid=$!
for _ in $(seq 300); do
  [ "$(ls "$work/stopped/scene_images" 2> /dev/null | wc -l)" -ge 4 ] && break
  sleep 0.1
done
kill -TERM $pid
wait $pid
rc=$?
n=$(ls "$work/stopped/scene_images" | wc -l)
[ $rc -eq 143 ] && pass "interrupted: exit 143 after $n images" || { fail "interrupted: exit $rc"; cat "$work/stopped.err"; }
plot_ok "interrupted" "$work/stopped"
expect_movie "interrupted: a frame per image so far" "$work/stopped/scene.mp4" "$n" "$(awk "BEGIN { printf \"%.6f\", $n / 10 }")"

# --- PLY export, read back by Python's standard library ----------------------------
for encoding in ascii binary; do
  run "ply_$encoding" -s "Output/Formats=vtu, ply" -s "Output/PLY encoding=$encoding" -s "Output/Interval=5" \
    -s "Images/Interval=0"
  counts=$(sed -n 's/.*: \([0-9]*\) vertices, \([0-9]*\) triangles.*/\1 \2/p' "$work/ply_$encoding.out")
  # shellcheck disable=SC2086
  if python3 "$src/tests/ply_check.py" "$work/ply_$encoding/scene_ply" "$work/ply_$encoding/diagnostics.csv" \
       $counts "400 + 2000*x + 1000*y" > "$work/ply_$encoding.check"; then
    pass "PLY $encoding read back ($counts): $(grep -c PASS "$work/ply_$encoding.check") checks"
  else
    fail "PLY $encoding read back:"
    cat "$work/ply_$encoding.check"
  fi
done
head -3 "$work/ply_binary/scene_ply/index.csv" | tr '\n' ' ' | grep -qx "step,time,file 0,0,scene_000000.ply 5,0.05,scene_000005.ply " \
  && pass "index.csv lists steps 0, 5, 10" || fail "index.csv: $(cat "$work/ply_binary/scene_ply/index.csv")"

finish
