#pragma once

// Where the rays of one pixel go through the image plane and the lens:
// stratified jittered sampling with a fixed seed, so an image is the same
// on every run and with any number of threads.

#include <array>
#include <cstdint>
#include <vector>

namespace lamella::render
{
  /// n strata of equal area that tile the unit square: round(sqrt(n)) rows,
  /// the n cells shared among them as evenly as possible, each row as tall
  /// as its share (so 4 is a 2 x 2 grid, 8 rows of 3, 3 and 2). A pixel's
  /// samples are one uniformly random point in each cell, and more
  /// (multi-jittered): the n points also lie in n different bands of
  /// height 1/n, and the points of cells in one column of equally
  /// divided rows in different sub-columns of it, so that an edge in any
  /// direction crosses as few of them as it can. Drawn from a generator
  /// seeded by the pixel's position alone.
  class PixelSamples
  {
  public:
    using Point = std::array<double, 2>;

    static constexpr std::uint64_t default_seed = 0x6c616d656c6c61; // "lamella"

    explicit PixelSamples(unsigned int n, std::uint64_t seed = default_seed);

    unsigned int size() const { return n_samples; }

    /// The samples of pixel (x, y): @p film, points in [0, 1)^2 of the
    /// pixel (n = 1: its centre); @p lens (if not null), points in the unit
    /// disk, one in each stratum too but in a random order (so the pixel
    /// and lens positions are not correlated), mapped to the disk
    /// preserving area.
    void pixel(unsigned int x, unsigned int y, std::vector<Point> &film, std::vector<Point> *lens = nullptr) const;

    /// Cell k's corner and size, for the tests.
    std::array<double, 4> cell(unsigned int k) const;

  private:
    // Cell k: its corner and size, and where it is in the layout.
    struct Cell
    {
      std::array<double, 4> box;     // x0, y0, width, height
      unsigned int          row;     // rows from the top
      unsigned int          column;  // in its row
      unsigned int          in_row;  // cells in its row
      unsigned int          rank;    // among the rows of as many cells
      unsigned int          alike;   // rows of as many cells
    };

    unsigned int             n_samples;
    std::uint64_t            seed;
    std::vector<Cell>        cells;
    std::vector<unsigned int> row_start; // first cell of each row, and n
  };
} // namespace lamella::render
