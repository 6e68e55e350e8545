#include <lamella/base/errors.h>
#include <lamella/mesh/gmsh_session.h>

#include <gmsh.h>

namespace lamella
{
  GmshSession::GmshSession()
  {
    gmsh::initialize(0, nullptr, /*readConfigFiles=*/false);
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("General.AbortOnError", 2); // throw on the first error
    gmsh::option::setNumber("General.NumThreads", 1);
    gmsh::logger::start();
    gmsh::model::add("lamella");
  }

  GmshSession::~GmshSession()
  {
    try
      {
        gmsh::logger::stop();
        gmsh::finalize();
      }
    catch (...)
      {
      }
  }

  std::string GmshSession::generate(int dim)
  {
    gmsh::logger::stop();
    gmsh::logger::start(); // a fresh log: only this meshing's errors
    gmsh::option::setNumber("General.AbortOnError", 0);
    std::string error;
    try
      {
        gmsh::model::mesh::generate(dim);
      }
    catch (...)
      {
        error = last_error("unknown error");
      }
    gmsh::option::setNumber("General.AbortOnError", 2);
    if (!error.empty())
      return error;
    std::vector<std::string> log;
    gmsh::logger::get(log);
    for (const auto &line : log)
      if (line.rfind("Error", 0) == 0)
        return collapse_whitespace(line);
    return "";
  }

  std::string GmshSession::last_error(const std::string &fallback)
  {
    std::string error;
    try
      {
        gmsh::logger::getLastError(error);
      }
    catch (...)
      {
      }
    error = collapse_whitespace(error);
    return error.empty() ? fallback : error;
  }

  std::unordered_map<std::size_t, unsigned int> GmshSession::append_nodes(std::vector<dealii::Point<3>> &vertices)
  {
    std::vector<std::size_t> tags;
    std::vector<double>      x, parametric;
    gmsh::model::mesh::getNodes(tags, x, parametric);
    std::unordered_map<std::size_t, unsigned int> index;
    for (unsigned int i = 0; i < tags.size(); ++i)
      {
        index[tags[i]] = vertices.size();
        vertices.emplace_back(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
      }
    return index;
  }
} // namespace lamella
