#pragma once

#include <deal.II/base/function.h>

#include <lamella/physics/film_state.h>

#include <vector>

namespace lamella
{
  /// Body forces on the tangential flow (eq. 20's f/rho): u += dt (a - (a.n) n)
  /// per triangle, for a constant acceleration (gravity) plus an optional
  /// field a(x, t) evaluated at centroids.
  void add_body_forces(const SurfaceFEM &fem, const dealii::Tensor<1, 3> &gravity,
                       dealii::Function<3> *force, double time, double dt,
                       std::vector<Tangent> &velocity);

  /// The well-balanced pressure force (MODEL.md section 3, doc/flow.md):
  /// adds dt c^2 ((G h)_T / h_T - (G log h)_T) to u, evaluated at the old
  /// thickness h (h_T its triangle means). With the coupled scheme's
  /// implicit -dt c^2 (G h+)_T / h_T the force at rest is then -c^2 G log h.
  /// log h of the P1 interpolant of h0 exp(g.x / c^2) is linear on every
  /// flat triangle, so G log h = g_t / c^2 there exactly (any mesh, curved
  /// films, foams): the exponential is a discrete rest state. log needs
  /// h > 0: a triangle with a vertex at h <= 0 keeps the centred force.
  void add_pressure_balance(const SurfaceFEM &fem, const Vector &h, const std::vector<double> &h_T,
                            double c2_dt, std::vector<Tangent> &velocity);

  /// No flow through a wire: removes, in every triangle with a wire edge,
  /// the velocity component normal to that edge (in the triangle's plane);
  /// a triangle with two wire edges (a frame corner) is brought to rest.
  class WireCondition
  {
  public:
    explicit WireCondition(const SurfaceFEM &fem);
    void apply(std::vector<Tangent> &velocity) const;

  private:
    /// (triangle, in-plane unit normal of its wire edge)
    std::vector<std::pair<unsigned int, Tangent>> wire_normals;
    std::vector<unsigned int>                     corners;
  };

  /// Mean thickness of each triangle (h_T). No floor: the model is
  /// scale-free in h, and thinness is for bursting to decide.
  void triangle_thickness(const SurfaceFEM &fem, const Vector &h, std::vector<double> &h_T);

  /// Vertex -> connected film component, and the film mass of each.
  std::vector<unsigned int> vertex_components(const SurfaceMesh &mesh, unsigned int &n);
  std::vector<double> component_masses(const FilmState &state,
                                       const std::vector<unsigned int> &component,
                                       unsigned int n);

  /// Evaluates a 3-component expression at triangle centroids, projected
  /// into each triangle's plane (initial or prescribed velocity).
  void interpolate_tangent_field(const SurfaceFEM &fem, const dealii::Function<3> &f,
                                 std::vector<Tangent> &field);
} // namespace lamella
