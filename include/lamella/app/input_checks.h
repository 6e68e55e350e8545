#pragma once

#include <deal.II/base/parameter_handler.h>

#include <lamella/base/parameters.h>
#include <lamella/mesh/surface_mesh.h>

#include <functional>
#include <string>
#include <vector>

namespace lamella
{
  /// Evaluates every expression the scene's modules parsed
  /// (Parameters::expressions()) where the model samples such a field, at
  /// time @p t: a scalar one (thickness-like, P1) at the vertices, a
  /// three-component one (a tangent field, P0) at the triangle centroids.
  /// Throws InputError "FILE:LINE: Section/Entry = '...': not finite (inf)
  /// at vertex 12, (x, y, z), t = 0 s" for the first +-inf or NaN.
  void require_finite_expressions(const Parameters &prm, const SurfaceMesh &mesh, double t);

  /// Refuses, with one line naming the entry, a scene that would give a
  /// silently wrong result (issue 10, "no silent nonsense"):
  /// - stages that do the same physics twice ('film flow' already
  ///   propagates thickness waves and transports the thickness, so
  ///   'thickness waves' or 'transport' beside it would do so again), or a
  ///   stage listed twice;
  /// - an entry set (to other than its default) in the subsection of a
  ///   stage, flow scheme or mesh source the scene does not select, or in
  ///   a shared subsection only unlisted stages read (Advection,
  ///   Physics/Surface tension, Physics/Gravity, Linear solver; Linear
  ///   solver/Method, which the normal motion does not read): it would have
  ///   no effect;
  /// - an entry a listed stage reads only with some of its settings
  ///   (Normal motion/Solver with the semi-implicit integrator, Preconditioner
  ///   reuse also only with Solver = amg, Volume change time only with
  ///   Bubble volumes), set while they do not hold.
  /// @p declare declares every entry (Simulation::declare_parameters), for
  /// the defaults.
  void require_consistent_scene(Parameters &prm, const std::vector<std::string> &stages,
                                const std::function<void(dealii::ParameterHandler &)> &declare);
} // namespace lamella
