#pragma once

#include <deal.II/base/point.h>

#include <lamella/physics/film_state.h>

#include <array>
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

  /// Deformation response (paper 4.3) of moving the vertices to
  /// @p positions: each vertex keeps its liquid volume h_i A_i (lumped
  /// areas), so the film thins where it stretches; the P0 velocity keeps its
  /// coefficients in its triangle's edge basis; the operators are
  /// reassembled in place and state.geometry_version counts the change.
  /// @p remap: an extra tangential displacement of each vertex (mesh
  /// relaxation) over which h is remapped (first order, from the P0
  /// gradients), then restored to the exact liquid volume of each
  /// connected component (@p component: each vertex's, as
  /// vertex_components() gives; computed here when not passed).
  void move_surface(FilmState &state, const std::vector<dealii::Point<3>> &positions,
                    const std::vector<Tangent> *remap = nullptr,
                    const std::vector<unsigned int> *component = nullptr, unsigned int n_components = 0);

  /// Tangential relaxation towards evenly shaped triangles, keeping wires,
  /// Plateau borders and junctions on themselves: a film vertex moves by
  /// @p fraction of the way to the area-weighted centroid of its triangles
  /// within its tangent plane, a border vertex along the border towards
  /// the middle of its two border neighbours; junction and wire vertices
  /// stay. Returns the displacements.
  std::vector<Tangent> tangential_relaxation(const FilmState &state, const NormalSpaces &spaces, double fraction);

  /// Shape quality of triangle t: 4 sqrt(3) |T| / sum of squared edges, 1
  /// for an equilateral triangle, 0 for a degenerate one.
  double triangle_quality(const SurfaceMesh &mesh, unsigned int t);
} // namespace lamella
