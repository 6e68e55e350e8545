#include <deal.II/grid/reference_cell.h>

#include <lamella/app/run_folder.h>
#include <lamella/base/errors.h>
#include <lamella/io/diagnostics.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace lamella
{
  namespace
  {
    namespace fs = std::filesystem;

    std::string file_text(const fs::path &file)
    {
      std::ifstream      in(file, std::ios::binary);
      std::ostringstream text;
      text << in.rdbuf();
      return text.str();
    }

    /// What summary.json says about the run that wrote it; empty run_id
    /// when there is none (or it is from before run identities).
    struct SummaryIdentity
    {
      std::string run_id, scene;
    };

    SummaryIdentity summary_identity(const fs::path &file)
    {
      SummaryIdentity s;
      if (!fs::is_regular_file(file))
        return s;
      const std::string text = file_text(file);
      std::smatch       m;
      if (std::regex_search(text, m, std::regex("\"run_id\": \"([0-9a-f]+)\"")))
        s.run_id = m[1];
      if (std::regex_search(text, m, std::regex("\"scene\": \"((?:[^\"\\\\]|\\\\.)*)\"")))
        s.scene = m[1];
      return s;
    }

    /// The field files the checkpoint's PVD and XDMF records name,
    /// relative to the output folder.
    std::vector<std::string> listed_fields(const FieldSeries &series)
    {
      std::vector<std::string> names;
      for (const auto &[time, name] : series.vtu_records)
        names.push_back(name);
      const std::regex h5("([^\\s<>\"]+\\.h5):/");
      for (const auto &entry : series.xdmf_entries)
        {
          const std::string xml = entry.get_xdmf_content(3, dealii::ReferenceCells::Triangle);
          for (std::sregex_iterator m(xml.begin(), xml.end(), h5), end; m != end; ++m)
            if (names.empty() || names.back() != (*m)[1])
              names.push_back((*m)[1]);
        }
      return names;
    }

    std::string describe(const RunIdentity &id)
    {
      return "run " + id.run_id + " (scene " + id.scene_file + ", digest " + id.scene_digest +
             ", written in " + id.directory + ")";
    }
  } // namespace

  std::vector<std::string> check_run_folder(const std::string &file, const std::string &directory,
                                            const Checkpoint &checkpoint)
  {
    std::vector<std::string> notes;
    const RunIdentity       &id      = checkpoint.record.identity;
    std::error_code          ec;
    const fs::path           folder  = fs::weakly_canonical(fs::absolute(directory, ec), ec);
    const std::string        nothing = "; nothing was written";

    if (id.run_id.empty())
      notes.push_back(file + " is from before checkpoints named their run: only its field files "
                             "were looked for in " + directory);
    else
      {
        const std::string     ours    = describe(id);
        const SummaryIdentity summary = summary_identity(folder / "summary.json");
        if (!summary.run_id.empty() && summary.run_id != id.run_id)
          throw InputError(file + " is of " + ours + ", but " + directory + "/summary.json is of run " +
                           summary.run_id + " (scene '" + summary.scene +
                           "'): the checkpoint was copied from another run, or another run wrote "
                           "into this folder since" + nothing);

        // The run's own diagnostics.csv begins with what the checkpoint saw
        // (a killed run may have appended rows since).
        const std::uint64_t bytes = checkpoint.record.diagnostics_bytes;
        std::uint64_t       digest = 0;
        const bool          csv_complete =
          bytes > 0 && Diagnostics::prefix_digest((folder / "diagnostics.csv").string(), bytes, digest);
        if (csv_complete && digest != checkpoint.record.diagnostics_digest)
          throw InputError(directory + "/diagnostics.csv is not the one " + file + " continues (" + ours +
                           "): its first " + std::to_string(bytes) + " bytes differ" + nothing);

        if (folder.string() != id.directory)
          {
            const bool own = summary.run_id == id.run_id || (summary.run_id.empty() && csv_complete);
            if (!own)
              throw InputError(file + " is of " + ours + ", and " + directory +
                               " holds none of that run's files (no summary.json or diagnostics.csv "
                               "of it): resume the run in its own folder, or move or copy the "
                               "whole folder" + nothing);
            notes.push_back(directory + " holds run " + id.run_id + ", written in " + id.directory +
                            ": the folder was moved or copied; the run continues here");
          }
      }

    for (const auto &name : listed_fields(checkpoint.record.fields))
      if (!fs::is_regular_file(folder / name))
        throw InputError(file + " lists " + directory + "/" + name +
                         ", which is not there: the checkpoint is not of this folder's run, or "
                         "the file was deleted" + nothing);

    // The scene comes from the checkpoint: an edit of the file since the
    // run started does not apply (a new run would take it).
    // (An old checkpoint's file name may be relative to another folder.)
    const std::string scene = id.scene_file;
    if (!scene.empty() && fs::is_regular_file(scene) && file_text(scene) != checkpoint.scene.text)
      notes.push_back("the scene file " + scene +
                      " changed since the run started; resuming with the checkpoint's copy of it");
    return notes;
  }
} // namespace lamella
