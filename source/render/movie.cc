#include <lamella/base/errors.h>
#include <lamella/base/parameters.h>
#include <lamella/io/atomic_file.h>
#include <lamella/io/external_program.h>
#include <lamella/render/movie.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <sstream>

namespace lamella::render
{
  void Movie::declare_parameters(dealii::ParameterHandler &prm)
  {
    using namespace dealii;
    prm.enter_subsection("Images");
    prm.declare_entry("Movie", "true", Patterns::Bool(),
                      "At the end of the run (also when it is interrupted or breaks "
                      "down: the images so far) make NAME.mp4 (and NAME.webm, see Movie "
                      "formats) in Output/Directory from the images, with Debian's "
                      "ffmpeg; only when Interval > 0. Without ffmpeg on PATH, or without "
                      "an encoder, the run says so in one line and goes on.");
    prm.declare_entry("Movie formats", "mp4", Patterns::MultipleSelection("mp4|webm"),
                      "The movie's files: mp4 (H.264, libx264) and/or webm (VP9, "
                      "libvpx-vp9), comma-separated.");
    prm.declare_entry("Frames per second", "25", Patterns::Double(),
                      "Frame rate of the movie, > 0.");
    prm.declare_entry("Playback speed", "0", Patterns::Double(),
                      "Simulated seconds shown per second of movie (e.g. 0.1: slowed "
                      "down ten times); images are repeated or dropped to fill the "
                      "frames. 0: every image is one frame, whatever time it spans.");
    prm.leave_subsection();
  }

  void Movie::parse_parameters(Parameters &prm)
  {
    Subsection s(prm, "Images");
    wanted  = prm.get_bool("Movie");
    formats = prm.get_list("Movie formats");
    if (wanted && formats.empty())
      prm.fail("Movie formats", "name mp4, webm or both (Movie = false makes no movie)");
    fps    = prm.get_double("Frames per second");
    if (!(fps > 0) || !std::isfinite(fps))
      prm.fail("Frames per second", "the frame rate must be positive");
    speed = prm.get_double("Playback speed");
    if (!(speed >= 0) || !std::isfinite(speed))
      prm.fail("Playback speed", "must be positive (simulated seconds per second of movie), "
                                 "or 0 for one frame per image");
  }

  double Movie::image_rate(double image_spacing) const
  {
    return speed > 0 ? speed / image_spacing : fps;
  }

  std::string Movie::assemble(const std::vector<std::string> &images, double image_spacing,
                              const std::string &movie_file) const
  {
    // The container follows the file's ending: VP9 in WebM, else H.264 in MP4.
    const bool webm = movie_file.size() >= 5 && movie_file.compare(movie_file.size() - 5, 5, ".webm") == 0;
    namespace fs = std::filesystem;
    if (images.empty())
      return "no images: " + movie_file + " not made";
    const std::string ffmpeg = find_program("ffmpeg");
    if (ffmpeg.empty())
      return "no ffmpeg on PATH: " + movie_file + " not made (Images/Movie = false leaves it out)";

    // ffmpeg reads numbered images without gaps; the run's are numbered by
    // step, so they are linked as 0, 1, 2, ... into a folder of their own.
    const std::string tmp   = movie_file + ".tmp";
    const fs::path    links = tmp + ".frames";
    std::error_code   ec;
    fs::remove_all(links, ec);
    fs::create_directories(links, ec);
    for (unsigned int k = 0; k < images.size() && !ec; ++k)
      {
        std::ostringstream link;
        link << std::setw(6) << std::setfill('0') << k << ".png";
        fs::create_symlink(fs::absolute(images[k]), links / link.str(), ec);
      }
    if (ec)
      {
        fs::remove_all(links, ec);
        return movie_file + " not made: cannot link its frames: " + ec.message();
      }

    // A film shorter than one frame would have none: it gets one.
    std::ostringstream in_rate, out_rate;
    in_rate << std::setprecision(12) << std::min(image_rate(image_spacing), images.size() * fps);
    out_rate << std::setprecision(12) << fps;
    // Resampled to the movie's rate by the fps filter (which holds the
    // last image for its own time too, so N images at rate r make
    // round(N fps / r) frames), padded to even sides (yuv420p halves them).
    std::vector<std::string> arguments = {
      ffmpeg, "-nostdin", "-y", "-loglevel", "error", "-framerate", in_rate.str(),
      "-i", (links / "%06d.png").string(),
      "-vf", "fps=" + out_rate.str() + ",pad=ceil(iw/2)*2:ceil(ih/2)*2",
      "-pix_fmt", "yuv420p"};
    std::vector<std::string> codec = {"-c:v", "libx264", "-movflags", "+faststart", "-f", "mp4", tmp};
    // VP9 at constant quality (-b:v 0 -crf 32), its faster "good" settings.
    if (webm)
      codec = {"-c:v", "libvpx-vp9", "-b:v", "0", "-crf", "32", "-deadline", "good", "-cpu-used", "4",
               "-row-mt", "1", "-f", "webm", tmp};
    arguments.insert(arguments.end(), codec.begin(), codec.end());
    const auto result = run_program(arguments, tmp + ".log");
    fs::remove_all(links, ec);
    if (!result.ok)
      {
        std::remove(tmp.c_str());
        return movie_file + " not made: " + result.problem;
      }
    try
      {
        rename_into_place(tmp, movie_file);
      }
    catch (const OutputError &e)
      {
        return e.what();
      }
    return "";
  }
} // namespace lamella::render
