#pragma once

#include <deal.II/base/point.h>

#include <lamella/physics/film_state.h>

#include <array>
#include <string>
#include <vector>

namespace lamella
{
  /// The directions a vertex may move in (the paper moves films only
  /// normally; their tangential motion is the Eulerian flow): a film vertex
  /// along its normal (1), a vertex on a Plateau border in the plane
  /// normal to the border (2), a junction vertex freely (3), a vertex on a
  /// wire not at all (0). Orthonormal bases, per model vertex.
  struct NormalSpaces
  {
    std::vector<unsigned char>          dimension;
    std::vector<std::array<Tangent, 3>> basis;
    /// Unknowns of vertex i: offset[i] .. offset[i] + dimension[i].
    std::vector<unsigned int>           offset;

    explicit NormalSpaces(const FilmState &state);
    /// Recomputes the bases from the current positions (same dimensions).
    void update(const FilmState &state);
    unsigned int n_unknowns() const { return offset.back(); }
    /// P v: the part of @p v in vertex i's normal space.
    Tangent project(unsigned int i, const Tangent &v) const;
  };

  /// The triangles around each vertex (a CSR table): vertex i's are
  /// triangle[offset[i]] .. triangle[offset[i+1]-1]. Built once per mesh.
  struct VertexStars
  {
    std::vector<unsigned int> offset, triangle;
    explicit VertexStars(const SurfaceMesh &mesh);
  };

  /// Moves the vertices by two motions of different nature:
  /// - to @p positions, the film's own (normal) motion, which stretches the
  ///   liquid (paper 4.3): each vertex keeps its liquid volume h_i A_i
  ///   (lumped areas), so the film thins where it stretches, and the P0
  ///   velocity keeps its coefficients in its triangle's edge basis;
  /// - then by @p slide (if given), a move of the mesh along the film
  ///   (tangential relaxation, remeshing) that moves no liquid: h (and dh/dt) are re-sampled at the slid vertices by P1
  ///   interpolation in the film as it stood before the slide, then scaled
  ///   per connected component (@p component, as vertex_components() gives;
  ///   computed here when not passed) to its exact liquid volume. So a
  ///   uniform h stays uniform and a linear one on a flat film linear, to
  ///   round-off; the velocity keeps each triangle's vector, turned into
  ///   the slid triangle's plane.
  /// The operators are reassembled in place once and state.geometry_version
  /// counts the change. @p stars: the mesh's VertexStars (built here when
  /// not passed).
  void move_surface(FilmState &state, const std::vector<dealii::Point<3>> &positions,
                    const std::vector<Tangent> *slide = nullptr,
                    const std::vector<unsigned int> *component = nullptr, unsigned int n_components = 0,
                    const VertexStars *stars = nullptr);

  /// The P1 field @p field of the mesh with vertices @p at, sampled at
  /// vertex i + @p slide[i] for every vertex (unchanged where the slide is
  /// zero): interpolated in the triangle of vertex i's star that holds the
  /// point (projected onto its plane), or the nearest one with its
  /// barycentric coordinates clipped, so the result is bounded by the
  /// field's values around each vertex.
  Vector resample_slid(const SurfaceMesh &mesh, const std::vector<dealii::Point<3>> &at, const VertexStars &stars,
                       const std::vector<Tangent> &slide, const Vector &field);

  /// Tangential relaxation towards evenly shaped triangles, keeping wires,
  /// Plateau borders and junctions on themselves: a film vertex moves by
  /// @p fraction of the way to the area-weighted centroid of its triangles
  /// within its tangent plane, a border vertex along the border towards
  /// the middle of its two border neighbours; junction and wire vertices
  /// stay. Returns the displacements.
  std::vector<Tangent> tangential_relaxation(const FilmState &state, const NormalSpaces &spaces, double fraction);

  /// Why vertex @p i of a moving film may have lost its thickness, for a
  /// blow-up's diagnosis: its lumped area against the mean, the worst
  /// shape quality of its triangles, and its normal speed (also as the
  /// part of its shortest edge it travels in a step of @p dt).
  std::string describe_moving_vertex(const FilmState &state, unsigned int i, double dt);

  /// Shape quality of triangle t: 4 sqrt(3) |T| / sum of squared edges, 1
  /// for an equilateral triangle, 0 for a degenerate one.
  double triangle_quality(const SurfaceMesh &mesh, unsigned int t);
  /// The same of the triangle with corners a, b, c (0 where all coincide).
  double shape_quality(const dealii::Point<3> &a, const dealii::Point<3> &b, const dealii::Point<3> &c);
} // namespace lamella
