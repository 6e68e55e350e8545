#include <deal.II/base/mpi.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/grid/reference_cell.h>
#include <deal.II/numerics/data_out.h>

#include <lamella/base/errors.h>
#include <lamella/io/atomic_file.h>
#include <lamella/io/output.h>

#include <hdf5.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace lamella
{
  namespace
  {
    /// HDF5 reports through MPI-IO, which prints its own lines and, on a
    /// full disk, leaves the file open: checked before, not after, where it
    /// can be (the data's size against the free space, with room for HDF5's
    /// own structures).
    void require_room_for(const dealii::DataOutBase::DataOutFilter &filter, const std::string &path)
    {
      double bytes = 3. * 8 * filter.n_nodes() + 3. * 4 * filter.n_cells();
      for (unsigned int k = 0; k < filter.n_data_sets(); ++k)
        bytes += 8. * filter.get_data_set_dim(k) * filter.n_nodes();
      const auto free = std::filesystem::space(std::filesystem::path(path).parent_path()).available;
      if (double(free) < 1.5 * bytes + 65536)
        throw OutputError(path + ": cannot write: No space left on device (" +
                          std::to_string(free / 1024) + " kB free for ~" +
                          std::to_string(std::uint64_t(bytes / 1024)) + " kB)");
    }

  } // namespace

  bool &hdf5_broken()
  {
    static bool broken = false;
    return broken;
  }

  FieldWriter::FieldWriter(const std::string &directory, const std::string &base_name,
                           bool vtu, bool hdf5)
    : directory(directory), base(base_name), vtu(vtu), hdf5(hdf5)
  {
    // HDF5 prints its error stack itself; the run reports one line.
    if (hdf5)
      H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }

  void FieldWriter::fill_colour(const FilmState &state)
  {
    // A 3-component P1 field on its own DoFHandler, so DataOut writes it as
    // one vector per vertex.
    if (!colour_dofs)
      {
        colour_table = std::make_unique<render::InterferenceColourTable>(3e-6, 3001, 1);
        colour_fe    = std::make_unique<dealii::FESystem<2, 3>>(dealii::FE_SimplexP<2, 3>(1), 3);
        colour_dofs  = std::make_unique<dealii::DoFHandler<2, 3>>(state.fem->triangulation());
        colour_dofs->distribute_dofs(*colour_fe);
        colour.reinit(colour_dofs->n_dofs());
      }
    for (const auto &cell : colour_dofs->active_cell_iterators())
      for (unsigned int k = 0; k < 3; ++k)
        {
          const auto rgb = (*colour_table)(state.thickness[state.fem->master_of(cell->vertex_index(k))]);
          colour[cell->vertex_dof_index(k, 0)] = rgb.r;
          colour[cell->vertex_dof_index(k, 1)] = rgb.g;
          colour[cell->vertex_dof_index(k, 2)] = rgb.b;
        }
  }

  void FieldWriter::write(const FilmState &state, const std::vector<ExtraField> &extra)
  {
    const SurfaceFEM &fem = *state.fem;
    // DataOut works on the sheets' dofs (a foam's junction copies included).
    Vector thickness_nm, rate_nm;
    fem.to_sheets(state.thickness, thickness_nm);
    fem.to_sheets(state.thickness_rate, rate_nm);
    thickness_nm *= 1e9;
    rate_nm *= 1e9;

    std::array<Vector, 4> velocity;
    const char           *velocity_names[] = {"velocity_x", "velocity_y", "velocity_z", "speed"};
    const bool            has_velocity     = state.velocity.size() == fem.n_cells();
    if (has_velocity)
      {
        for (unsigned int d = 0; d < 4; ++d)
          velocity[d].reinit(fem.n_cells());
        for (unsigned int t = 0; t < fem.n_cells(); ++t)
          {
            for (unsigned int d = 0; d < 3; ++d)
              velocity[d][t] = state.velocity[t][d];
            velocity[3][t] = state.velocity[t].norm();
          }
      }
    fill_colour(state);
    Vector     pressure;
    const bool has_pressure = state.pressure.size() == fem.n_dofs();
    if (has_pressure)
      fem.to_sheets(state.pressure, pressure);
    std::vector<Vector> scaled(extra.size());
    for (unsigned int k = 0; k < extra.size(); ++k)
      fem.to_sheets(*extra[k].values, scaled[k]);

    // The HDF5 file gets the vertex fields only: deal.II writes it with
    // merged vertices (its unmerged path mixes nodes up), which would make
    // the P0 velocity one triangle's value per vertex. The VTU keeps each
    // triangle's own vertices, so the velocity is exact there (cell data).
    const auto add_fields = [&](dealii::DataOut<2, 3> &out, bool with_velocity) {
      out.add_data_vector(fem.dof_handler(), thickness_nm, "thickness_nm");
      out.add_data_vector(fem.dof_handler(), rate_nm, "thickness_rate_nm_per_s");
      if (with_velocity && has_velocity)
        for (unsigned int d = 0; d < 4; ++d)
          out.add_data_vector(fem.dof_handler(), velocity[d], velocity_names[d]);
      out.add_data_vector(*colour_dofs, colour, std::vector<std::string>(3, "colour"),
                          std::vector<dealii::DataComponentInterpretation::DataComponentInterpretation>(
                            3, dealii::DataComponentInterpretation::component_is_part_of_vector));
      if (has_pressure)
        out.add_data_vector(fem.dof_handler(), pressure, "integrated_pressure");
      for (unsigned int k = 0; k < extra.size(); ++k)
        out.add_data_vector(fem.dof_handler(), scaled[k], extra[k].name);
      out.build_patches(fem.mapping());
    };
    dealii::DataOut<2, 3> out;
    if (vtu)
      add_fields(out, true);
    dealii::DataOutBase::VtkFlags flags;
    flags.compression_level = dealii::DataOutBase::VtkFlags::best_speed;
    out.set_flags(flags);

    std::ostringstream stem;
    stem << base << "_" << std::setw(5) << std::setfill('0') << written.count;
    if (vtu)
      {
        const std::string name = stem.str() + ".vtu";
        AtomicFile        file(directory + "/" + name);
        try
          {
            out.write_vtu(file.stream());
          }
        catch (const dealii::ExceptionBase &)
          {
            // DataOut checks its stream and throws ExcIO: a full disk.
            throw OutputError(directory + "/" + name + ": cannot write: " + system_reason());
          }
        file.commit();
        written.vtu_records.emplace_back(state.time, name);
      }
    if (hdf5)
      {
        dealii::DataOut<2, 3> vertex_fields;
        add_fields(vertex_fields, false);
        dealii::DataOutBase::DataOutFilter filter(
          dealii::DataOutBase::DataOutFilterFlags(true, true));
        vertex_fields.write_filtered_data(filter);
        const std::string h5   = stem.str() + ".h5";
        const std::string path = directory + "/" + h5;
        require_room_for(filter, path);
        try
          {
            vertex_fields.write_hdf5_parallel(filter, path + ".tmp", MPI_COMM_SELF);
          }
        catch (const dealii::ExceptionBase &)
          {
            hdf5_broken() = true;
            std::remove((path + ".tmp").c_str());
            throw OutputError(path + ": cannot write the HDF5 file (full disk or no permission?)");
          }
        rename_into_place(path + ".tmp", path);
        written.xdmf_entries.push_back(vertex_fields.create_xdmf_entry(filter, h5, state.time, MPI_COMM_SELF));
      }
    ++written.count;
    write_indices();
  }

  void FieldWriter::write_indices() const
  {
    if (vtu)
      {
        AtomicFile pvd(directory + "/" + base + ".pvd");
        try
          {
            dealii::DataOutBase::write_pvd_record(pvd.stream(), written.vtu_records);
          }
        catch (const dealii::ExceptionBase &)
          {
            throw OutputError(directory + "/" + base + ".pvd: cannot write: " + system_reason());
          }
        pvd.commit();
      }
    if (hdf5)
      {
        // The XDMF 2 temporal collection that DataOut::write_xdmf_file
        // makes, through AtomicFile so a failed write is seen.
        AtomicFile xdmf(directory + "/" + base + ".xdmf");
        xdmf.stream() << "<?xml version=\"1.0\" ?>\n"
                      << "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
                      << "<Xdmf Version=\"2.0\">\n  <Domain>\n"
                      << "    <Grid Name=\"CellTime\" GridType=\"Collection\" "
                         "CollectionType=\"Temporal\">\n";
        for (const auto &entry : written.xdmf_entries)
          xdmf.stream() << entry.get_xdmf_content(3, dealii::ReferenceCells::Triangle);
        xdmf.stream() << "    </Grid>\n  </Domain>\n</Xdmf>\n";
        xdmf.commit();
      }
  }

  void FieldWriter::continue_series(const FieldSeries &series)
  {
    written = series;
    write_indices();
  }
} // namespace lamella
