#pragma once

#include <lamella/io/diagnostics.h>
#include <lamella/io/output.h>
#include <lamella/io/run_identity.h>
#include <lamella/physics/film_state.h>

#include <cstdint>
#include <string>
#include <vector>

namespace lamella
{
  /// The scene a run was started with: the parameter file's name and text
  /// as read, and the -s overrides applied after it.
  struct SceneText
  {
    std::string              file_name;
    std::string              text;
    std::vector<std::string> overrides;
  };

  /// What the run has measured and written so far, beyond the film itself:
  /// so that a resumed run reports drift against the original start and
  /// continues the same output files.
  struct RunRecord
  {
    std::vector<double> initial_masses;        ///< per film component, at step 0
    double              initial_max_thickness = 0; ///< [m], the blow-up detector's scale
    DiagnosticsRow      initial, last;          ///< summary.json's "initial" and "final"
    FieldSeries         fields;                 ///< VTU/HDF5 count and index records
    std::uint64_t       diagnostics_bytes = 0;  ///< length of diagnostics.csv
    std::uint64_t       diagnostics_digest = 0; ///< FNV-1a of those bytes (digest.h)
    double              wall_time = 0;          ///< wall seconds of the sessions so far
    /// Per listed stage, in order: what it carries between steps beyond
    /// FilmState (Stage::carried_state()).
    std::vector<std::vector<double>> stage_states;
    /// Which run this is (empty run_id: a checkpoint from before RUNI).
    RunIdentity identity;
  };

  /// A checkpoint read back. film holds the model's mesh and every field;
  /// film.fem is not stored (it is rebuilt from the mesh).
  struct Checkpoint
  {
    SceneText scene;
    FilmState film;
    RunRecord record;
  };

  /// The layout version this build writes and reads (doc/reliability.md).
  /// Bumped whenever a section changes its layout; a new section with a new
  /// tag can be added without a bump, as readers skip unknown sections.
  /// 2: vanished borders carry their age; 3: the remesh carries the
  /// slivers it left.
  constexpr std::uint32_t checkpoint_format_version = 3;

  /// DIRECTORY/checkpoint.lamella.
  std::string checkpoint_path(const std::string &directory);

  /// Writes atomically and durably: FILE.tmp, fsync, rename over FILE,
  /// fsync of the folder. Until the rename the previous checkpoint is
  /// untouched, so a kill at any instant leaves one whole checkpoint.
  /// Throws OutputError.
  void write_checkpoint(const std::string &file, const SceneText &scene,
                        const FilmState &film, const RunRecord &record);

  /// Reads and verifies (magic, byte order, format version, checksum,
  /// section sizes). Throws InputError with one line naming the file:
  /// missing, not a checkpoint, another format version, truncated or
  /// corrupted.
  Checkpoint read_checkpoint(const std::string &file);

  /// 64-bit FNV-1a of the mesh and every field of @p film, as 16 hex digits:
  /// two runs that end in the same digest ended in bit-identical states
  /// (summary.json "state_digest").
  std::string state_digest(const FilmState &film);
} // namespace lamella
