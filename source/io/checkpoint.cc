#include <lamella/base/errors.h>
#include <lamella/io/atomic_file.h>
#include <lamella/io/checkpoint.h>
#include <lamella/io/digest.h>

#include <boost/archive/text_iarchive.hpp>
#include <boost/archive/text_oarchive.hpp>
#include <boost/serialization/vector.hpp>

#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

// The file (doc/reliability.md): an 8-byte magic, a byte-order mark, the
// format version, the payload length, the payload, and the payload's 64-bit
// FNV-1a. The payload is a list of sections, each a 4-letter tag, its length
// and its bytes, so a section can grow a new kind of data (junctions, a
// random generator's state) without touching the others.

namespace lamella
{
  namespace
  {
    constexpr char          magic[8]   = {'L', 'M', 'L', 'A', 'C', 'K', 'P', 'T'};
    constexpr std::uint32_t byte_order = 0x01020304;

    /// Plain values in this machine's byte order (the byte-order mark
    /// refuses a file from another).
    class ByteWriter
    {
    public:
      template <class T>
      void put(const T &value)
      {
        static_assert(std::is_trivially_copyable_v<T>);
        bytes.append(reinterpret_cast<const char *>(&value), sizeof(T));
      }
      void put(const std::string &s)
      {
        put<std::uint64_t>(s.size());
        bytes += s;
      }
      template <class T>
      void put_array(const T *data, std::size_t n)
      {
        static_assert(std::is_trivially_copyable_v<T>);
        put<std::uint64_t>(n);
        bytes.append(reinterpret_cast<const char *>(data), n * sizeof(T));
      }
      /// A section: tag, length, then what @p body writes.
      void section(const char (&tag)[5], const std::function<void(ByteWriter &)> &body)
      {
        ByteWriter inner;
        body(inner);
        bytes.append(tag, 4);
        put<std::uint64_t>(inner.bytes.size());
        bytes += inner.bytes;
      }
      std::string bytes;
    };

    /// Thrown for a read past the end of a section; becomes "truncated".
    struct Truncated
    {};

    class ByteReader
    {
    public:
      ByteReader(const char *begin, std::size_t n) : at(begin), end(begin + n) {}
      template <class T>
      T get()
      {
        T value;
        std::memcpy(&value, take(sizeof(T)), sizeof(T));
        return value;
      }
      std::string get_string()
      {
        const auto n = get<std::uint64_t>();
        return std::string(take(n), n);
      }
      /// n elements of T; the count is checked against what is left before
      /// anything is allocated, so a corrupt count cannot ask for terabytes.
      template <class T>
      std::vector<T> get_array()
      {
        const auto n = get<std::uint64_t>();
        if (n > left() / sizeof(T))
          throw Truncated();
        std::vector<T> values(n);
        if (n)
          std::memcpy(values.data(), take(n * sizeof(T)), n * sizeof(T));
        return values;
      }
      std::size_t left() const { return end - at; }
      const char *take(std::size_t n)
      {
        if (n > left())
          throw Truncated();
        const char *p = at;
        at += n;
        return p;
      }

    private:
      const char *at, *end;
    };

    void put_vector(ByteWriter &w, const Vector &v)
    {
      w.put_array(v.begin(), v.size());
    }

    Vector get_vector(ByteReader &r)
    {
      const auto values = r.get_array<double>();
      Vector     v(values.size());
      std::copy(values.begin(), values.end(), v.begin());
      return v;
    }

    void put_row(ByteWriter &w, const DiagnosticsRow &row)
    {
      w.put(row.step);
      for (const double x : {row.time, row.mass, row.mass_drift, row.min_thickness_nm,
                             row.max_thickness_nm, row.wave_energy, row.max_speed,
                             row.l2_error_nm})
        w.put(x);
      w.put(row.solver_iterations);
      w.put(row.solver_residual);
      w.put(row.mass_fixup);
    }

    DiagnosticsRow get_row(ByteReader &r)
    {
      DiagnosticsRow row;
      row.step = r.get<unsigned int>();
      for (double *x : {&row.time, &row.mass, &row.mass_drift, &row.min_thickness_nm,
                        &row.max_thickness_nm, &row.wave_energy, &row.max_speed,
                        &row.l2_error_nm})
        *x = r.get<double>();
      row.solver_iterations = r.get<unsigned int>();
      row.solver_residual   = r.get<double>();
      row.mass_fixup        = r.get<double>();
      return row;
    }

    void put_mesh(ByteWriter &w, const SurfaceMesh &mesh)
    {
      w.put_array(mesh.vertices.data(), mesh.vertices.size());
      w.put_array(mesh.triangles.data(), mesh.triangles.size());
      w.put_array(mesh.regions.data(), mesh.regions.size());
      w.put_array(mesh.wire_edges.data(), mesh.wire_edges.size());
      w.put(mesh.default_wire_id);
    }

    SurfaceMesh get_mesh(ByteReader &r)
    {
      SurfaceMesh mesh;
      mesh.vertices        = r.get_array<dealii::Point<3>>();
      mesh.triangles       = r.get_array<std::array<unsigned int, 3>>();
      mesh.regions         = r.get_array<std::array<int, 2>>();
      mesh.wire_edges      = r.get_array<SurfaceMesh::WireEdge>();
      mesh.default_wire_id = r.get<dealii::types::boundary_id>();
      return mesh;
    }

    void put_film(ByteWriter &w, const FilmState &film)
    {
      w.put(film.time);
      w.put(film.step);
      w.put(film.report.solver_iterations);
      w.put(film.report.solver_residual);
      w.put(film.report.mass_fixup);
      put_vector(w, film.thickness);
      put_vector(w, film.thickness_rate);
      w.put_array(film.velocity.data(), film.velocity.size());
      put_vector(w, film.pressure);
    }

    void get_film(ByteReader &r, FilmState &film)
    {
      film.time                     = r.get<double>();
      film.step                     = r.get<unsigned int>();
      film.report.solver_iterations = r.get<unsigned int>();
      film.report.solver_residual   = r.get<double>();
      film.report.mass_fixup        = r.get<double>();
      film.thickness                = get_vector(r);
      film.thickness_rate           = get_vector(r);
      film.velocity                 = r.get_array<Tangent>();
      film.pressure                 = get_vector(r);
    }

    /// What moving surfaces carry from step to step beyond the mesh (its
    /// vertices are in MESH): the Lagrangian velocity, the air volume
    /// targets, the move count, and the motion columns of the summary rows
    /// (the DIAG layout predates them).
    void put_motion(ByteWriter &w, const FilmState &film)
    {
      w.put_array(film.normal_velocity.data(), film.normal_velocity.size());
      w.put_array(film.air_volume_target.data(), film.air_volume_target.size());
      w.put(film.geometry_version);
    }

    void get_motion(ByteReader &r, FilmState &film)
    {
      film.normal_velocity   = r.get_array<Tangent>();
      film.air_volume_target = r.get_array<double>();
      film.geometry_version  = r.get<unsigned int>();
    }

    std::string serialized(const std::vector<dealii::XDMFEntry> &entries)
    {
      std::ostringstream              text;
      boost::archive::text_oarchive archive(text);
      archive << entries;
      return text.str();
    }

    std::vector<dealii::XDMFEntry> deserialized(const std::string &text)
    {
      std::vector<dealii::XDMFEntry> entries;
      std::istringstream             in(text);
      boost::archive::text_iarchive  archive(in);
      archive >> entries;
      return entries;
    }

    /// The mesh must be usable as it is: indices in range.
    bool consistent(const SurfaceMesh &mesh)
    {
      for (const auto &t : mesh.triangles)
        for (const unsigned int v : t)
          if (v >= mesh.n_vertices())
            return false;
      for (const auto &w : mesh.wire_edges)
        if (w.vertices[0] >= mesh.n_vertices() || w.vertices[1] >= mesh.n_vertices())
          return false;
      return mesh.regions.empty() || mesh.regions.size() == mesh.n_triangles();
    }
  } // namespace

  std::string checkpoint_path(const std::string &directory)
  {
    return directory + "/checkpoint.lamella";
  }

  void write_checkpoint(const std::string &file, const SceneText &scene,
                        const FilmState &film, const RunRecord &record)
  {
    ByteWriter payload;
    payload.section("SCEN", [&](ByteWriter &w) {
      w.put(scene.file_name);
      w.put(scene.text);
      w.put<std::uint64_t>(scene.overrides.size());
      for (const auto &o : scene.overrides)
        w.put(o);
    });
    payload.section("MESH", [&](ByteWriter &w) { put_mesh(w, film.mesh); });
    payload.section("FILM", [&](ByteWriter &w) { put_film(w, film); });
    payload.section("MOVE", [&](ByteWriter &w) {
      put_motion(w, film);
      for (const auto *row : {&record.initial, &record.last})
        {
          w.put(row->volume_drift);
          w.put(row->max_normal_speed);
        }
    });
    payload.section("STAG", [&](ByteWriter &w) {
      w.put<std::uint64_t>(record.stage_states.size());
      for (const auto &s : record.stage_states)
        w.put_array(s.data(), s.size());
    });
    payload.section("DIAG", [&](ByteWriter &w) {
      w.put_array(record.initial_masses.data(), record.initial_masses.size());
      w.put(record.initial_max_thickness);
      put_row(w, record.initial);
      put_row(w, record.last);
    });
    payload.section("OUTP", [&](ByteWriter &w) {
      w.put(record.fields.count);
      w.put<std::uint64_t>(record.fields.vtu_records.size());
      for (const auto &[time, name] : record.fields.vtu_records)
        {
          w.put(time);
          w.put(name);
        }
      w.put(serialized(record.fields.xdmf_entries));
      w.put(record.diagnostics_bytes);
      w.put(record.wall_time);
    });
    // Which run this is (app/run_folder.h refuses a checkpoint copied into
    // another run's folder): a section of its own, so OUTP keeps its layout
    // and a checkpoint from before it still reads.
    payload.section("RUNI", [&](ByteWriter &w) {
      w.put(record.identity.run_id);
      w.put(record.identity.scene_digest);
      w.put(record.identity.scene_file);
      w.put(record.identity.directory);
      w.put(record.diagnostics_digest);
    });

    ByteWriter header;
    header.bytes.append(magic, sizeof magic);
    header.put(byte_order);
    header.put(checkpoint_format_version);
    header.put<std::uint64_t>(payload.bytes.size());

    AtomicFile out(file);
    out.stream() << header.bytes << payload.bytes;
    const std::uint64_t checksum = fnv1a(payload.bytes.data(), payload.bytes.size());
    out.stream().write(reinterpret_cast<const char *>(&checksum), sizeof checksum);
    out.commit(/*durable=*/true);
  }

  Checkpoint read_checkpoint(const std::string &file)
  {
    std::ifstream in(file, std::ios::binary);
    if (!in)
      throw InputError(file + ": no checkpoint there (is it the output directory of a run "
                              "with Output/Checkpoint interval > 0?)");
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ByteReader        header(bytes.data(), bytes.size());
    const std::string fail = file + ": ";
    try
      {
        if (std::memcmp(header.take(sizeof magic), magic, sizeof magic) != 0)
          throw InputError(fail + "not a lamella checkpoint");
        if (header.get<std::uint32_t>() != byte_order)
          throw InputError(fail + "written on a machine of another byte order");
        if (const auto version = header.get<std::uint32_t>(); version != checkpoint_format_version)
          throw InputError(fail + "checkpoint format version " + std::to_string(version) +
                           ", this lamella reads version " +
                           std::to_string(checkpoint_format_version) +
                           ": resume it with the lamella that wrote it");
        const auto  length   = header.get<std::uint64_t>();
        const char *payload  = header.take(length);
        const auto  checksum = header.get<std::uint64_t>();
        if (fnv1a(payload, length) != checksum)
          throw InputError(fail + "corrupted (checksum mismatch): the file was changed "
                                  "after it was written");

        std::map<std::string, ByteReader> sections;
        ByteReader                        all(payload, length);
        while (all.left())
          {
            const std::string tag(all.take(4), 4);
            const auto        size = all.get<std::uint64_t>();
            sections.emplace(tag, ByteReader(all.take(size), size));
          }
        const auto section = [&](const std::string &tag) -> ByteReader & {
          const auto s = sections.find(tag);
          if (s == sections.end())
            throw InputError(fail + "corrupted (no " + tag + " section)");
          return s->second;
        };

        Checkpoint c;
        auto      &scene    = section("SCEN");
        c.scene.file_name   = scene.get_string();
        c.scene.text        = scene.get_string();
        const auto n        = scene.get<std::uint64_t>();
        for (std::uint64_t k = 0; k < n; ++k)
          c.scene.overrides.push_back(scene.get_string());
        c.film.mesh = get_mesh(section("MESH"));
        if (!consistent(c.film.mesh))
          throw InputError(fail + "corrupted (mesh indices out of range)");
        get_film(section("FILM"), c.film);

        auto &diag                     = section("DIAG");
        c.record.initial_masses        = diag.get_array<double>();
        c.record.initial_max_thickness = diag.get<double>();
        c.record.initial               = get_row(diag);
        c.record.last                  = get_row(diag);

        // Sections a checkpoint of a static run from before moving
        // surfaces does not have: then there is no motion state.
        if (sections.count("MOVE"))
          {
            auto &move = section("MOVE");
            get_motion(move, c.film);
            for (auto *row : {&c.record.initial, &c.record.last})
              {
                row->volume_drift     = move.get<double>();
                row->max_normal_speed = move.get<double>();
              }
          }
        if (sections.count("STAG"))
          {
            auto      &stages = section("STAG");
            const auto count  = stages.get<std::uint64_t>();
            for (std::uint64_t k = 0; k < count; ++k)
              c.record.stage_states.push_back(stages.get_array<double>());
          }

        auto &outputs        = section("OUTP");
        c.record.fields.count = outputs.get<unsigned int>();
        const auto records    = outputs.get<std::uint64_t>();
        for (std::uint64_t k = 0; k < records; ++k)
          {
            const double time = outputs.get<double>();
            c.record.fields.vtu_records.emplace_back(time, outputs.get_string());
          }
        c.record.fields.xdmf_entries = deserialized(outputs.get_string());
        c.record.diagnostics_bytes   = outputs.get<std::uint64_t>();
        c.record.wall_time           = outputs.get<double>();
        if (sections.count("RUNI"))
          {
            auto &run                      = section("RUNI");
            c.record.identity.run_id       = run.get_string();
            c.record.identity.scene_digest = run.get_string();
            c.record.identity.scene_file   = run.get_string();
            c.record.identity.directory    = run.get_string();
            c.record.diagnostics_digest    = run.get<std::uint64_t>();
          }
        return c;
      }
    catch (const Truncated &)
      {
        throw InputError(fail + "truncated or corrupted (a section ends early)");
      }
    catch (const boost::archive::archive_exception &e)
      {
        throw InputError(fail + "corrupted (output records: " + e.what() + ")");
      }
  }

  std::string state_digest(const FilmState &film)
  {
    ByteWriter w;
    put_mesh(w, film.mesh);
    put_film(w, film);
    // Static runs keep the digests they had before surfaces moved.
    if (!film.normal_velocity.empty() || !film.air_volume_target.empty())
      put_motion(w, film);
    return hex_digits(fnv1a(w.bytes.data(), w.bytes.size()));
  }
} // namespace lamella
