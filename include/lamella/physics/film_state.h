#pragma once

#include <lamella/fem/surface_fem.h>
#include <lamella/mesh/surface_mesh.h>

#include <algorithm>
#include <memory>
#include <vector>

namespace lamella
{
  /// Material constants of the soap solution (SI).
  struct FilmMaterial
  {
    double density         = 1000;  ///< rho [kg/m^3]
    double surface_tension = 0.025; ///< sigma [N/m], drives normal motion
    double flow_tension    = 0.025; ///< sigma_f [N/m], drives thickness waves
    dealii::Tensor<1, 3> gravity;   ///< g [m/s^2]
    /// c^2 = sigma_f / rho: the squared speed of thickness waves (eq. 24).
    double wave_speed_squared() const { return flow_tension / density; }
  };

  /// What the solves of the last step did, for diagnostics.csv: the most
  /// iterations and the largest final residual (relative to the initial
  /// one) over the step's solves, and the largest relative mass round-off
  /// correction a scheme applied.
  struct StepReport
  {
    unsigned int solver_iterations = 0;
    double       solver_residual   = 0;
    double       mass_fixup        = 0;
    /// Remeshing's edits (splits, collapses, flips) and T1 events (pops,
    /// zips) in this step, and since the run started (for diagnostics.csv,
    /// whose rows may be steps apart).
    unsigned int remesh_edits      = 0;
    unsigned int t1_events         = 0;
    unsigned int remesh_edits_total = 0;
    unsigned int t1_events_total    = 0;
    /// Remeshes made in this step (0 or 1), and of them made again with
    /// every edit checked (the fast one made the surface intersect).
    unsigned int remeshes           = 0;
    unsigned int remesh_retries     = 0;
    /// Vertices whose step the normal motion's clearance cut short.
    unsigned int clearance_limited  = 0;
    /// Vertices held where their move would squeeze a triangle (Normal
    /// motion/Hold slivers).
    unsigned int slivers_held       = 0;

    void add_solve(unsigned int iterations, double relative_residual)
    {
      solver_iterations = std::max(solver_iterations, iterations);
      solver_residual   = std::max(solver_residual, relative_residual);
    }
  };

  /// Everything a time step reads and writes. The mesh is the model's own;
  /// fem is built on it and must be rebuilt when it changes.
  struct FilmState
  {
    SurfaceMesh                 mesh;
    std::unique_ptr<SurfaceFEM> fem;
    FilmMaterial                material;

    Vector               thickness;      ///< h [m], P1
    Vector               thickness_rate; ///< dh/dt [m/s], P1 (wave equation, split scheme)
    std::vector<Tangent> velocity;       ///< tangential velocity u [m/s], P0, in each triangle's plane
    Vector               pressure;       ///< integrated pressure P [Pa m], P1 (split scheme)
    /// Lagrangian (normal) velocity of each vertex [m/s], in its normal
    /// space (normal motion); empty while the surface is static.
    std::vector<Tangent> normal_velocity;
    /// Target air volume of each region [m^3] (normal motion; empty: none).
    std::vector<double>  air_volume_target;
    /// Counts the moves of the vertices: a stage that keeps geometry
    /// (factorisations, tracer frames) refreshes it when this changes.
    unsigned int         geometry_version = 0;
    /// Counts changes of the mesh's connectivity (remeshing, T1): the time
    /// loop then rebuilds every stage from this state. vertex_origin gives,
    /// for each vertex after the last change, a vertex of the mesh before
    /// it in the same connected component (bookkeeping per component).
    unsigned int              topology_version = 0;
    std::vector<unsigned int> vertex_origin;
    /// The FEM of the mesh before the last change, kept alive until the
    /// time loop has let go of everything built on it (stages, writers).
    std::unique_ptr<SurfaceFEM> retired_fem;
    double       time = 0;
    unsigned int step = 0;
    StepReport   report; ///< of the last step; reset by the time loop
  };

  /// A copy of a FilmState's fields (and, if asked, its mesh) to go back
  /// to: a step undone, a remesh made again, stages rebuilt around them.
  struct FilmSnapshot
  {
    FilmSnapshot(const FilmState &state, bool with_mesh)
      : thickness(state.thickness), thickness_rate(state.thickness_rate), pressure(state.pressure)
      , velocity(state.velocity), normal_velocity(state.normal_velocity), air_volume_target(state.air_volume_target)
    {
      if (with_mesh)
        mesh = state.mesh;
    }

    /// The fields back; with @p mesh_too and a kept mesh also the mesh, its
    /// FEM built anew.
    void restore(FilmState &state, bool mesh_too = true) const
    {
      if (mesh_too && mesh.n_vertices() > 0)
        {
          state.mesh = mesh;
          state.fem  = std::make_unique<SurfaceFEM>(state.mesh);
        }
      state.thickness         = thickness;
      state.thickness_rate    = thickness_rate;
      state.pressure          = pressure;
      state.velocity          = velocity;
      state.normal_velocity   = normal_velocity;
      state.air_volume_target = air_volume_target;
    }

    Vector               thickness, thickness_rate, pressure;
    std::vector<Tangent> velocity, normal_velocity;
    std::vector<double>  air_volume_target;
    SurfaceMesh          mesh; ///< empty unless with_mesh
  };
} // namespace lamella
