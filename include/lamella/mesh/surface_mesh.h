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
  /// plain arrays the film physics, tracing, junction logic and (later)
  /// remeshing work on. It may be non-manifold (a foam: three or more
  /// triangles on a Plateau-border edge); deal.II then gets it split into
  /// manifold sheets (mesh/sheets.h). Triangle t is active cell t of the
  /// triangulation built from it, and vertex v carries P1 degree of freedom v.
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
    /// Region labels, one pair per triangle or none: regions[t] = {behind,
    /// in front}, the air regions on the two sides of triangle t, its normal
    /// (counter-clockwise order) pointing out of regions[t][0] into
    /// regions[t][1]. 0 is the outside air, 1, 2, ... one per bubble; an open
    /// film on a wire has the same region on both sides. (The order of the
    /// authors' face-label files.) A closed bubble with outward normals is
    /// {1, 0}.
    std::vector<std::array<int, 2>>          regions;
    std::vector<WireEdge>                    wire_edges;
    /// validate_and_orient() gives boundary edges not in wire_edges this id.
    dealii::types::boundary_id               default_wire_id = 0;

    unsigned int n_vertices() const { return vertices.size(); }
    unsigned int n_triangles() const { return triangles.size(); }
    bool         labelled() const { return !regions.empty(); }
  };

  /// Every undirected edge of a mesh once, with the triangles that use it:
  /// edge e joins vertices[e] (lower index first) and is used by
  /// triangle[offset[e]] .. triangle[offset[e+1]-1]. Sorted by vertex pair,
  /// so an edge is found by binary search. Reordering a triangle's vertices
  /// (orienting) keeps it valid; other edits need a new one.
  struct EdgeIncidence
  {
    std::vector<std::array<unsigned int, 2>> vertices;
    std::vector<unsigned int>                offset;
    std::vector<unsigned int>                triangle;

    explicit EdgeIncidence(const SurfaceMesh &mesh);
    unsigned int n_edges() const { return vertices.size(); }
    unsigned int valence(unsigned int e) const { return offset[e + 1] - offset[e]; }
    /// The edge joining a and b, or invalid_unsigned_int.
    unsigned int find(unsigned int a, unsigned int b) const;
  };

  /// How errors name the edge between vertices a and b: "edge (a, b)",
  /// numbered from 1 as in the mesh file.
  std::string edge_name(unsigned int a, unsigned int b);

  /// Checks indices, finiteness, degenerate and duplicate triangles, names
  /// unnamed boundary edges (wires), orients the mesh, and at the end drops
  /// unused vertices (so errors name vertices as the mesh came, e.g. an
  /// OBJ's own numbers). Unlabelled: each connected component
  /// consistently, closed ones with outward normals; a non-manifold edge is
  /// an error that says how to supply labels. Labelled (a foam): the
  /// bubbles numbered 1..N without gaps, each film (manifold patch)
  /// oriented consistently, swapping a flipped triangle's labels with it,
  /// then the labels are checked against the geometry (mesh/region_labels.h).
  /// @p what names the source in error messages.
  void validate_and_orient(SurfaceMesh &mesh, const std::string &what);

  /// Connected components (through shared vertices, so the films of a foam
  /// are one component): component id per triangle, and their count.
  std::vector<unsigned int> triangle_components(const SurfaceMesh &mesh,
                                                unsigned int &n_components);

  /// True if some edge is used by three or more triangles.
  bool has_non_manifold_edges(const EdgeIncidence &edges);

  /// Builds a level-0 Triangulation<2,3> whose cells and vertices follow the
  /// mesh's order, with wire edges as boundary ids. The mesh must be
  /// manifold (give a foam's sheets).
  void build_triangulation(const SurfaceMesh &mesh,
                           dealii::Triangulation<2, 3> &tria);

  /// Regular 1:4 refinement, @p times over: a new vertex at the middle of
  /// every edge (not projected), labels and wire ids inherited. Works on
  /// non-manifold meshes (deal.II's refinement does not, MODEL.md 5).
  void refine_uniformly(SurfaceMesh &mesh, unsigned int times);
} // namespace lamella
