#include <lamella/base/errors.h>
#include <lamella/io/atomic_file.h>
#include <lamella/io/ply_export.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace lamella
{
  namespace
  {
    /// Little-endian whatever the host: the PLY header says so.
    void put_le(std::string &bytes, std::uint32_t bits)
    {
      for (unsigned int b = 0; b < 4; ++b)
        bytes += char((bits >> (8 * b)) & 0xff);
    }

    void put_float(std::string &bytes, float value)
    {
      std::uint32_t bits;
      std::memcpy(&bits, &value, 4);
      put_le(bytes, bits);
    }

    unsigned char byte_of(double unit) // [0, 1] -> 0..255
    {
      return static_cast<unsigned char>(std::lround(255 * std::min(1., std::max(0., unit))));
    }
  } // namespace

  PlyWriter::PlyWriter(const std::string &directory, const std::string &base_name, bool binary)
    : folder(directory + "/" + base_name + "_ply"), base(base_name), binary(binary)
  {}

  PlyWriter::~PlyWriter() = default;

  void PlyWriter::write(const FilmState &state)
  {
    if (!colours)
      {
        std::error_code ec;
        std::filesystem::create_directories(folder, ec);
        if (ec)
          throw OutputError(folder + ": cannot create it: " + ec.message());
        colours = std::make_unique<render::InterferenceColourTable>(3e-6, 3001, 1);
      }
    const SurfaceMesh &mesh = state.mesh;
    std::ostringstream name;
    name << base << "_" << std::setw(6) << std::setfill('0') << state.step << ".ply";
    AtomicFile file(folder + "/" + name.str());
    auto      &out = file.stream();
    out << "ply\nformat " << (binary ? "binary_little_endian" : "ascii") << " 1.0\n"
        << "comment lamella film at step " << state.step << ", t = " << std::setprecision(12)
        << state.time << " s; thickness in nm, colour: interference colour at normal incidence\n"
        << "element vertex " << mesh.n_vertices() << "\n"
        << "property float x\nproperty float y\nproperty float z\n"
        << "property float thickness_nm\n"
        << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
        << "element face " << mesh.n_triangles() << "\n"
        << "property list uchar int vertex_indices\nend_header\n";
    std::string bytes;
    out << std::setprecision(9);
    for (unsigned int v = 0; v < mesh.n_vertices(); ++v)
      {
        const double h   = state.thickness[v];
        const auto   rgb = (*colours)(h);
        const float  values[4] = {float(mesh.vertices[v][0]), float(mesh.vertices[v][1]),
                                  float(mesh.vertices[v][2]), float(1e9 * h)};
        const unsigned char colour[3] = {byte_of(rgb.r), byte_of(rgb.g), byte_of(rgb.b)};
        if (binary)
          {
            for (const float x : values)
              put_float(bytes, x);
            bytes.append(reinterpret_cast<const char *>(colour), 3);
          }
        else
          out << values[0] << ' ' << values[1] << ' ' << values[2] << ' ' << values[3] << ' '
              << int(colour[0]) << ' ' << int(colour[1]) << ' ' << int(colour[2]) << '\n';
      }
    for (const auto &t : mesh.triangles)
      if (binary)
        {
          bytes += char(3);
          for (const unsigned int v : t)
            put_le(bytes, v);
        }
      else
        out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
    out.write(bytes.data(), bytes.size());
    file.commit();

    std::ostringstream row;
    row << state.step << ',' << std::setprecision(12) << state.time << ',' << name.str();
    while (!index.empty() && index.back().first >= state.step)
      index.pop_back();
    index.emplace_back(state.step, row.str());
    write_index();
  }

  void PlyWriter::continue_index(unsigned int step)
  {
    std::ifstream in(folder + "/index.csv");
    std::string   line;
    std::getline(in, line); // the header
    index.clear();
    while (std::getline(in, line))
      {
        char               *end = nullptr;
        const unsigned long at  = std::strtoul(line.c_str(), &end, 10);
        if (end != line.c_str() && *end == ',' && at <= step)
          index.emplace_back(at, line);
      }
  }

  void PlyWriter::write_index() const
  {
    AtomicFile file(folder + "/index.csv");
    file.stream() << "step,time,file\n";
    for (const auto &row : index)
      file.stream() << row.second << '\n';
    file.commit();
  }
} // namespace lamella
