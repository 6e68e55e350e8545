#pragma once

#include <deal.II/base/data_out_base.h>

#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>

#include <lamella/physics/film_state.h>
#include <lamella/render/interference_colour.h>

#include <memory>

#include <string>
#include <utility>
#include <vector>

namespace lamella
{
  /// True once an HDF5 write failed (a full disk): HDF5 then keeps a file
  /// it cannot close, and MPI_Finalize crashes closing it, so the program
  /// must end without finalising MPI (main does, after its one line).
  bool &hdf5_broken();

  /// A named P1 field to write beside the state's own fields.
  struct ExtraField
  {
    std::string   name;
    const Vector *values;
  };

  /// How far a FieldWriter's time series got: the number of outputs and the
  /// records of its PVD and XDMF indices (kept in checkpoints, so a resumed
  /// run continues the same series).
  struct FieldSeries
  {
    unsigned int                                count = 0;
    std::vector<std::pair<double, std::string>> vtu_records;
    std::vector<dealii::XDMFEntry>              xdmf_entries;
  };

  /// Time series for ParaView: one VTU per output step plus a PVD index
  /// (rewritten each time, so an interrupted run still opens), and
  /// optionally HDF5 + XDMF. Thickness is written in nm, the P0 velocity as
  /// cell data, and the film's interference colour at normal incidence as
  /// an sRGB vector "colour" per vertex (ParaView: colour by it with "Map
  /// Scalars" off to see the true colours). Every file is written to a
  /// temporary name and renamed into place (AtomicFile): a run stopped at
  /// any moment leaves whole files and indices that list only whole files.
  class FieldWriter
  {
  public:
    FieldWriter(const std::string &directory, const std::string &base_name,
                bool vtu, bool hdf5);
    void write(const FilmState &state, const std::vector<ExtraField> &extra = {});

    const FieldSeries &series() const { return written; }
    /// Continues @p series (from a checkpoint): rewrites the PVD and XDMF
    /// indices to list just its records, then numbers on from its count.
    void continue_series(const FieldSeries &series);

    /// The mesh changed (remeshing): what was built on the old one goes
    /// (call while the old triangulation still exists).
    void mesh_changed() { colour_dofs.reset(); }

  private:
    void write_indices() const;

    void fill_colour(const FilmState &state);

    std::string                                     directory, base;
    std::unique_ptr<render::InterferenceColourTable> colour_table;
    std::unique_ptr<dealii::FESystem<2, 3>>          colour_fe;
    std::unique_ptr<dealii::DoFHandler<2, 3>>        colour_dofs;
    Vector                                          colour;
    bool                                            vtu, hdf5;
    FieldSeries                                     written;
  };
} // namespace lamella
