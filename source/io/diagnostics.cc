#include <lamella/io/diagnostics.h>
#include <lamella/physics/film_forces.h>
#include <lamella/physics/thickness_waves.h>

#include <algorithm>
#include <cmath>
#include <iomanip>

namespace lamella
{

  Diagnostics::Diagnostics(const FilmState &initial)
  {
    unsigned int n   = 0;
    vertex_component = vertex_components(initial.mesh, n);
    initial_mass     = component_masses(initial, vertex_component, n);
  }

  DiagnosticsRow Diagnostics::measure(const FilmState &state, dealii::Function<3> *exact) const
  {
    DiagnosticsRow row;
    row.step = state.step;
    row.time = state.time;
    const auto mass = component_masses(state, vertex_component, initial_mass.size());
    for (unsigned int c = 0; c < mass.size(); ++c)
      {
        row.mass += mass[c];
        row.mass_drift = std::max(row.mass_drift,
                                  std::abs(mass[c] - initial_mass[c]) / std::abs(initial_mass[c]));
      }
    const auto range = std::minmax_element(state.thickness.begin(), state.thickness.end());
    row.min_thickness_nm = 1e9 * *range.first;
    row.max_thickness_nm = 1e9 * *range.second;
    row.wave_energy = wave_energy(*state.fem, state.material.wave_speed_squared(),
                                  state.thickness, state.thickness_rate);
    row.solver_iterations = state.report.solver_iterations;
    row.solver_residual   = state.report.solver_residual;
    row.mass_fixup        = state.report.mass_fixup;
    for (const auto &u : state.velocity)
      row.max_speed = std::max(row.max_speed, u.norm());
    if (exact)
      {
        exact->set_time(state.time);
        row.l2_error_nm = 1e9 * state.fem->l2_error(state.thickness, *exact) /
                          std::sqrt(state.fem->total_area());
      }
    return row;
  }

  void Diagnostics::open_csv(const std::string &file_name)
  {
    csv.open(file_name);
    csv << "step,time,mass_kg,relative_mass_drift,min_thickness_nm,max_thickness_nm,"
           "wave_energy,max_speed,l2_error_nm,solver_iterations,solver_residual,"
           "mass_fixup\n";
  }

  void Diagnostics::append(const DiagnosticsRow &r)
  {
    if (!csv.is_open())
      return;
    csv << r.step << ',' << std::setprecision(12) << r.time << ',' << r.mass << ','
        << r.mass_drift << ',' << r.min_thickness_nm << ',' << r.max_thickness_nm << ','
        << r.wave_energy << ',' << r.max_speed << ',';
    if (r.l2_error_nm >= 0)
      csv << r.l2_error_nm;
    // Flushed: a killed run keeps every row it made.
    csv << ',' << r.solver_iterations << ',' << r.solver_residual << ',' << r.mass_fixup
        << std::endl;
  }
} // namespace lamella
