#include <deal.II/base/mpi.h>
#include <deal.II/numerics/data_out.h>

#include <lamella/io/output.h>

#include <fstream>
#include <iomanip>
#include <sstream>

namespace lamella
{
  FieldWriter::FieldWriter(const std::string &directory, const std::string &base_name,
                           bool vtu, bool hdf5)
    : directory(directory), base(base_name), vtu(vtu), hdf5(hdf5)
  {}

  void FieldWriter::write(const FilmState &state, const std::vector<ExtraField> &extra)
  {
    const SurfaceFEM &fem = *state.fem;
    Vector thickness_nm(state.thickness), rate_nm(state.thickness_rate);
    thickness_nm *= 1e9;
    rate_nm *= 1e9;

    dealii::DataOut<2, 3> out;
    out.attach_dof_handler(fem.dof_handler());
    out.add_data_vector(thickness_nm, "thickness_nm");
    out.add_data_vector(rate_nm, "thickness_rate_nm_per_s");
    std::vector<Vector> scaled(extra.size());
    for (unsigned int k = 0; k < extra.size(); ++k)
      {
        scaled[k] = *extra[k].values;
        out.add_data_vector(scaled[k], extra[k].name);
      }
    out.build_patches(fem.mapping());
    dealii::DataOutBase::VtkFlags flags;
    flags.compression_level = dealii::DataOutBase::VtkFlags::best_speed;
    out.set_flags(flags);

    std::ostringstream stem;
    stem << base << "_" << std::setw(5) << std::setfill('0') << count++;
    if (vtu)
      {
        const std::string name = stem.str() + ".vtu";
        std::ofstream     file(directory + "/" + name);
        out.write_vtu(file);
        vtu_records.emplace_back(state.time, name);
        std::ofstream pvd(directory + "/" + base + ".pvd");
        dealii::DataOutBase::write_pvd_record(pvd, vtu_records);
      }
    if (hdf5)
      {
        dealii::DataOutBase::DataOutFilter filter(
          dealii::DataOutBase::DataOutFilterFlags(true, true));
        out.write_filtered_data(filter);
        const std::string h5 = stem.str() + ".h5";
        out.write_hdf5_parallel(filter, directory + "/" + h5, MPI_COMM_SELF);
        xdmf_entries.push_back(out.create_xdmf_entry(filter, h5, state.time, MPI_COMM_SELF));
        out.write_xdmf_file(xdmf_entries, directory + "/" + base + ".xdmf", MPI_COMM_SELF);
      }
  }
} // namespace lamella
