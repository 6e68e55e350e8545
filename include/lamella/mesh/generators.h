#pragma once

#include <deal.II/base/tensor.h>

#include <lamella/mesh/surface_mesh.h>

#include <vector>

namespace lamella
{
  /// A flat rectangle origin + s*edge_u + t*edge_v, s,t in [0,1], in any
  /// orientation, split into n_u x n_v squares of two triangles each. Wire
  /// ids of its sides, in the order (t=0, s=1, t=1, s=0).
  SurfaceMesh rectangle(const dealii::Point<3> &origin,
                        const dealii::Tensor<1, 3> &edge_u,
                        const dealii::Tensor<1, 3> &edge_v,
                        unsigned int n_u, unsigned int n_v,
                        const std::array<dealii::types::boundary_id, 4> &side_ids);

  /// Films meeting at one straight Plateau border: film k is the rectangle
  /// spanned by the border (from @p base along @p border) and the in-plane
  /// direction cos(a_k) e1 + sin(a_k) e2 (a_k = @p angles[k], e1, e2 an
  /// orthonormal pair perpendicular to the border) of length @p width, split
  /// into n_out x n_along squares of two triangles; border vertices are
  /// shared. Every film is labelled (0, 0) (open films in air); wire ids:
  /// 1 the films' outer edges, 2 the edges at the border's start, 3 at its end.
  SurfaceMesh film_fan(const dealii::Point<3> &base, const dealii::Tensor<1, 3> &border,
                       const std::vector<double> &angles, double width, unsigned int n_out,
                       unsigned int n_along);

  /// Geodesic sphere: each icosahedron edge divided into @p frequency parts,
  /// vertices projected onto the sphere; 10 f^2 + 2 vertices. Refinement
  /// level L is frequency 2^L.
  SurfaceMesh icosphere(const dealii::Point<3> &center, double radius,
                        unsigned int frequency);
} // namespace lamella
