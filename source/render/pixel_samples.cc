#include <deal.II/base/numbers.h>

#include <lamella/render/pixel_samples.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace lamella::render
{
  namespace
  {
    // A 64-bit mixing generator (Steele, Lea and Flood's SplitMix64):
    // every call advances the state by a fixed odd step and scrambles it.
    class SampleStream
    {
    public:
      explicit SampleStream(std::uint64_t state) : state(state) {}

      std::uint64_t next()
      {
        std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
        z               = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
        z               = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
        return z ^ (z >> 31);
      }

      // Uniform in [0, 1), 53 random bits.
      double uniform() { return (next() >> 11) * 0x1.0p-53; }

    private:
      std::uint64_t state;
    };

    // [0, 1)^2 onto the unit disk, area for area, squares to rings
    // (Shirley and Chiu's concentric map).
    PixelSamples::Point to_disk(const PixelSamples::Point &p)
    {
      const double a = 2.0 * p[0] - 1.0, b = 2.0 * p[1] - 1.0;
      if (a == 0.0 && b == 0.0)
        return {{0.0, 0.0}};
      const double quarter = 0.25 * dealii::numbers::PI;
      double       r, phi;
      if (std::abs(a) > std::abs(b))
        {
          r   = a;
          phi = quarter * (b / a);
        }
      else
        {
          r   = b;
          phi = 2.0 * quarter - quarter * (a / b);
        }
      return {{r * std::cos(phi), r * std::sin(phi)}};
    }
  } // namespace

  PixelSamples::PixelSamples(unsigned int n, std::uint64_t seed) : n_samples(n), seed(seed)
  {
    if (n == 0)
      throw std::invalid_argument("PixelSamples: at least one sample a pixel");
    const unsigned int rows = std::max(1u, static_cast<unsigned int>(std::lround(std::sqrt(double(n)))));
    std::vector<unsigned int> per_row(rows);
    for (unsigned int r = 0; r < rows; ++r)
      per_row[r] = n / rows + (r < n % rows ? 1 : 0);
    double y = 0.0;
    for (unsigned int r = 0; r < rows; ++r)
      {
        const unsigned int in_row = per_row[r];
        const unsigned int rank   = std::count(per_row.begin(), per_row.begin() + r, in_row);
        const unsigned int alike  = std::count(per_row.begin(), per_row.end(), in_row);
        const double       height = double(in_row) / n;
        row_start.push_back(cells.size());
        for (unsigned int j = 0; j < in_row; ++j)
          cells.push_back({{{double(j) / in_row, y, 1.0 / in_row, height}}, r, j, in_row, rank, alike});
        y += height;
      }
    row_start.push_back(n);
  }

  std::array<double, 4> PixelSamples::cell(unsigned int k) const
  {
    return cells.at(k).box;
  }

  namespace
  {
    // 0, 1, ..., n - 1 in a random order (Fisher-Yates).
    void shuffle(SampleStream &random, unsigned int n, std::vector<unsigned int> &order)
    {
      order.resize(n);
      for (unsigned int k = 0; k < n; ++k)
        order[k] = k;
      for (unsigned int k = n; k > 1; --k)
        std::swap(order[k - 1], order[random.next() % k]);
    }
  } // namespace

  void PixelSamples::pixel(unsigned int x, unsigned int y, std::vector<Point> &film,
                           std::vector<Point> *lens) const
  {
    thread_local std::vector<unsigned int> band, strip, order;
    SampleStream random(seed ^ ((std::uint64_t(y) << 32) | x));
    film.resize(n_samples);
    if (n_samples == 1)
      film[0] = {{0.5, 0.5}};
    else
      {
        // Sub-rows: row r of c cells is c bands of height 1/n, one for each
        // of its cells. Sub-columns: column j of the rows of c cells is cut
        // into as many strips as there are such rows, one for each.
        band.resize(n_samples);
        strip.resize(n_samples);
        for (unsigned int r = 0; r + 1 < row_start.size(); ++r)
          {
            const unsigned int first = row_start[r], count = row_start[r + 1] - first;
            shuffle(random, count, order);
            for (unsigned int j = 0; j < count; ++j)
              band[first + j] = order[j];
          }
        // Rows of as many cells follow each other (the longer ones first).
        for (unsigned int r = 0; r + 1 < row_start.size(); r += cells[row_start[r]].alike)
          {
            const Cell &head = cells[row_start[r]];
            for (unsigned int j = 0; j < head.in_row; ++j)
              {
                shuffle(random, head.alike, order);
                for (unsigned int q = 0; q < head.alike; ++q)
                  strip[row_start[r + q] + j] = order[q];
              }
          }
        for (unsigned int k = 0; k < n_samples; ++k)
          {
            const Cell  &c  = cells[k];
            const double sx = c.box[2] / c.alike, sy = c.box[3] / c.in_row;
            film[k]         = {{c.box[0] + sx * (strip[k] + random.uniform()),
                                c.box[1] + sy * (band[k] + random.uniform())}};
          }
      }
    // The lens: the same strata in a random order, each jittered, mapped to
    // the disk.
    if (!lens)
      return;
    lens->resize(n_samples);
    shuffle(random, n_samples, order);
    for (unsigned int k = 0; k < n_samples; ++k)
      {
        const auto &c = cells[order[k]].box;
        (*lens)[k]    = to_disk({{c[0] + c[2] * random.uniform(), c[1] + c[3] * random.uniform()}});
      }
  }
} // namespace lamella::render
