#pragma once

#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>

#include <lamella/advection/junction_advection.h>
#include <lamella/advection/surface_tracer.h>
#include <lamella/fem/surface_fem.h>
#include <lamella/mesh/surface_mesh.h>

#include <array>
#include <memory>
#include <vector>

namespace lamella
{
  enum class AdvectionScheme
  {
    semi_lagrangian,
    bfecc
  };

  /// Semi-Lagrangian advection on a static surface (paper section 4.2):
  /// fields are sampled at departure points traced backwards along a
  /// continuous velocity reconstructed from the P0 one, P1 scalars by
  /// barycentric interpolation, P0 tangent vectors by interpolating vertex
  /// vectors and transporting them back along the path. Optionally BFECC
  /// (Kim et al. 2005) with a limiter. See doc/advection.md.
  class SemiLagrangianAdvection
  {
  public:
    using Location = SurfaceTracer::Location;

    /// Of the last prepare(), over all its traces (backward and forward).
    struct Statistics
    {
      unsigned int  traces         = 0;
      /// Most edges crossed by one final (full-step) trace, and the mean.
      unsigned int  max_crossings  = 0;
      double        mean_crossings = 0;
      /// Traces that stopped at the crossing cap or on a wire.
      unsigned int  capped         = 0;
      unsigned int  stopped_at_wire = 0;
      /// Foams: traces that split at a Plateau border into several paths.
      unsigned int  branched        = 0;
    };

    /// Builds the tracer on fem.sheet_mesh() (adjacency, frames) once, and on
    /// a foam the junction branching (JunctionBranching, paper eq. 29) unless
    /// @p branch_at_junctions is false (then borders stop traces as wires).
    /// The mesh must outlive this object and keep its vertices (static
    /// surfaces).
    explicit SemiLagrangianAdvection(const SurfaceFEM &fem, unsigned int max_crossings = 4096,
                                     bool branch_at_junctions = true);

    /// After the surface moved (same connectivity): the tracer's frames,
    /// unfoldings and reconstruction weights anew.
    void update_geometry() { surface.update_geometry(); }

    /// Traces the departure points of the P1 dofs (vertices) and of the P0
    /// dofs (centroids) over dt for the P0 @p velocity (one tangent vector
    /// per triangle, m/s), with the midpoint rule on the continuous
    /// reconstruction; with BFECC also the forward traces. Call once per
    /// step, then advect any number of fields. Both cores.
    void prepare(const std::vector<Tangent> &velocity, double dt, AdvectionScheme scheme,
                 bool limiter = true);

    /// P1 scalar at the vertices. @p out may be @p in.
    void advect(const Vector &in, Vector &out) const;
    /// P0 tangent vectors per triangle; the result lies in each destination
    /// triangle's plane. @p out may be @p in.
    void advect(const std::vector<Tangent> &in, std::vector<Tangent> &out) const;

    /// The P0 -> vertex reconstruction used for velocities and P0 vectors:
    /// convex weighted averages (3D) of the triangles around each vertex,
    /// area weights corrected to be exact for linear fields where that
    /// keeps them >= 0 (SurfaceTracer::incident_weights()).
    void vertex_vectors(const std::vector<Tangent> &cell_vectors,
                        std::vector<Tangent> &at_vertices) const;

    /// Where the traces of one direction ended: one location (and, for P0
    /// traces, the transport as SurfaceTracer::walk() gives it: destination
    /// triangle's frame -> frame at the end point; vectors come back with
    /// the transpose) per dof. On a foam a trace that branched at a border
    /// has its weighted paths instead (and its single location is where
    /// its first path ended).
    struct Traces
    {
      std::vector<Location>                 end;
      std::vector<SurfaceTracer::Transport> transport;
      std::vector<unsigned int>             path_begin; ///< foams: paths of trace i
      std::vector<JunctionBranching::Path>  paths;

      bool branched(unsigned int i) const { return !path_begin.empty() && path_begin[i + 1] > path_begin[i]; }
    };

    /// Departure (backward) and, with BFECC, arrival (forward) traces of
    /// the last prepare(), of the P1 dofs (vertices) and P0 dofs (centroids).
    const Traces &vertex_back_traces() const { return vertex_back; }
    const Traces &cell_back_traces() const { return cell_back; }
    const std::vector<Location> &vertex_departures() const { return vertex_back.end; }
    const std::vector<Location> &cell_departures() const { return cell_back.end; }
    const std::vector<Location> &vertex_arrivals() const { return vertex_forward.end; }
    const std::vector<Location> &cell_arrivals() const { return cell_forward.end; }
    const Statistics            &statistics() const { return stats; }
    const SurfaceTracer         &tracer() const { return surface; }
    /// Null on a manifold mesh.
    const JunctionBranching     *junction_branching() const { return junction.get(); }

  private:
    /// The midpoint rule from model vertex v or from the centroid of
    /// triangle t over tau (negative: backwards), on the vertex velocities
    /// U (per sheet vertex). The plain form ends in one place; the foam form
    /// appends weighted paths (the half step that finds the midpoint stops
    /// at borders, the full step branches).
    SurfaceTracer::Walk trace_vertex(unsigned int v, double tau, const std::vector<Tangent> &U,
                                     Location &end) const;
    SurfaceTracer::Walk trace_cell(unsigned int t, double tau, const std::vector<Tangent> &U,
                                   Location &end, SurfaceTracer::Transport &transport) const;
    void trace_vertex(unsigned int v, double tau, const std::vector<Tangent> &U,
                      std::vector<JunctionBranching::Path> &paths, JunctionBranching::Summary &summary) const;
    void trace_cell(unsigned int t, double tau, const std::vector<Tangent> &U,
                    std::vector<JunctionBranching::Path> &paths, JunctionBranching::Summary &summary) const;
    void trace_all(double tau, const std::vector<Tangent> &U, Traces &vertex, Traces &cell);

    /// One semi-Lagrangian pass with the given traces; with @p range_of
    /// also the range [lo, hi] of that field at the vertices the pass drew
    /// on (for the limiter).
    void interpolate(const Traces &traces, const Vector &in, Vector &out, const Vector *range_of = nullptr,
                     Vector *lo = nullptr, Vector *hi = nullptr) const;
    void interpolate(const Traces &traces, const std::vector<Tangent> &vertex_in,
                     std::vector<Tangent> &out) const;
    /// Model vertex of tracer (sheet) vertex v.
    unsigned int model(unsigned int v) const { return junction ? fem->master_of(v) : v; }

    const SurfaceFEM                  *fem;
    SurfaceTracer                      surface;
    std::unique_ptr<JunctionBranching> junction;
    unsigned int                       n_vertex_dofs;
    AdvectionScheme                    scheme   = AdvectionScheme::semi_lagrangian;
    bool                               limit    = true;
    bool                               prepared = false;
    std::vector<Tangent>               vertex_velocity;
    Traces                             vertex_back, vertex_forward, cell_back, cell_forward;
    Statistics                         stats;
  };
} // namespace lamella
