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
} // namespace lamella
