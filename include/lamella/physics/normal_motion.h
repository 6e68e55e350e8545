#pragma once

#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/lac/sparsity_pattern.h>

#include <lamella/fem/linear_solver.h>
#include <lamella/physics/air_volume.h>
#include <lamella/physics/stage.h>
#include <lamella/physics/surface_motion.h>
#include <lamella/remesh/intersections.h>

#include <memory>

namespace lamella
{
  /// The "normal motion" stage (paper eq. 18, Algorithm 1; MODEL.md 2):
  ///   m_i dv_i/dt = P_i (-2 sigma (K x)_i + sum_b p_b grad_i V_b + m_i g),
  /// m_i = rho h_i A_i, -2 sigma K x the surface tension of the film's two
  /// interfaces (the weak Laplace-Beltrami of the positions; at a junction
  /// the sum over its films), p_b the air pressure of bubble b, P_i the
  /// projection onto vertex i's normal space (NormalSpaces: along the
  /// normal for a film vertex, normal to the border on a Plateau border,
  /// free at a junction, fixed on a wire). A thin film accelerates faster
  /// than a thick one. Each step: the pressures that balance the forces
  /// against volume change as predictor, the velocity step (explicit
  /// symplectic Euler, or semi-implicit: surface tension implicit, one SPD
  /// solve), optional tangential relaxation (a slide of the mesh along the
  /// film, which re-samples the film instead of stretching it), then the
  /// air volume of every bubble restored by pressure offsets (AirVolumes),
  /// and the surface moved with its film (move_surface).
  class NormalMotion : public Stage
  {
  public:
    static void declare_parameters(dealii::ParameterHandler &prm);
    void        parse_parameters(Parameters &prm) override;
    void        initialize(FilmState &state, double dt) override;
    void        advance(FilmState &state, double dt) override;
    std::string diagnose(const FilmState &state, double dt) const override;
    std::map<std::string, double> part_timings() const override { return seconds; }
    /// The bubbles' volumes at the start: the targets are relative to them,
    /// so a resumed run must not take them from its moved mesh.
    std::vector<double> carried_state() const override { return initial_volume; }
    void restore_carried_state(const std::vector<double> &volumes) override
    {
      if (!volumes.empty())
        initial_volume = volumes;
    }

    /// 2 / sqrt(lambda_max(2 sigma D^-1 K)), D = diag(rho h_i A_i): the
    /// step above which the explicit integrator is unstable (membrane waves
    /// at speed sqrt(2 sigma / rho h)).
    static double explicit_stability_limit(const FilmState &state, unsigned int iterations = 100);

  private:
    /// m_i and the force on each vertex at the current positions.
    void forces(const FilmState &state, std::vector<double> &inverse_mass, std::vector<Tangent> &force);
    void step_explicit(FilmState &state, double dt, const std::vector<double> &inverse_mass,
                       const std::vector<Tangent> &force);
    void step_semi_implicit(FilmState &state, double dt, const std::vector<double> &inverse_mass,
                            const std::vector<Tangent> &force);
    std::vector<double> target_volumes(double time) const;
    /// Per vertex, the move that restores the air volumes after the step
    /// dt v + @p relax, weighted by @p weight (w_i; 0 holds a vertex).
    std::vector<Tangent> volume_correction(const FilmState &state, double dt, const std::vector<Tangent> &relax,
                                           const std::vector<double> &weight) const;
    /// volume_correction() after vertices were held (weight 0); where all
    /// of a bubble's vertices are held it is singular: stops, naming @p who
    /// and what to @p try.
    std::vector<Tangent> correction_with_held(const FilmState &state, double dt, const std::vector<Tangent> &relax,
                                              const std::vector<double> &weight, const std::string &who,
                                              const std::string &try_instead) const;
    /// Holds every vertex whose move (step and correction) would be more
    /// than a third of its clearance to another film: its step cut to that,
    /// its weight in the correction 0, and the correction made again.
    void hold_to_clearance(FilmState &state, double dt, std::vector<Tangent> &relax, std::vector<double> &weight,
                           std::vector<Tangent> &correction);

    /// Holds (no step, weight 0, correction made again) the vertices of
    /// every triangle that the move would squeeze below twice the Minimum
    /// quality (and worse than it is): a sliver the remesh could not mend
    /// stays as it is until the films about it have moved on.
    void hold_slivers(FilmState &state, double dt, std::vector<Tangent> &relax, std::vector<double> &weight,
                      std::vector<Tangent> &correction);

    std::map<std::string, double>  seconds;
    std::string                    integrator = "semi-implicit";
    double                         damping = 0, volume_change_time = 1, relaxation = 0, minimum_quality = 0.05;
    bool                           check_stability = true, weight = true, keep_clearance = true, keep_shape = false;
    std::map<int, double>          requested_volume;
    /// Parameters::describe() of the entries initialize() checks.
    std::map<std::string, std::string> origin;
    std::vector<double>            initial_volume;
    LinearSolverSettings           solver_settings;
    double                         limit = 0;
    unsigned int                   preconditioner_reuse = 20;
    bool                           preconditioner_built = false;

    std::unique_ptr<NormalSpaces>  spaces;
    std::unique_ptr<AirVolumes>    air;
    dealii::SparsityPattern        pattern;
    dealii::SparseMatrix<double>   system;
    SPDSolver                      solver;
    /// Per unknown: its vertex and the row in the scalar pattern.
    std::vector<unsigned int>      vertex_of;
    /// Each vertex's connected component, for the liquid kept by relaxation.
    std::vector<unsigned int>      component;
    unsigned int                   n_components = 0;
    /// The input mesh's triangles below Minimum quality, with their quality
    /// (only with relaxation, which may lift them; else refused).
    std::map<unsigned int, double> input_below;
    /// Each vertex's triangles, for the thickness re-sampled by relaxation.
    std::unique_ptr<VertexStars>   stars;
  };
} // namespace lamella
