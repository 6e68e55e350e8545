#pragma once

// Film states built directly on a mesh, for the verification programs that
// test a part (a slide, a remesh) without a scene around it.

#include <lamella/physics/film_state.h>

#include <functional>
#include <memory>

namespace lamella::testing
{
  /// A film at rest on @p mesh with thickness h(x) [m] at the vertices.
  inline FilmState film_at_rest(const SurfaceMesh &mesh, const std::function<double(const dealii::Point<3> &)> &h)
  {
    FilmState state;
    state.mesh = mesh;
    state.fem  = std::make_unique<SurfaceFEM>(state.mesh);
    state.thickness.reinit(mesh.n_vertices());
    state.thickness_rate.reinit(mesh.n_vertices());
    for (unsigned int i = 0; i < mesh.n_vertices(); ++i)
      state.thickness[i] = h(mesh.vertices[i]);
    state.velocity.assign(mesh.n_triangles(), Tangent());
    return state;
  }
} // namespace lamella::testing
