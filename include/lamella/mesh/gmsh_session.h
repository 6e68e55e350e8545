#pragma once

#include <string>

namespace lamella
{
  /// The gmsh library for the lifetime of the object: initialised quiet,
  /// errors thrown (AbortOnError), a fresh model; finalised on every path.
  /// gmsh has one global state, so at most one session exists at a time.
  class GmshSession
  {
  public:
    GmshSession();
    ~GmshSession();
    GmshSession(const GmshSession &) = delete;
    GmshSession &operator=(const GmshSession &) = delete;

    /// gmsh's last error message (one line), or @p fallback.
    static std::string last_error(const std::string &fallback);
  };
} // namespace lamella
