#pragma once

#include <lamella/mesh/surface_mesh.h>

#include <string>

namespace lamella
{
  /// Wavefront OBJ: 'v x y z' and 'f a b c ...' (a/b/c index forms and
  /// negative indices accepted; polygons split into fans).
  SurfaceMesh read_obj(const std::string &file_name);

  /// gmsh: a .msh file (format 2.2 or 4.x, read by deal.II's GridIn) or a
  /// .geo file, meshed first by the gmsh executable. Physical curve tags
  /// become wire ids.
  SurfaceMesh read_gmsh(const std::string &file_name);

  /// By extension: .obj, .msh or .geo.
  SurfaceMesh read_mesh(const std::string &file_name);
} // namespace lamella
