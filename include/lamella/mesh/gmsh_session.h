#pragma once

#include <deal.II/base/point.h>

#include <cstddef>
#include <string>
#include <unordered_map>
#include <vector>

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

    /// Meshes in @p dim dimensions. gmsh meshes surfaces in OpenMP regions,
    /// where an exception would terminate the program, so errors are not
    /// thrown there but read from the log: an empty string means success.
    static std::string generate(int dim);

    /// Appends the meshed model's nodes to @p vertices; returns each node
    /// tag's index there.
    static std::unordered_map<std::size_t, unsigned int> append_nodes(std::vector<dealii::Point<3>> &vertices);
  };
} // namespace lamella
