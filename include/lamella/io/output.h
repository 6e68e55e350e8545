#pragma once

#include <deal.II/base/data_out_base.h>

#include <lamella/physics/film_state.h>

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
  /// optionally HDF5 + XDMF. Thickness is written in nm.
  class FieldWriter
  {
  public:
    FieldWriter(const std::string &directory, const std::string &base_name,
                bool vtu, bool hdf5);
    void write(const FilmState &state, const std::vector<ExtraField> &extra = {});

  private:
    std::string                                     directory, base;
    bool                                            vtu, hdf5;
    std::vector<std::pair<double, std::string>>     vtu_records;
    std::vector<dealii::XDMFEntry>                  xdmf_entries;
    unsigned int                                    count = 0;
  };
} // namespace lamella
