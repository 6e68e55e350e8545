#pragma once

#include <string>
#include <vector>

namespace lamella
{
  /// Which run a checkpoint and the files beside it belong to (checkpoint
  /// section RUNI, summary.json "run_id"), so that a checkpoint copied into
  /// another run's folder is refused instead of continuing that run's files
  /// (app/run_folder.h).
  struct RunIdentity
  {
    /// 16 hex digits drawn when the run starts and kept across resumes;
    /// empty for a checkpoint written before checkpoints named their run.
    std::string run_id;
    /// FNV-1a of the scene text and the -s overrides the run started with.
    std::string scene_digest;
    /// The scene file's absolute path when the run started.
    std::string scene_file;
    /// The output folder (canonical path) the checkpoint was written into.
    std::string directory;
  };

  /// A new run's identity: a fresh id, the digest of the scene text and
  /// overrides, the scene file's absolute path (directory is filled in when
  /// the output folder exists).
  RunIdentity new_run_identity(const std::string &scene_file, const std::string &scene_text,
                               const std::vector<std::string> &overrides);
} // namespace lamella
