#pragma once

// The run's images as a film: an H.264 MP4 and/or a VP9 WebM made by
// Debian's ffmpeg command (doc/rendering.md, "Movies", says why the command and not the
// libav* libraries).

#include <deal.II/base/parameter_handler.h>

#include <string>
#include <vector>

namespace lamella
{
  class Parameters; // lamella/base/parameters.h
} // namespace lamella

namespace lamella::render
{
  class Movie
  {
  public:
    /// Declares its entries in subsection "Images" (beside FilmRenderer's).
    static void declare_parameters(dealii::ParameterHandler &prm);
    /// Reads them; a rate or speed that is not positive is an InputError.
    void parse_parameters(lamella::Parameters &prm);

    bool   enabled() const { return wanted; }
    /// The files to make: "mp4", "webm" (Images/Movie formats), in order.
    const std::vector<std::string> &file_formats() const { return formats; }
    double frames_per_second() const { return fps; }
    /// Simulated seconds per second of video; 0: one video frame per image.
    double playback_speed() const { return speed; }

    /// Encodes @p images (PNG files in order, taken every @p image_spacing
    /// simulated seconds) into @p mp4 (VP9 in WebM if it ends in ".webm",
    /// else H.264 in MP4): each image shown for image_spacing /
    /// playback speed (or one frame), at the movie's own frame rate,
    /// images repeated or dropped to fit; atomically
    /// (written to a temporary name, renamed when ffmpeg succeeded).
    /// Returns "" on success, else one line saying why there is no movie
    /// (no ffmpeg on PATH, ffmpeg's own first complaint, e.g. a missing
    /// encoder).
    std::string assemble(const std::vector<std::string> &images, double image_spacing,
                         const std::string &mp4) const;

  private:
    /// Images per second of video.
    double image_rate(double image_spacing) const;

    bool                     wanted = true;
    std::vector<std::string> formats{"mp4"};
    double fps    = 25;
    double speed  = 0;
  };
} // namespace lamella::render
