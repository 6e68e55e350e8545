#include <lamella/base/errors.h>
#include <lamella/io/atomic_file.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include <fcntl.h>
#include <unistd.h>

namespace lamella
{
  namespace
  {
    /// fsync through a fresh descriptor: the ofstream does not expose its own.
    bool sync_path(const std::string &path, int flags)
    {
      const int fd = ::open(path.c_str(), flags);
      if (fd < 0)
        return false;
      const bool ok = ::fsync(fd) == 0;
      return ::close(fd) == 0 && ok;
    }
  } // namespace

  std::string system_reason()
  {
    return errno ? std::strerror(errno) : "unknown reason";
  }

  AtomicFile::AtomicFile(const std::string &file_path)
    : path(file_path), tmp(file_path + ".tmp")
  {
    errno = 0;
    out.open(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw OutputError(path + ": cannot write: " + system_reason());
  }

  AtomicFile::~AtomicFile()
  {
    if (!committed)
      {
        out.close();
        std::remove(tmp.c_str());
      }
  }

  void AtomicFile::commit(bool durable)
  {
    // errno is left as a failed write set it: that is the reason to report.
    out.flush();
    out.close();
    // A full disk shows up here at the latest: the last buffer is written
    // by flush/close.
    if (out.fail())
      throw OutputError(path + ": cannot write: " + system_reason());
    if (durable && !sync_path(tmp, O_RDONLY))
      throw OutputError(path + ": cannot write (fsync): " + system_reason());
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
      throw OutputError(path + ": cannot rename the new version into place: " +
                        system_reason());
    committed = true;
    if (durable)
      {
        const auto folder = std::filesystem::path(path).parent_path();
        sync_path(folder.empty() ? "." : folder.string(), O_RDONLY | O_DIRECTORY);
      }
  }

  void rename_into_place(const std::string &from, const std::string &to)
  {
    errno = 0;
    if (std::rename(from.c_str(), to.c_str()) != 0)
      {
        const std::string reason = system_reason();
        std::remove(from.c_str());
        throw OutputError(to + ": cannot rename the new version into place: " + reason);
      }
  }
} // namespace lamella
