#include <lamella/render/hdr_image.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace lamella::render
{
  namespace
  {
    // Limits that keep a damaged header from asking for gigabytes: a side
    // at most 32768 (the new run-length scheme's own limit is 32767), and
    // at most 64 pixels per byte of the file (a run of 127 equal bytes
    // costs 2 bytes in each of the 4 channels, so no valid file packs more).
    constexpr unsigned long max_side          = 32768;
    constexpr unsigned long max_pixels_a_byte = 64;

    using Rgbe = std::array<std::uint8_t, 4>;

    // Reads the bytes of one file in order; every read that runs past the
    // end is a truncated file.
    class HdrBytes
    {
    public:
      HdrBytes(const std::string &bytes, const std::string &name) : bytes(bytes), name(name) {}

      [[noreturn]] void fail(const std::string &problem) const
      {
        throw std::runtime_error("cannot read HDR file '" + name + "': " + problem);
      }

      bool at_end() const { return position >= bytes.size(); }
      std::size_t remaining() const { return bytes.size() - position; }

      // One header line without its '\n'; past 64 kB there is no header.
      std::string line()
      {
        const std::size_t end = bytes.find('\n', position);
        if (end == std::string::npos || end - position > 65536)
          fail("the header does not end (no empty line before the image size)");
        std::string text = bytes.substr(position, end - position);
        position         = end + 1;
        if (!text.empty() && text.back() == '\r')
          text.pop_back();
        return text;
      }

      std::uint8_t byte(unsigned int row)
      {
        if (at_end())
          fail("scanline " + std::to_string(row) + " is truncated (the file ends)");
        return static_cast<std::uint8_t>(bytes[position++]);
      }

      Rgbe quad(unsigned int row)
      {
        if (remaining() < 4)
          fail("scanline " + std::to_string(row) + " is truncated (the file ends)");
        Rgbe q;
        for (unsigned int k = 0; k < 4; ++k)
          q[k] = static_cast<std::uint8_t>(bytes[position + k]);
        return q;
      }

      void skip(std::size_t n) { position += n; }

    private:
      const std::string &bytes;
      const std::string &name;
      std::size_t        position = 0;
    };

    // The new scheme: the scanline starts with 2, 2 and its width in two
    // bytes, then holds each of the four channels in turn as packets: a
    // count byte c > 128 repeats the next byte c - 128 times, otherwise c
    // bytes follow as they are.
    void read_rle_scanline(HdrBytes &in, unsigned int row, std::vector<Rgbe> &line)
    {
      const unsigned int width = line.size();
      in.skip(4);
      for (unsigned int channel = 0; channel < 4; ++channel)
        for (unsigned int x = 0; x < width;)
          {
            const unsigned int count = in.byte(row);
            const bool         run   = count > 128;
            const unsigned int n     = run ? count - 128 : count;
            if (n == 0 || n > width - x)
              in.fail("scanline " + std::to_string(row) + ": a run-length packet of " +
                      std::to_string(n) + " bytes where " + std::to_string(width - x) +
                      " remain in channel " + std::to_string(channel));
            if (run)
              {
                const std::uint8_t value = in.byte(row);
                for (unsigned int k = 0; k < n; ++k)
                  line[x++][channel] = value;
              }
            else
              for (unsigned int k = 0; k < n; ++k)
                line[x++][channel] = in.byte(row);
          }
    }

    // Flat pixels, where (1, 1, 1, n) repeats the previous pixel n times,
    // and consecutive repeats multiply by 256 (the old scheme).
    void read_flat_scanline(HdrBytes &in, unsigned int row, std::vector<Rgbe> &line)
    {
      const unsigned int width = line.size();
      unsigned int       shift = 0;
      for (unsigned int x = 0; x < width;)
        {
          const Rgbe q = in.quad(row);
          in.skip(4);
          if (q[0] == 1 && q[1] == 1 && q[2] == 1)
            {
              if (x == 0 || shift > 16)
                in.fail("scanline " + std::to_string(row) +
                        ": a repeat of the previous pixel where there is none");
              const unsigned long n = static_cast<unsigned long>(q[3]) << shift;
              if (n > width - x)
                in.fail("scanline " + std::to_string(row) + ": a repeat of " + std::to_string(n) +
                        " pixels where " + std::to_string(width - x) + " remain");
              for (unsigned long k = 0; k < n; ++k, ++x)
                line[x] = line[x - 1];
              shift += 8;
            }
          else
            {
              line[x++] = q;
              shift     = 0;
            }
        }
    }

    // "-Y H +X W" (rows top to bottom) or "+Y H +X W" (bottom to top).
    void read_size(HdrBytes &in, const std::string &text, unsigned int &width, unsigned int &height,
                   bool &bottom_up)
    {
      std::istringstream words(text);
      std::string        y_axis, x_axis, rest;
      long               h = 0, w = 0;
      if (!(words >> y_axis >> h >> x_axis >> w) || (words >> rest) ||
          (y_axis != "-Y" && y_axis != "+Y") || x_axis != "+X")
        in.fail("the image size '" + text +
                "' is not '-Y HEIGHT +X WIDTH' or '+Y HEIGHT +X WIDTH' (other orientations are "
                "not read)");
      if (h < 1 || w < 1 || static_cast<unsigned long>(h) > max_side ||
          static_cast<unsigned long>(w) > max_side)
        in.fail("the image size " + std::to_string(w) + " x " + std::to_string(h) +
                " is not 1 to " + std::to_string(max_side) + " pixels a side");
      if (static_cast<unsigned long>(w) * static_cast<unsigned long>(h) >
          max_pixels_a_byte * in.remaining())
        in.fail("the header claims " + std::to_string(w) + " x " + std::to_string(h) +
                " pixels, more than its " + std::to_string(in.remaining()) + " bytes can hold");
      width     = w;
      height    = h;
      bottom_up = y_axis == "+Y";
    }
  } // namespace

  HdrImage parse_hdr(const std::string &bytes, const std::string &name)
  {
    HdrBytes in(bytes, name);
    if (bytes.empty())
      in.fail("the file is empty");
    if (bytes.compare(0, 2, "#?") != 0)
      in.fail("not a Radiance HDR file (it does not start with '#?RADIANCE')");
    in.line();

    double exposure = 1.0;
    for (std::string text = in.line(); !text.empty(); text = in.line())
      {
        if (text.rfind("FORMAT=", 0) == 0 && text != "FORMAT=32-bit_rle_rgbe")
          in.fail("pixel format '" + text.substr(7) + "' is not read (only 32-bit_rle_rgbe)");
        if (text.rfind("EXPOSURE=", 0) == 0)
          {
            char        *end = nullptr;
            const double e   = std::strtod(text.c_str() + 9, &end);
            if (!(e > 0.0) || !std::isfinite(e))
              in.fail("'" + text + "' is not a positive exposure");
            exposure *= e;
          }
      }

    HdrImage image;
    bool     bottom_up = false;
    read_size(in, in.line(), image.width, image.height, bottom_up);
    image.pixels.resize(std::size_t(3) * image.width * image.height);

    std::vector<Rgbe> line(image.width);
    const double      scale = 1.0 / exposure;
    for (unsigned int row = 0; row < image.height; ++row)
      {
        const Rgbe start = in.quad(row);
        if (start[0] == 2 && start[1] == 2 && (start[2] & 0x80) == 0)
          {
            const unsigned int declared = (unsigned(start[2]) << 8) | start[3];
            if (declared != image.width)
              in.fail("scanline " + std::to_string(row) + " is run-length encoded for a width of " +
                      std::to_string(declared) + ", the image is " + std::to_string(image.width) +
                      " wide");
            read_rle_scanline(in, row, line);
          }
        else
          read_flat_scanline(in, row, line);

        const unsigned int y = bottom_up ? image.height - 1 - row : row;
        float             *out = image.pixels.data() + 3 * std::size_t(y) * image.width;
        for (const Rgbe &q : line)
          {
            const double f = q[3] == 0 ? 0.0 : std::ldexp(scale, int(q[3]) - 136);
            for (unsigned int k = 0; k < 3; ++k)
              *out++ = static_cast<float>(q[k] * f);
          }
      }
    return image;
  }

  HdrImage read_hdr(const std::string &file)
  {
    std::ifstream in(file, std::ios::binary);
    if (!in)
      throw std::runtime_error("cannot read HDR file '" + file + "': " + std::strerror(errno));
    std::ostringstream bytes;
    bytes << in.rdbuf();
    if (in.bad())
      throw std::runtime_error("cannot read HDR file '" + file + "': read error");
    return parse_hdr(bytes.str(), file);
  }
} // namespace lamella::render
