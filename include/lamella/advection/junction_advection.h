#pragma once

#include <lamella/advection/surface_tracer.h>
#include <lamella/fem/surface_fem.h>

#include <utility>
#include <vector>

namespace lamella
{
  /// Semi-Lagrangian traces through the Plateau borders of a foam (paper
  /// eq. 29). The tracer walks a foam's sheets, where a border is an edge of
  /// every film on it. A back-trace that reaches a border continues into
  /// every other film there whose flow enters the border (flux u_T . n out
  /// of T through the edge > 0, u_T the film triangle's P0 velocity), each
  /// path weighted by that film's share of the entering flux; weights
  /// multiply along a path and the paths' results are summed. Forward
  /// traces (BFECC) branch alike into the films the flow leaves into. A
  /// path goes on with its remaining displacement unfolded about the border
  /// into the film's plane, and so does its parallel transport, so P0
  /// vectors arrive rotated into each film. Where no other film's flow
  /// enters, the border acts as a wire (the path stops there).
  ///
  /// The cap: a trace has at most max_paths paths and a path crosses at most
  /// max_junctions borders; a branching that would exceed either continues
  /// into the film with the largest share only, with the whole weight, so
  /// the weights of a trace always sum to one.
  class JunctionBranching
  {
  public:
    using Location  = SurfaceTracer::Location;
    using Transport = SurfaceTracer::Transport;

    /// One path of a trace: where it ended, its weight, and the transport
    /// (start frame -> end frame) its walk composed.
    struct Path
    {
      Location  end;
      double    weight;
      Transport transport;
    };

    /// What the walks of one trace did, for the statistics.
    struct Summary
    {
      unsigned int crossings = 0; ///< most edges crossed by one path
      bool         capped    = false;
      bool         wire      = false;
      bool         branched  = false; ///< split at a border into more than one path
    };

    static constexpr unsigned int default_max_paths     = 16;
    static constexpr unsigned int default_max_junctions = 8;

    /// @p tracer walks fem.sheet_mesh(); both must outlive this.
    JunctionBranching(const SurfaceFEM &fem, const SurfaceTracer &tracer,
                      unsigned int max_paths = default_max_paths,
                      unsigned int max_junctions = default_max_junctions);

    /// The P0 velocities whose fluxes weight the branches (kept by
    /// reference until the next call).
    void set_velocity(const std::vector<Tangent> &cell_velocity) { velocity = &cell_velocity; }

    /// Walks from @p start by (dx, dy) in the frame of start.triangle, the
    /// transport starting as @p transport, and appends the paths, whose
    /// weights sum to @p weight. @p backward: a back-trace.
    void walk(const Location &start, double dx, double dy, const Transport &transport, double weight,
              bool backward, std::vector<Path> &paths, Summary &summary) const;

    /// The sheet copies (one per film) of model vertex @p v, with the share
    /// of each in the flux entering (backward) or leaving the borders at v;
    /// copies whose film does not flow that way are left out. If no film
    /// does (flow along the border, or away from it), every copy with an
    /// equal weight. A vertex on no border has its one copy with weight 1.
    void vertex_branches(unsigned int v, bool backward, std::vector<std::pair<unsigned int, double>> &copies) const;

    unsigned int max_paths() const { return path_cap; }
    unsigned int max_junctions() const { return junction_cap; }

  private:
    /// Flux of @p velocity out of triangle t through its edge k, per unit length.
    double outflux(unsigned int t, unsigned int k) const;
    /// One path from @p location (on edge @p entered, or inside: -1);
    /// @p alive counts the trace's paths, finished and in progress.
    void   walk(Location location, int entered, double dx, double dy, Transport transport, double weight,
                bool backward, unsigned int depth, unsigned int &alive, std::vector<Path> &paths,
                Summary &summary) const;

    struct Side
    {
      unsigned int  triangle;
      unsigned char edge; ///< local vertex opposite the border edge
    };

    const SurfaceFEM          *fem;
    const SurfaceTracer       *tracer;
    unsigned int               path_cap, junction_cap;
    const std::vector<Tangent> *velocity = nullptr;
    /// Border edge of the half-edge (t, k) as 3t + k, or -1.
    std::vector<int>           border_of;
    /// The sides (triangle, edge) of border edge b: sides[side_begin[b] ..].
    std::vector<unsigned int>  side_begin;
    std::vector<Side>          sides;
    /// Sheet copies of model vertex v: copies[copy_begin[v] ..].
    std::vector<unsigned int>  copy_begin, copies;
  };
} // namespace lamella
