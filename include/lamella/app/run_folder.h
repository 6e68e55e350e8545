#pragma once

#include <lamella/io/checkpoint.h>

#include <string>
#include <vector>

namespace lamella
{
  /// Before a resume writes anything: is the checkpoint @p file (read as
  /// @p checkpoint) the one of the run whose files are in @p directory?
  /// Refused, with one InputError line naming both runs:
  /// - summary.json there is of another run (another run id): the
  ///   checkpoint was copied from elsewhere, or a later run without
  ///   checkpoints wrote into the folder;
  /// - diagnostics.csv there does not begin with the bytes the checkpoint
  ///   saw (their digest);
  /// - the checkpoint was written in another folder and none of its run's
  ///   files are here (a checkpoint copied alone);
  /// - a VTU or HDF5 file its indices list is missing (the resumed PVD/XDMF
  ///   would list it).
  /// A whole folder moved or copied elsewhere is its run's, and continues.
  /// Returns the lines to tell the user: the folder was moved, the scene
  /// file changed since the run started (the checkpoint's copy is used),
  /// the checkpoint predates run identities (only the field files checked).
  std::vector<std::string> check_run_folder(const std::string &file, const std::string &directory,
                                            const Checkpoint &checkpoint);
} // namespace lamella
