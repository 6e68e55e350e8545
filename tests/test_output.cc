// Every output field means what its name says (issue 10, "no silent
// nonsense"): the coupled scheme's thickness_rate is the step's
// (h+ - h)/dt, not the initial rate forever; the HDF5 file does not turn
// the P0 velocity into vertex data (it holds the vertex fields only).

#include <deal.II/base/mpi.h>

#include <lamella/app/simulation.h>

#include "test_support.h"

#include <hdf5.h>

#include <cmath>
#include <filesystem>

#include <unistd.h>

using namespace lamella;
using namespace lamella::testing;
namespace fs = std::filesystem;

namespace
{
  const std::string newton = std::string(LAMELLA_SOURCE_DIR) + "/prm/newton_pattern.prm";

  /// The coupled Newton scene on a coarse rectangle, draining from rest.
  std::vector<std::string> coarse_newton(std::vector<std::string> more)
  {
    more.insert(more.begin(), {"Mesh/Source=rectangle", "Mesh/Rectangle/Subdivisions=8,8",
                               "Simulation/Time step=0.01", "Simulation/End time=0.1",
                               "Film flow/Scheme=coupled"});
    return more;
  }

  void thickness_rate()
  {
    Simulation sim(newton, quiet(coarse_newton({})));
    const double dt = sim.time_step();
    Vector       before = sim.state().thickness;
    double       worst = 0, scale = 0;
    sim.observe_steps([&](const FilmState &s) {
      for (unsigned int i = 0; i < s.thickness.size(); ++i)
        {
          const double rate = (s.thickness[i] - before[i]) / dt;
          worst = std::max(worst, std::abs(s.thickness_rate[i] - rate));
          scale = std::max(scale, std::abs(rate));
        }
      before = s.thickness;
    });
    sim.run();
    check("coupled scheme: thickness_rate = (h+ - h)/dt every step (largest |rate| " +
            number(1e9 * scale) + " nm/s)",
          scale > 0 && worst <= 1e-12 * scale, worst / scale, "<= 1e-12 relative");
  }

  /// A dataset of an HDF5 file as doubles, with its number of rows.
  std::vector<double> dataset(hid_t file, const std::string &name, hsize_t &rows)
  {
    const hid_t set = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
    if (set < 0)
      return {};
    const hid_t space = H5Dget_space(set);
    hsize_t     dims[2] = {0, 1};
    const int   rank    = H5Sget_simple_extent_dims(space, dims, nullptr);
    rows                = dims[0];
    std::vector<double> values(dims[0] * (rank > 1 ? dims[1] : 1));
    H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
    H5Sclose(space);
    H5Dclose(set);
    return values;
  }

  void hdf5_velocity()
  {
    const fs::path dir = fs::temp_directory_path() / ("lamella-output-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    // A swirl on the film, so that neighbouring triangles differ.
    Simulation sim(newton, coarse_newton({"Output/Directory=" + dir.string(), "Output/Formats=hdf5",
                                          "Output/Progress=false", "Images/Interval=0",
                                          "Initial conditions/Velocity=0.02*z/0.1; 0; -0.02*x/0.1"}));
    sim.run();
    const hid_t file = H5Fopen((dir / "newton_pattern_00001.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    hsize_t     nodes = 0, rows = 0, velocity_rows = 0;
    dataset(file, "nodes", nodes);
    const auto thickness = dataset(file, "thickness_nm", rows);
    // H5Dopen2 reports a missing dataset through HDF5's error stack.
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    const auto velocity = dataset(file, "velocity_x", velocity_rows);
    H5Fclose(file);
    fs::remove_all(dir);
    check("HDF5: thickness at every vertex (vertices merged)",
          nodes == sim.state().mesh.n_vertices() && rows == nodes && !thickness.empty(), nodes,
          std::to_string(sim.state().mesh.n_vertices()));
    // The P0 velocity is no vertex field: merged vertices would give each
    // vertex one of its triangles' values. It is in the VTU only.
    check("HDF5: no per-vertex velocity_x (the P0 velocity is cell data, VTU only)", velocity.empty(),
          velocity_rows, "absent");
  }
} // namespace

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  return run_cases(argc, argv, {{"thickness_rate", thickness_rate}, {"hdf5_velocity", hdf5_velocity}});
}
