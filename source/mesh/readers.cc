#include <deal.II/grid/grid_in.h>

#include <lamella/base/errors.h>
#include <lamella/mesh/readers.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

namespace lamella
{
  namespace
  {
    std::string extension(const std::string &file_name)
    {
      return std::filesystem::path(file_name).extension().string();
    }

    void require_readable(const std::string &file_name)
    {
      if (!std::filesystem::is_regular_file(file_name) ||
          !std::ifstream(file_name).good())
        throw InputError(file_name + ": no such mesh file (or not readable)");
    }

    /// "12", "12/3", "12//4", "-1": the vertex index (0-based).
    unsigned int obj_vertex_index(const std::string &token, unsigned int n_vertices,
                                  const std::string &where)
    {
      long index = 0;
      try
        {
          index = std::stol(token.substr(0, token.find('/')));
        }
      catch (const std::exception &)
        {
          throw InputError(where + ": bad face index '" + token + "'");
        }
      if (index < 0)
        index += long(n_vertices) + 1;
      if (index < 1 || index > long(n_vertices))
        throw InputError(where + ": face index " + token + " is out of range (" +
                         std::to_string(n_vertices) + " vertices so far)");
      return index - 1;
    }
  } // namespace

  SurfaceMesh read_obj(const std::string &file_name)
  {
    require_readable(file_name);
    std::ifstream in(file_name);
    SurfaceMesh   mesh;
    std::string   line;
    unsigned int  number = 0;
    while (std::getline(in, line))
      {
        ++number;
        const std::string where = file_name + ":" + std::to_string(number);
        std::istringstream words(line);
        std::string        tag;
        if (!(words >> tag) || tag[0] == '#')
          continue;
        if (tag == "v")
          {
            dealii::Point<3> p;
            if (!(words >> p[0] >> p[1] >> p[2]))
              throw InputError(where + ": expected 'v x y z'");
            mesh.vertices.push_back(p);
          }
        else if (tag == "f")
          {
            std::vector<unsigned int> corners;
            std::string               token;
            while (words >> token)
              corners.push_back(obj_vertex_index(token, mesh.n_vertices(), where));
            if (corners.size() < 3)
              throw InputError(where + ": a face needs at least three vertices");
            for (unsigned int k = 1; k + 1 < corners.size(); ++k)
              mesh.triangles.push_back({corners[0], corners[k], corners[k + 1]});
          }
        // Normals, texture coordinates, groups and materials carry no film data.
      }
    if (mesh.triangles.empty())
      throw InputError(file_name + ": no faces found (is this a Wavefront OBJ file?)");
    return mesh;
  }

  SurfaceMesh read_gmsh(const std::string &file_name)
  {
    require_readable(file_name);
    std::string msh = file_name;
    std::filesystem::path scratch;
    if (extension(file_name) == ".geo")
      {
        scratch = std::filesystem::temp_directory_path() /
                  ("lamella-" + std::to_string(::getpid()) + ".msh");
        const std::string command = "gmsh -2 -format msh22 -v 2 '" + file_name +
                                    "' -o '" + scratch.string() + "' > '" +
                                    scratch.string() + ".log' 2>&1";
        const int status = std::system(command.c_str());
        std::ifstream log(scratch.string() + ".log");
        std::string   first_error, line;
        while (std::getline(log, line))
          if (first_error.empty() && line.find("rror") != std::string::npos)
            first_error = line;
        std::filesystem::remove(scratch.string() + ".log");
        if (status != 0 || !std::filesystem::exists(scratch))
          throw InputError(file_name + ": gmsh could not mesh it" +
                           (first_error.empty() ? std::string(" (is gmsh installed?)")
                                                : ": " + collapse_whitespace(first_error)));
        msh = scratch.string();
      }

    dealii::Triangulation<2, 3> tria;
    dealii::GridIn<2, 3>        grid_in(tria);
    std::ifstream               in(msh);
    try
      {
        grid_in.read_msh(in);
      }
    catch (const dealii::ExceptionBase &exc)
      {
        if (!scratch.empty())
          std::filesystem::remove(scratch);
        throw InputError(file_name + ": not a readable gmsh mesh: " + one_line(exc));
      }
    if (!scratch.empty())
      std::filesystem::remove(scratch);
    return surface_mesh_from(tria);
  }

  SurfaceMesh read_mesh(const std::string &file_name)
  {
    const std::string ext = extension(file_name);
    if (ext == ".obj")
      return read_obj(file_name);
    if (ext == ".msh" || ext == ".geo")
      return read_gmsh(file_name);
    throw InputError(file_name + ": unknown mesh format '" + ext +
                     "' (expected .obj, .msh or .geo)");
  }
} // namespace lamella
