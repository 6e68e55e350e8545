#pragma once

#include <lamella/physics/film_state.h>
#include <lamella/render/interference_colour.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace lamella
{
  /// Meshes for other renderers (Blender, Mitsuba, MeshLab): one PLY per
  /// output step, DIR/NAME_ply/NAME_STEP.ply, with per vertex x, y, z [m]
  /// and thickness_nm (float) and the film's interference colour at
  /// normal incidence as red, green, blue (uchar, sRGB), and the triangles
  /// as vertex_indices lists; plus DIR/NAME_ply/index.csv, "step,time,file"
  /// per PLY in order (rewritten after each, so an interrupted run's index
  /// lists whole files only). ASCII or binary little-endian. Every file is
  /// written to a temporary name and renamed (AtomicFile).
  class PlyWriter
  {
  public:
    PlyWriter(const std::string &directory, const std::string &base_name, bool binary);
    ~PlyWriter();

    void write(const FilmState &state);

    /// A resumed run at @p step: the index keeps its rows up to that step
    /// (the files a killed run wrote after its checkpoint are rewritten).
    void continue_index(unsigned int step);

  private:
    void write_index() const;

    std::string                                      folder, base;
    bool                                             binary;
    std::unique_ptr<render::InterferenceColourTable> colours;
    std::vector<std::pair<unsigned int, std::string>> index; ///< step, "step,time,file"
  };
} // namespace lamella
