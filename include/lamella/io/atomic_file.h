#pragma once

#include <fstream>
#include <string>

namespace lamella
{
  /// A file that appears under its name complete or not at all: it is
  /// written to NAME.tmp and renamed over NAME by commit(), so a reader (a
  /// ParaView session, a resumed run) never sees half of it and the old
  /// version stays until the new one is whole. Failures throw OutputError
  /// naming the file and the system's reason; the temporary file is removed
  /// on every path that does not commit.
  class AtomicFile
  {
  public:
    explicit AtomicFile(const std::string &path);
    ~AtomicFile();
    AtomicFile(const AtomicFile &) = delete;
    AtomicFile &operator=(const AtomicFile &) = delete;

    std::ostream &stream() { return out; }
    const std::string &temporary_path() const { return tmp; }

    /// Closes, checks, and renames into place. @p durable: fsync the file
    /// before and its folder after the rename, so the new version survives
    /// a power cut too (checkpoints); plain outputs skip it.
    void commit(bool durable = false);

  private:
    std::string   path, tmp;
    std::ofstream out;
    bool          committed = false;
  };

  /// Renames @p from over @p to after a writer outside our control (HDF5,
  /// libpng) wrote @p from; throws OutputError and removes @p from on
  /// failure.
  void rename_into_place(const std::string &from, const std::string &to);

  /// The system's reason for the last failed call, e.g. "No space left on
  /// device".
  std::string system_reason();
} // namespace lamella
