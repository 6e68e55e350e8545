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
  /// A named P1 field to write beside the state's own fields.
  struct ExtraField
  {
    std::string   name;
    const Vector *values;
  };

  /// Time series for ParaView: one VTU per output step plus a PVD index
  /// (rewritten each time, so an interrupted run still opens), and
  /// optionally HDF5 + XDMF. Thickness is written in nm, the P0 velocity as
  /// cell data, and the film's interference colour at normal incidence as
  /// an sRGB vector "colour" per vertex (ParaView: colour by it with "Map
  /// Scalars" off to see the true colours).
  class FieldWriter
  {
  public:
    FieldWriter(const std::string &directory, const std::string &base_name,
                bool vtu, bool hdf5);
    void write(const FilmState &state, const std::vector<ExtraField> &extra = {});

  private:
    void fill_colour(const FilmState &state);

    std::string                                     directory, base;
    std::unique_ptr<render::InterferenceColourTable> colour_table;
    std::unique_ptr<dealii::FESystem<2, 3>>          colour_fe;
    std::unique_ptr<dealii::DoFHandler<2, 3>>        colour_dofs;
    Vector                                          colour;
    bool                                            vtu, hdf5;
    std::vector<std::pair<double, std::string>>     vtu_records;
    std::vector<dealii::XDMFEntry>                  xdmf_entries;
    unsigned int                                    count = 0;
  };
} // namespace lamella
