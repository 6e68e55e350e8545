#include <lamella/base/errors.h>
#include <lamella/io/atomic_file.h>
#include <lamella/io/diagnostics.h>
#include <lamella/io/digest.h>
#include <lamella/mesh/junction_graph.h>
#include <lamella/mesh/region_labels.h>
#include <lamella/physics/film_forces.h>
#include <lamella/physics/thickness_waves.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <vector>

namespace lamella
{

  Diagnostics::Diagnostics(const FilmState &initial)
  {
    unsigned int n   = 0;
    vertex_component = vertex_components(initial.mesh, n);
    initial_mass     = component_masses(initial, vertex_component, n);
  }

  Diagnostics::Diagnostics(const FilmState &state, std::vector<double> initial_masses)
    : Diagnostics(state)
  {
    if (initial_masses.size() != initial_mass.size())
      throw InputError("the checkpoint has the masses of " + std::to_string(initial_masses.size()) +
                       " film components, its mesh has " + std::to_string(initial_mass.size()));
    initial_mass = std::move(initial_masses);
  }

  void Diagnostics::follow(const FilmState &state)
  {
    std::vector<unsigned int> component(state.mesh.n_vertices());
    for (unsigned int v = 0; v < component.size(); ++v)
      component[v] = vertex_component[state.vertex_origin[v]];
    vertex_component = std::move(component);
  }

  void Diagnostics::follow_fresh(const FilmState &state)
  {
    unsigned int n   = 0;
    vertex_component = vertex_components(state.mesh, n);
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
    row.remesh_edits      = state.report.remesh_edits_total;
    row.t1_events         = state.report.t1_events_total;
    row.clearance_limited = state.report.clearance_limited;
    row.slivers_held      = state.report.slivers_held;
    if (state.mesh.labelled())
      {
        if (counted_topology != state.topology_version)
          {
            plateau          = count_plateau(state.mesh);
            counted_topology = state.topology_version;
          }
        row.borders_not_three  = plateau.borders_other;
        row.junctions_not_four = plateau.junctions_other;
      }
    for (const auto &u : state.velocity)
      row.max_speed = std::max(row.max_speed, u.norm());
    for (const auto &v : state.normal_velocity)
      row.max_normal_speed = std::max(row.max_normal_speed, v.norm());
    if (!state.air_volume_target.empty())
      {
        const auto volume = region_volumes(state.mesh);
        for (unsigned int r = 1; r < volume.size() && r < state.air_volume_target.size(); ++r)
          if (state.air_volume_target[r] > 0)
            row.volume_drift = std::max(row.volume_drift, std::abs(volume[r] - state.air_volume_target[r]) /
                                                            state.air_volume_target[r]);
      }
    if (exact)
      {
        exact->set_time(state.time);
        row.l2_error_nm = 1e9 * state.fem->l2_error(state.thickness, *exact) /
                          std::sqrt(state.fem->total_area());
      }
    return row;
  }

  namespace
  {
    const char *csv_header = "step,time,mass_kg,relative_mass_drift,min_thickness_nm,"
                             "max_thickness_nm,wave_energy,max_speed,l2_error_nm,"
                             "solver_iterations,solver_residual,mass_fixup,air_volume_drift,"
                             "max_normal_speed,remesh_edits_total,t1_events_total,borders_not_three,junctions_not_four,"
                             "clearance_limited,slivers_held\n";
  }

  void Diagnostics::open_csv(const std::string &file_name)
  {
    csv_name = file_name;
    errno    = 0;
    csv.open(file_name, std::ios::binary | std::ios::trunc);
    csv << csv_header << std::flush;
    if (!csv)
      throw OutputError(file_name + ": cannot write: " + system_reason());
    bytes_written = std::strlen(csv_header);
    digest        = fnv1a(csv_header, bytes_written);
  }

  bool Diagnostics::prefix_digest(const std::string &file_name, std::uint64_t bytes,
                                  std::uint64_t &digest)
  {
    std::ifstream in(file_name, std::ios::binary);
    if (!in)
      return false;
    digest = fnv1a(nullptr, 0);
    std::vector<char> block(1 << 16);
    while (bytes > 0)
      {
        const std::uint64_t n = std::min<std::uint64_t>(bytes, block.size());
        if (!in.read(block.data(), n))
          return false;
        digest = fnv1a(block.data(), n, digest);
        bytes -= n;
      }
    return true;
  }

  bool Diagnostics::continue_csv(const std::string &file_name, std::uint64_t bytes)
  {
    namespace fs = std::filesystem;
    std::error_code ec;
    const auto      size = fs::file_size(file_name, ec);
    if (ec || size < bytes || !prefix_digest(file_name, bytes, digest))
      {
        open_csv(file_name);
        return false;
      }
    fs::resize_file(file_name, bytes, ec);
    if (ec)
      throw OutputError(file_name + ": cannot cut it back to the checkpoint: " + ec.message());
    csv_name = file_name;
    errno    = 0;
    csv.open(file_name, std::ios::binary | std::ios::app);
    if (!csv)
      throw OutputError(file_name + ": cannot write: " + system_reason());
    bytes_written = bytes;
    return true;
  }

  void Diagnostics::append(const DiagnosticsRow &r)
  {
    if (!csv.is_open())
      return;
    std::ostringstream row;
    row << r.step << ',' << std::setprecision(12) << r.time << ',' << r.mass << ','
        << r.mass_drift << ',' << r.min_thickness_nm << ',' << r.max_thickness_nm << ','
        << r.wave_energy << ',' << r.max_speed << ',';
    if (r.l2_error_nm >= 0)
      row << r.l2_error_nm;
    row << ',' << r.solver_iterations << ',' << r.solver_residual << ',' << r.mass_fixup << ','
        << r.volume_drift << ',' << r.max_normal_speed << ',' << r.remesh_edits << ',' << r.t1_events << ','
        << r.borders_not_three << ',' << r.junctions_not_four << ',' << r.clearance_limited << ',' << r.slivers_held << '\n';
    // Flushed: a killed run keeps every row it made.
    const std::string line = row.str();
    errno                  = 0;
    csv << line << std::flush;
    if (!csv)
      throw OutputError(csv_name + ": cannot write: " + system_reason());
    bytes_written += line.size();
    digest = fnv1a(line.data(), line.size(), digest);
  }
} // namespace lamella
