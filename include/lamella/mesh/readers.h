#pragma once

#include <lamella/mesh/surface_mesh.h>

#include <string>

namespace lamella
{
  /// Wavefront OBJ: 'v x y z' and 'f a b c ...' (a/b/c index forms and
  /// negative indices accepted; polygons split into fans).
  SurfaceMesh read_obj(const std::string &file_name);

  /// A face-label file, the format of the authors' inputs: the number of
  /// regions, the number of faces (@p n_faces, the OBJ's), then one line
  /// 'a b' per face in the OBJ's face order: the two regions the face
  /// separates, the face's normal pointing out of a into b, and nothing
  /// after them but blank lines. Returns the labels per face; errors name
  /// the file and line.
  std::vector<std::array<int, 2>> read_face_labels(const std::string &file_name, unsigned int n_faces);

  /// gmsh, through its C++ API: a .geo file (meshed in 2D) or a .msh file.
  /// Physical curve tags become wire ids; physical surfaces named
  /// 'regions A B' label their triangles (A behind, B in front of the
  /// surface's normal), for foams with Plateau borders; a name that starts
  /// with 'regions' or a number but is no such label is an error, other
  /// names are no labels. Quadrangles are
  /// split into two triangles.
  /// @p size_factor scales gmsh's element sizes when it meshes a .geo
  /// (Mesh.MeshSizeFactor), for convergence studies.
  SurfaceMesh read_gmsh(const std::string &file_name, double size_factor = 1);

  /// By extension: .obj, .msh or .geo.
  SurfaceMesh read_mesh(const std::string &file_name, double size_factor = 1);
} // namespace lamella
