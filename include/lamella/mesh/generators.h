#pragma once

#include <deal.II/base/tensor.h>

#include <lamella/mesh/surface_mesh.h>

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

  /// Geodesic sphere: each icosahedron edge divided into @p frequency parts,
  /// vertices projected onto the sphere; 10 f^2 + 2 vertices. Refinement
  /// level L is frequency 2^L.
  SurfaceMesh icosphere(const dealii::Point<3> &center, double radius,
                        unsigned int frequency);
} // namespace lamella
