#include <lamella/base/errors.h>
#include <lamella/mesh/gmsh_session.h>
#include <lamella/mesh/readers.h>
#include <lamella/mesh/sheets.h>

#include <gmsh.h>

#include <algorithm>
#include <cctype>
#include <climits>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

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
              mesh.triangles.push_back({{corners[0], corners[k], corners[k + 1]}});
          }
        // Normals, texture coordinates, groups and materials carry no film data.
      }
    if (mesh.triangles.empty())
      throw InputError(file_name + ": no faces found (is this a Wavefront OBJ file?)");
    return mesh;
  }

  std::vector<std::array<int, 2>> read_face_labels(const std::string &file_name, unsigned int n_faces)
  {
    require_readable(file_name);
    std::ifstream in(file_name);
    std::string   line;
    unsigned int  number = 0;
    const auto    next_line = [&](const std::string &expected) {
      while (std::getline(in, line))
        {
          ++number;
          if (line.find_first_not_of(" \t\r") != std::string::npos)
            return;
        }
      throw InputError(file_name + ":" + std::to_string(number) + ": the file ends where " + expected +
                       " should follow");
    };
    const auto count = [&](const std::string &what) {
      next_line(what);
      std::istringstream words(line);
      long               n = -1;
      std::string        rest;
      if (!(words >> n) || n < 0 || (words >> rest))
        throw InputError(file_name + ":" + std::to_string(number) + ": expected " + what + ", got '" +
                         collapse_whitespace(line) + "'");
      return n;
    };
    const long         n_regions   = count("the number of regions");
    const long         faces       = count("the number of faces");
    const unsigned int header_line = number;
    if (faces != long(n_faces))
      throw InputError(file_name + ":" + std::to_string(number) + ": labels for " + std::to_string(faces) +
                       " faces, but the mesh has " + std::to_string(n_faces));
    std::vector<std::array<int, 2>> labels(n_faces);
    for (unsigned int f = 0; f < n_faces; ++f)
      {
        next_line("the labels of face " + std::to_string(f + 1));
        std::istringstream words(line);
        long               a = -1, b = -1;
        std::string        rest;
        if (!(words >> a >> b) || (words >> rest))
          throw InputError(file_name + ":" + std::to_string(number) + ": expected two region numbers 'a b', got '" +
                           collapse_whitespace(line) + "'");
        if (a < 0 || b < 0 || a >= n_regions || b >= n_regions)
          throw InputError(file_name + ":" + std::to_string(number) + ": region " +
                           std::to_string(a < 0 || a >= n_regions ? a : b) + " is outside 0.." +
                           std::to_string(n_regions - 1));
        labels[f] = {{int(a), int(b)}};
      }
    // A longer file is another mesh's, or the header is wrong: either way
    // the labels would not be the faces'.
    while (std::getline(in, line))
      if (++number; line.find_first_not_of(" \t\r") != std::string::npos)
        throw InputError(file_name + ":" + std::to_string(number) + ": more face labels than the " +
                         std::to_string(faces) + " faces line " + std::to_string(header_line) +
                         " declares (and the mesh has)");
    return labels;
  }

  namespace
  {
    /// "regions A B" (or just "A B"): the labels a physical surface gives.
    /// False for a name that is no label (a name of its own, "film"); a
    /// name meant as one but malformed ("regions 1", "regions a b",
    /// "0 0 0") throws: dropping it would label the mesh automatically.
    bool parse_regions(const std::string &name, std::array<int, 2> &regions, const std::string &where)
    {
      std::istringstream words(name);
      std::string        first, rest;
      if (!(words >> first))
        return false;
      std::string lower = first;
      std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
      const bool keyword = lower == "regions";
      if (!keyword && first.find_first_not_of("+-0123456789") != std::string::npos)
        return false;
      if (!keyword)
        words = std::istringstream(name);
      long a = -1, b = -1;
      if (!(words >> a >> b) || (words >> rest) || a < 0 || b < 0 || a > INT_MAX || b > INT_MAX)
        throw InputError(where + " '" + name +
                         "' is no region label: expected 'regions A B', two region numbers >= 0 (0 the "
                         "outside air), A behind and B in front of the surface");
      regions = {{int(a), int(b)}};
      return true;
    }
  } // namespace

  SurfaceMesh read_gmsh(const std::string &file_name, double size_factor)
  {
    require_readable(file_name);
    GmshSession session;
    try
      {
        gmsh::open(file_name);
      }
    catch (...)
      {
        throw InputError(file_name + ": gmsh cannot read it: " + GmshSession::last_error("unknown error"));
      }
    std::vector<int> types;
    gmsh::model::mesh::getElementTypes(types, 2);
    gmsh::option::setNumber("Mesh.MeshSizeFactor", size_factor);
    if (types.empty())
      if (const std::string error = GmshSession::generate(2); !error.empty())
        throw InputError(file_name + ": gmsh could not mesh it: " + error);

    SurfaceMesh                                         mesh;
    const std::unordered_map<std::size_t, unsigned int> index = GmshSession::append_nodes(mesh.vertices);
    const auto vertex = [&](std::size_t tag) {
      const auto it = index.find(tag);
      if (it == index.end())
        throw InputError(file_name + ": an element refers to node " + std::to_string(tag) + ", which is not defined");
      return it->second;
    };

    // Region labels of the physical surfaces named 'regions A B'.
    std::map<int, std::array<int, 2>> surface_regions;
    gmsh::vectorpair                  groups;
    gmsh::model::getPhysicalGroups(groups, 2);
    for (const auto &[dim, tag] : groups)
      {
        std::string name;
        gmsh::model::getPhysicalName(dim, tag, name);
        std::array<int, 2> regions;
        if (!parse_regions(name, regions, file_name + ": physical surface " + std::to_string(tag)))
          continue;
        std::vector<int> surfaces;
        gmsh::model::getEntitiesForPhysicalGroup(dim, tag, surfaces);
        for (const int s : surfaces)
          surface_regions[s] = regions;
      }

    gmsh::vectorpair surfaces;
    gmsh::model::getEntities(surfaces, 2);
    for (const auto &[dim, tag] : surfaces)
      {
        std::vector<int>                      element_types;
        std::vector<std::vector<std::size_t>> element_tags, node_tags;
        gmsh::model::mesh::getElements(element_types, element_tags, node_tags, dim, tag);
        const bool labelled = surface_regions.count(tag);
        for (unsigned int k = 0; k < element_types.size(); ++k)
          {
            const int          type = element_types[k];
            const unsigned int n    = type == 2 ? 3 : (type == 3 ? 4 : 0);
            if (n == 0)
              throw InputError(file_name + ": surface " + std::to_string(tag) + " has elements of gmsh type " +
                               std::to_string(type) +
                               "; lamella takes linear triangles and quadrangles (Mesh.ElementOrder = 1)");
            const auto &nodes = node_tags[k];
            for (unsigned int e = 0; e + n <= nodes.size(); e += n)
              for (unsigned int fan = 1; fan + 1 < n; ++fan)
                {
                  mesh.triangles.push_back({{vertex(nodes[e]), vertex(nodes[e + fan]), vertex(nodes[e + fan + 1])}});
                  if (labelled)
                    mesh.regions.push_back(surface_regions[tag]);
                }
          }
        if (!surface_regions.empty() && !labelled && !element_types.empty())
          throw InputError(file_name + ": surface " + std::to_string(tag) +
                           " is in no physical surface named 'regions A B' while others are: label every "
                           "surface or none");
      }
    if (mesh.triangles.empty())
      throw InputError(file_name + ": no surface elements (is there a surface to mesh?)");

    // Wires: the lines of physical curves, with the curve's tag as id.
    gmsh::model::getPhysicalGroups(groups, 1);
    for (const auto &[dim, tag] : groups)
      {
        if (tag < 0 || tag >= int(plateau_border_id))
          throw InputError(file_name + ": physical curve tag " + std::to_string(tag) + " is not a wire id (0.." +
                           std::to_string(plateau_border_id - 1) + ")");
        std::vector<int> curves;
        gmsh::model::getEntitiesForPhysicalGroup(dim, tag, curves);
        for (const int c : curves)
          {
            std::vector<int>                      element_types;
            std::vector<std::vector<std::size_t>> element_tags, node_tags;
            gmsh::model::mesh::getElements(element_types, element_tags, node_tags, dim, c);
            for (unsigned int k = 0; k < element_types.size(); ++k)
              if (element_types[k] == 1)
                for (unsigned int e = 0; e + 2 <= node_tags[k].size(); e += 2)
                  mesh.wire_edges.push_back(
                    {{{vertex(node_tags[k][e]), vertex(node_tags[k][e + 1])}}, dealii::types::boundary_id(tag)});
          }
      }
    return mesh;
  }

  SurfaceMesh read_mesh(const std::string &file_name, double size_factor)
  {
    const std::string ext = extension(file_name);
    if (ext == ".obj")
      return read_obj(file_name);
    if (ext == ".msh" || ext == ".geo")
      return read_gmsh(file_name, size_factor);
    throw InputError(file_name + ": unknown mesh format '" + ext +
                     "' (expected .obj, .msh or .geo)");
  }
} // namespace lamella
