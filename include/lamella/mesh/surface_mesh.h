#pragma once

#include <deal.II/base/point.h>
#include <deal.II/base/types.h>
#include <deal.II/grid/tria.h>

#include <array>
#include <string>
#include <vector>

namespace lamella
{
  /// The model's own triangle mesh, kept beside deal.II's triangulation:
  /// plain arrays the film physics, tracing and (later) junction logic and
  /// remeshing work on. Triangle t is active cell t of the triangulation
  /// built from it, and vertex v carries P1 degree of freedom v.
  struct SurfaceMesh
  {
    /// A wire: a boundary edge with the id of the gmsh physical curve (or
    /// generator side) it lies on.
    struct WireEdge
    {
      std::array<unsigned int, 2> vertices;
      dealii::types::boundary_id  id;
    };

    std::vector<dealii::Point<3>>            vertices;
    std::vector<std::array<unsigned int, 3>> triangles;
    /// Optional: the two air regions each triangle separates (0 = outside).
    std::vector<std::array<int, 2>>          regions;
    std::vector<WireEdge>                    wire_edges;
    /// validate_and_orient() gives boundary edges not in wire_edges this id.
    dealii::types::boundary_id               default_wire_id = 0;

    unsigned int n_vertices() const { return vertices.size(); }
    unsigned int n_triangles() const { return triangles.size(); }
  };

  /// Checks indices, finiteness, degenerate triangles and edge valence (a
  /// non-manifold edge is reported: foams need the sheet split of MODEL.md
  /// section 5), drops unused vertices and orients each connected component
  /// consistently (closed ones with outward normals). @p what names the
  /// source in error messages.
  void validate_and_orient(SurfaceMesh &mesh, const std::string &what);

  /// Connected film components: component id per triangle, and their count.
  std::vector<unsigned int> triangle_components(const SurfaceMesh &mesh,
                                                unsigned int &n_components);

  /// Builds a level-0 Triangulation<2,3> whose cells and vertices follow the
  /// mesh's order, with wire edges as boundary ids.
  void build_triangulation(const SurfaceMesh &mesh,
                           dealii::Triangulation<2, 3> &tria);

  /// The active cells of a (possibly refined) triangulation as a mesh.
  SurfaceMesh surface_mesh_from(const dealii::Triangulation<2, 3> &tria);

  /// Regular 1:4 refinement, done by deal.II.
  void refine_uniformly(SurfaceMesh &mesh, unsigned int times);
} // namespace lamella
