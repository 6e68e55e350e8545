#pragma once

#include <deal.II/base/function.h>

#include <lamella/physics/film_state.h>

#include <fstream>
#include <string>
#include <vector>

namespace lamella
{
  /// What a run reports about itself every few steps (diagnostics.csv).
  struct DiagnosticsRow
  {
    unsigned int step = 0;
    double       time = 0;
    double       mass = 0;        ///< rho int h dA over all films [kg]
    double       mass_drift = 0;  ///< max over components |m - m0| / m0
    double       min_thickness_nm = 0, max_thickness_nm = 0;
    double       wave_energy = 0; ///< 1/2 (h'^T M h' + c^2 h^T K h) [m^4/s^2]
    double       max_speed = 0;    ///< max |u| over triangles [m/s]
    double       l2_error_nm = -1; ///< RMS of h - h_exact over the surface; -1: none
    /// Of the step's linear solves (FilmState::StepReport): most CG
    /// iterations, largest final residual relative to the initial one, and
    /// the largest relative mass correction a scheme applied.
    unsigned int solver_iterations = 0;
    double       solver_residual   = 0;
    double       mass_fixup        = 0;
  };

  /// Film mass per connected component (the quantity the physics must
  /// conserve), thickness range, wave energy and the error against an
  /// analytic solution.
  class Diagnostics
  {
  public:
    explicit Diagnostics(const FilmState &initial);

    /// @p exact: analytic thickness [m] at the state's time, or nullptr.
    DiagnosticsRow measure(const FilmState &state, dealii::Function<3> *exact) const;

    unsigned int n_components() const { return initial_mass.size(); }

    void open_csv(const std::string &file_name);
    void append(const DiagnosticsRow &row);

  private:
    std::vector<unsigned int> vertex_component;
    std::vector<double>       initial_mass;
    std::ofstream             csv;
  };
} // namespace lamella
