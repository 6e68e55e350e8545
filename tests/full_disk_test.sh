#!/usr/bin/env bash
# A disk that fills up during a run: one line on stderr naming the file and
# "No space left on device", exit code 1, no temporary file left, a PVD that
# lists only whole VTU files, and a checkpoint that still resumes to the
# state an undisturbed run reaches. Two ways to fill the disk:
#  - a tiny tmpfs (when run as root and mount works; skipped otherwise);
#  - /dev/full in place of one output's temporary file (any user).
# Usage: full_disk_test.sh LAMELLA_BINARY SOURCE_DIR
set -u
lamella=$1
src=$2
source "$(dirname "$0")/shell_checks.sh"
mounted=""
cleanup() {
  [ -n "$mounted" ] && umount "$mounted"
  rm -rf "$work"
}
trap cleanup EXIT

scene=$src/prm/capillary_waves_square.prm
settings=(-s "Simulation/End time=2" -s "Mesh/Rectangle/Subdivisions=24,24" -s "Output/Interval=5"
          -s "Output/Checkpoint interval=10" -s "Images/Interval=0" -s "Output/Progress=false")
digest() { sed -n 's/^  "state_digest": "\([0-9a-f]*\)".*/\1/p' "$1/summary.json"; }

"$lamella" "$scene" -s "Output/Directory=$work/reference" "${settings[@]}" > /dev/null 2>&1 \
  || { echo "FAIL the reference run"; exit 1; }

pvd_valid() { # every file the PVD lists is whole
  local dir=$1 f n=0
  tail -c 200 "$dir/capillary_waves_square.pvd" | grep -q "</VTKFile>" || return 1
  for f in $(grep -o 'file="[^"]*"' "$dir/capillary_waves_square.pvd" | sed 's/file="//; s/"$//'); do
    # A regular file, not what /dev/full was linked as.
    [ -f "$dir/$f" ] && [ ! -L "$dir/$f" ] || return 1
    tail -c 100 "$dir/$f" | grep -q "</VTKFile>" || return 1
    n=$((n + 1))
  done
  echo "$n"
}

# check_full NAME DIR: the run into DIR hit a full disk.
check_full() {
  local name=$1 dir=$2 rc=$3 lines
  lines=$(wc -l < "$work/$name.err")
  if [ "$rc" -eq 1 ] && [ "$lines" -eq 1 ] && grep -q "cannot write: No space left on device" "$work/$name.err"; then
    pass "$name: exit 1, one line: $(cat "$work/$name.err")"
  else
    fail "$name: exit $rc (want 1), $lines stderr line(s):"
    cat "$work/$name.err"
  fi
  ls "$dir" | grep -q '\.tmp$' && fail "$name: temporary files left: $(ls "$dir" | grep '\.tmp$')" \
    || pass "$name: no temporary file left"
  local n
  n=$(pvd_valid "$dir") && pass "$name: the PVD lists $n whole VTU files" || fail "$name: the PVD lists a broken file"
  # The checkpoint resumes (from a copy on a disk with room) to the state
  # the undisturbed run ends in.
  cp -r "$dir" "$work/$name-copy"
  if "$lamella" --resume "$work/$name-copy" > "$work/$name.resume" 2>&1 &&
     [ "$(digest "$work/$name-copy")" = "$(digest "$work/reference")" ]; then
    pass "$name: the checkpoint resumes to the undisturbed run's final state ($(digest "$work/reference"))"
  else
    fail "$name: resume from the checkpoint left on the full disk"
    cat "$work/$name.resume"
  fi
}

# --- /dev/full in place of the 7th VTU's temporary file ----------------------
mkdir -p "$work/devfull"
ln -s /dev/full "$work/devfull/capillary_waves_square_00006.vtu.tmp"
"$lamella" "$scene" -s "Output/Directory=$work/devfull" "${settings[@]}" > "$work/devfull.out" 2> "$work/devfull.err"
check_full devfull "$work/devfull" $?
grep -q "capillary_waves_square_00006.vtu: cannot write" "$work/devfull.err" \
  && pass "devfull: the message names the file" || fail "devfull: the message does not name the file"

# --- a 1 MB tmpfs ------------------------------------------------------------
mkdir -p "$work/disk"
if [ "$(id -u)" -eq 0 ] && mount -t tmpfs -o size=1m tmpfs "$work/disk" 2> /dev/null; then
  mounted=$work/disk
  "$lamella" "$scene" -s "Output/Directory=$work/disk" "${settings[@]}" > "$work/tmpfs.out" 2> "$work/tmpfs.err"
  check_full tmpfs "$work/disk" $?
  # HDF5 goes through MPI-IO, which prints its own line on a failed write:
  # the free space is checked before each HDF5 file instead.
  umount "$work/disk"
  mount -t tmpfs -o size=300k tmpfs "$work/disk"
  "$lamella" "$scene" -s "Output/Directory=$work/disk" "${settings[@]}" -s "Output/Formats=hdf5" \
    > "$work/hdf5.out" 2> "$work/hdf5.err"
  rc=$?
  if [ $rc -eq 1 ] && [ "$(wc -l < "$work/hdf5.err")" -eq 1 ] && grep -q "\.h5: cannot write: No space left" "$work/hdf5.err"; then
    pass "tmpfs, HDF5: exit 1, one line: $(cat "$work/hdf5.err")"
  else
    fail "tmpfs, HDF5: exit $rc:"
    cat "$work/hdf5.err"
  fi
  ls "$work/disk" | grep -q '\.tmp$' && fail "tmpfs, HDF5: temporary files left" || pass "tmpfs, HDF5: no temporary file left"
else
  echo "SKIP tmpfs: needs root and mount (the /dev/full case above covers the same paths)"
fi

finish
