// The self-intersection check of the model's triangle mesh: candidate pairs
// from CGAL's box intersection, then exact predicates (CGAL's filtered
// kernel: doubles where they decide, exact arithmetic where they do not).
// CGAL stays in this file: its headers are heavy, and it is compiled alone
// with the rounding-mode flag CGAL's interval filters need (CMakeLists.txt).

#include <deal.II/base/parallel.h>

#include <lamella/remesh/intersections.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Intersections_3/Segment_3_Triangle_3.h>
#include <CGAL/Intersections_3/Triangle_3_Triangle_3.h>
#include <CGAL/Distance_3/Point_3_Triangle_3.h>
#include <CGAL/Distance_3/Segment_3_Segment_3.h>
#include <CGAL/box_intersection_d.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>

namespace lamella
{
  namespace
  {
    using IntersectionKernel = CGAL::Exact_predicates_inexact_constructions_kernel;
    using ExactPoint         = IntersectionKernel::Point_3;
    using ExactSegment       = IntersectionKernel::Segment_3;
    using ExactTriangle      = IntersectionKernel::Triangle_3;

    /// A triangle's bounding box for CGAL's box intersection, its id the
    /// triangle's number (the box search copies boxes, so no address ids).
    struct TriangleBox
    {
      using NT = float;
      using ID = std::size_t;
      std::array<float, 3> lo, hi;
      unsigned int          triangle;

      static int dimension() { return 3; }
      float      min_coord(int d) const { return lo[d]; }
      float      max_coord(int d) const { return hi[d]; }
      ID         id() const { return triangle; }
    };

    /// The largest float at most @p x: boxes in floats (less for the box
    /// search to move about) that still hold their triangles.
    float rounded_down(double x)
    {
      const float f = x;
      return f <= x ? f : std::nextafter(f, -HUGE_VALF);
    }

    /// A triangle's vertex numbers and points, kept together: the pair
    /// tests reorder both alike (shared vertices first).
    struct Corners
    {
      std::array<unsigned int, 3> v;
      std::array<ExactPoint, 3>   p;
    };

    Corners corners(const SurfaceMesh &mesh, unsigned int t)
    {
      Corners c;
      c.v = mesh.triangles[t];
      for (unsigned int k = 0; k < 3; ++k)
        {
          const auto &x = mesh.vertices[c.v[k]];
          c.p[k]        = ExactPoint(x[0], x[1], x[2]);
        }
      return c;
    }

    ExactTriangle exact_triangle(const Corners &c) { return ExactTriangle(c.p[0], c.p[1], c.p[2]); }

    bool degenerate(const Corners &c) { return CGAL::collinear(c.p[0], c.p[1], c.p[2]); }

    /// Puts the vertices two triangles share first in both (same order),
    /// and returns how many they share. Reordering corners flips a
    /// triangle's orientation, which no test below depends on.
    unsigned int shared_first(Corners &a, Corners &b)
    {
      unsigned int n = 0;
      for (unsigned int i = 0; i < 3; ++i)
        for (unsigned int j = n; j < 3; ++j)
          if (a.v[i] == b.v[j])
            {
              std::swap(a.v[n], a.v[i]);
              std::swap(a.p[n], a.p[i]);
              std::swap(b.v[n], b.v[j]);
              std::swap(b.p[n], b.p[j]);
              ++n;
              break;
            }
      return n;
    }

    /// A triangle's plane in doubles, to settle the common case (points
    /// clearly on one side) before CGAL's predicates: n = (q - p) x (r - p)
    /// and a bound on the rounding error of n . (x - p) per unit of
    /// |x - p|_1. The error is below 20 u |q - p|_1 |r - p|_1 |x - p|_1 (u
    /// = 2^-53); the bound allows 1e-12 (400 times as much), so "clearly"
    /// is exact, and anything closer goes to the exact predicates.
    struct TrianglePlane
    {
      std::array<double, 3> normal, origin;
      double                error_per_length;

      TrianglePlane(const ExactPoint &p, const ExactPoint &q, const ExactPoint &r)
      {
        const std::array<double, 3> a = {{q.x() - p.x(), q.y() - p.y(), q.z() - p.z()}},
                                    b = {{r.x() - p.x(), r.y() - p.y(), r.z() - p.z()}};
        normal = {{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
        origin = {{p.x(), p.y(), p.z()}};
        const auto l1 = [](const std::array<double, 3> &v) { return std::abs(v[0]) + std::abs(v[1]) + std::abs(v[2]); };
        // Floored far above underflow: tiny meshes just go to CGAL.
        error_per_length = std::max(1e-12 * l1(a) * l1(b), 1e-280);
      }

      /// +1 or -1 if @p x is clearly on that side, 0 if it may be near.
      int side(const ExactPoint &x) const
      {
        const double d[3] = {x.x() - origin[0], x.y() - origin[1], x.z() - origin[2]};
        const double h    = normal[0] * d[0] + normal[1] * d[1] + normal[2] * d[2];
        const double e    = error_per_length * (std::abs(d[0]) + std::abs(d[1]) + std::abs(d[2]));
        return h > e ? 1 : (h < -e ? -1 : 0);
      }

      /// Whether the points are all clearly on one side.
      template <class... Points>
      bool separates(const ExactPoint &first, const Points &...more) const
      {
        const int s = side(first);
        return s != 0 && ((side(more) == s) && ...);
      }
    };

    /// Whether two non-degenerate triangles @p a and @p b (planes @p pa,
    /// @p pb), their shared vertices first, meet beyond what they share.
    bool meet_beyond_shared(const Corners &a, const Corners &b, const TrianglePlane &pa, const TrianglePlane &pb,
                            unsigned int n_shared)
    {
      switch (n_shared)
        {
          case 3: // the same triangle twice
            return true;
          case 2:
            {
              // Out of one plane they meet only on the line of the edge,
              // which holds no more of either than the edge. In one plane
              // they overlap iff the far corners are on one side of it.
              const ExactPoint &p = a.p[0], &q = a.p[1], &r = a.p[2], &u = b.p[2];
              return !pa.separates(u) && CGAL::coplanar(p, q, r, u) &&
                     CGAL::coplanar_orientation(p, q, r, u) == CGAL::POSITIVE;
            }
          case 1:
            // If either's far corners are clearly on one side of the
            // other's plane, that triangle meets the plane only at the
            // shared vertex, and so does the other triangle. Otherwise
            // their intersection (convex, holding the shared vertex) is
            // more than the vertex iff, along a line from it, the far edge
            // of one triangle is reached inside the other (coplanar too).
            if (pb.separates(a.p[1], a.p[2]) || pa.separates(b.p[1], b.p[2]))
              return false;
            return CGAL::do_intersect(ExactSegment(a.p[1], a.p[2]), exact_triangle(b)) ||
                   CGAL::do_intersect(ExactSegment(b.p[1], b.p[2]), exact_triangle(a));
          default:
            return !pa.separates(b.p[0], b.p[1], b.p[2]) && !pb.separates(a.p[0], a.p[1], a.p[2]) &&
                   CGAL::do_intersect(exact_triangle(a), exact_triangle(b));
        }
    }

    ExactPoint centre_of(const ExactPoint &p) { return p; }
    ExactPoint centre_of(const ExactSegment &s) { return CGAL::midpoint(s.source(), s.target()); }
    ExactPoint centre_of(const ExactTriangle &t) { return CGAL::centroid(t[0], t[1], t[2]); }
    ExactPoint centre_of(const std::vector<ExactPoint> &polygon)
    {
      double c[3] = {0, 0, 0};
      for (const auto &p : polygon)
        for (unsigned int d = 0; d < 3; ++d)
          c[d] += p[d] / polygon.size();
      return ExactPoint(c[0], c[1], c[2]);
    }

    /// Roughly where two intersecting triangles meet: the centre of their
    /// intersection, or (one shared vertex) of where a far edge enters the
    /// other, so not at the shared vertex.
    ExactPoint meeting_point(Corners a, Corners b)
    {
      const unsigned int  n  = shared_first(a, b);
      const ExactTriangle ta = exact_triangle(a), tb = exact_triangle(b);
      const auto centre = [](const auto &result) {
        return boost::apply_visitor([](const auto &part) { return centre_of(part); }, *result);
      };
      if (n == 1)
        {
          if (const auto in_b = CGAL::intersection(ExactSegment(a.p[1], a.p[2]), tb))
            return centre(in_b);
          if (const auto in_a = CGAL::intersection(ExactSegment(b.p[1], b.p[2]), ta))
            return centre(in_a);
        }
      if (n != 3)
        if (const auto both = CGAL::intersection(ta, tb))
          return centre(both);
      return centre_of(ta);
    }

    /// What the pair tests read of a triangle, in one place.
    struct TriangleRecord
    {
      Corners corners;
      bool    degenerate;
    };
  } // namespace

  std::vector<std::array<unsigned int, 2>> intersecting_triangles(const SurfaceMesh &mesh, unsigned int max_pairs)
  {
    std::vector<TriangleRecord> records;
    std::vector<TriangleBox>    boxes(mesh.n_triangles());
    records.reserve(mesh.n_triangles());
    for (unsigned int t = 0; t < mesh.n_triangles(); ++t)
      {
        const Corners c = corners(mesh, t);
        records.push_back({c, degenerate(c)});
        for (unsigned int d = 0; d < 3; ++d)
          {
            const auto [lo, hi] = std::minmax({c.p[0][d], c.p[1][d], c.p[2][d]});
            boxes[t].lo[d]      = rounded_down(lo);
            boxes[t].hi[d]      = -rounded_down(-hi);
          }
        boxes[t].triangle = t;
      }

    // Candidates first, tested after: the box search's inner loop stays
    // small (measured 10 % faster than testing inside it).
    std::vector<std::array<unsigned int, 2>> candidates;
    candidates.reserve(8 * std::size_t(mesh.n_triangles()));
    const auto found = [&candidates](const TriangleBox &p, const TriangleBox &q) {
      candidates.push_back({{std::min(p.triangle, q.triangle), std::max(p.triangle, q.triangle)}});
    };
    // Closed boxes: triangles that touch only at a corner are candidates
    // too. Leaves of up to 1000 boxes are scanned directly instead of
    // CGAL's default 10: on a 98,000-triangle sphere the box search took
    // 29 ms instead of 122 ms (cutoff 300: 44 ms, 3000: 34 ms).
    CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), found, std::ptrdiff_t(1000));

    // Every intersecting pair is collected (the candidates tested on all
    // cores, each range into its own list), then the first kept: the box
    // search's order and the threads' are their own, the answer should
    // not be.
    std::vector<std::array<unsigned int, 2>> pairs;
    std::mutex                               gather;
    dealii::parallel::apply_to_subranges(
      std::size_t(0), candidates.size(),
      [&](std::size_t begin, std::size_t end) {
        std::vector<std::array<unsigned int, 2>> here;
        for (std::size_t k = begin; k < end; ++k)
          {
            const auto [t, s]        = candidates[k];
            const TriangleRecord &rt = records[t], &rs = records[s];
            Corners               a = rt.corners, b = rs.corners;
            const unsigned int    n = shared_first(a, b);
            if (rt.degenerate || rs.degenerate ||
                meet_beyond_shared(a, b, TrianglePlane(a.p[0], a.p[1], a.p[2]),
                                   TrianglePlane(b.p[0], b.p[1], b.p[2]), n))
              here.push_back({{t, s}});
          }
        const std::lock_guard<std::mutex> lock(gather);
        pairs.insert(pairs.end(), here.begin(), here.end());
      },
      4096);
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    if (pairs.size() > max_pairs)
      pairs.resize(max_pairs);
    return pairs;
  }

  FilmClearance::FilmClearance(const SurfaceMesh &mesh, const std::vector<dealii::Tensor<1, 3>> &move, double margin)
    : mesh(mesh)
  {
    const bool labelled = mesh.regions.size() == mesh.n_triangles();
    const auto film = [&](unsigned int t) { return std::minmax(mesh.regions[t][0], mesh.regions[t][1]); };
    bool       several = false;
    for (unsigned int t = 1; labelled && t < mesh.n_triangles() && !several; ++t)
      several = film(t) != film(0);
    if (!several)
      return;
    // Each triangle's box swept along margin x 3 times its vertices' moves
    // (the broad phase of a continuous collision test): films carried
    // along together sweep apart, whatever their speed.
    const double                      sweep = 3 * margin;
    const unsigned int                n     = mesh.n_triangles();
    std::vector<TriangleBox>          boxes(n);
    std::vector<dealii::Tensor<1, 3>> normal(n);
    centre.resize(n);
    radius.assign(n, 0.);
    for (unsigned int t = 0; t < n; ++t)
      {
        const auto &v = mesh.triangles[t];
        centre[t]     = (mesh.vertices[v[0]] + mesh.vertices[v[1]] + mesh.vertices[v[2]]) / 3.;
        for (const unsigned int k : v)
          radius[t] = std::max(radius[t], centre[t].distance(mesh.vertices[k]));
        normal[t] = dealii::cross_product_3d(mesh.vertices[v[1]] - mesh.vertices[v[0]],
                                             mesh.vertices[v[2]] - mesh.vertices[v[0]]);
        if (normal[t].norm() > 0)
          normal[t] /= normal[t].norm();
        for (unsigned int d = 0; d < 3; ++d)
          {
            double lo = mesh.vertices[v[0]][d], hi = lo;
            for (const unsigned int k : v)
              for (const double x : {mesh.vertices[k][d], mesh.vertices[k][d] + sweep * move[k][d]})
                {
                  lo = std::min(lo, x);
                  hi = std::max(hi, x);
                }
            boxes[t].lo[d] = rounded_down(lo);
            boxes[t].hi[d] = -rounded_down(-hi);
          }
        boxes[t].triangle = t;
      }
    // Kept where the pair's relative moves, times the margin, could close
    // a third of the distance of their bounding spheres; of one film, a
    // smooth film's neighbours are no risk: only folds.
    const auto found = [&](const TriangleBox &p, const TriangleBox &q) {
      const unsigned int t = p.triangle, s = q.triangle;
      if (film(t) == film(s))
        {
          if (normal[t] * normal[s] > 0.5)
            return;
          unsigned int shared = 0;
          for (const unsigned int v : mesh.triangles[t])
            for (const unsigned int w : mesh.triangles[s])
              shared += v == w;
          if (shared >= 2)
            return;
        }
      const double apart   = centre[t].distance(centre[s]) - radius[t] - radius[s];
      double       closing = 0;
      for (const unsigned int i : mesh.triangles[t])
        for (const unsigned int j : mesh.triangles[s])
          closing = std::max(closing, (move[i] - move[j]).norm_square());
      if (sweep * std::sqrt(closing) > apart)
        pairs.push_back({{std::min(t, s), std::max(t, s)}});
    };
    CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), found, std::ptrdiff_t(1000));
    gap.assign(pairs.size(), std::numeric_limits<double>::quiet_NaN());
  }

  std::vector<double> FilmClearance::clearance(const std::vector<dealii::Tensor<1, 3>> &move)
  {
    std::vector<double> out(mesh.n_vertices(), std::numeric_limits<double>::infinity());
    const auto          has = [](const std::array<unsigned int, 3> &t, unsigned int v) {
      return t[0] == v || t[1] == v || t[2] == v;
    };
    for (unsigned int k = 0; k < pairs.size(); ++k)
      {
        const auto [t, s] = pairs[k];
        const auto &a = mesh.triangles[t], &b = mesh.triangles[s];
        double      closing = 0;
        for (const unsigned int i : a)
          for (const unsigned int j : b)
            closing = std::max(closing, (move[i] - move[j]).norm_square());
        closing = std::sqrt(closing);
        if (!(3 * closing > centre[t].distance(centre[s]) - radius[t] - radius[s]))
          continue;
        if (std::isnan(gap[k]))
          {
            // The least distance between the features they do not share
            // (all of them for disjoint triangles: the triangles' distance).
            const Corners       ca = corners(mesh, t), cb = corners(mesh, s);
            const ExactTriangle ta = exact_triangle(ca), tb = exact_triangle(cb);
            double              g  = std::numeric_limits<double>::infinity();
            for (unsigned int m = 0; m < 3; ++m)
              {
                if (!has(b, a[m]))
                  g = std::min(g, CGAL::squared_distance(ca.p[m], tb));
                if (!has(a, b[m]))
                  g = std::min(g, CGAL::squared_distance(cb.p[m], ta));
                for (unsigned int l = 0; l < 3; ++l)
                  {
                    const unsigned int p = a[m], q = a[(m + 1) % 3], r = b[l], u = b[(l + 1) % 3];
                    if (p != r && p != u && q != r && q != u) // disjoint edges
                      g = std::min(g, CGAL::squared_distance(ExactSegment(ca.p[m], ca.p[(m + 1) % 3]),
                                                             ExactSegment(cb.p[l], cb.p[(l + 1) % 3])));
                  }
              }
            gap[k] = std::sqrt(g);
          }
        // Every vertex of both gets it: any of them moving carries part of
        // either triangle across the gap.
        if (3 * closing > gap[k])
          for (const auto *tri : {&a, &b})
            for (const unsigned int v : *tri)
              out[v] = std::min(out[v], gap[k]);
      }
    return out;
  }

  bool triangles_meet(const std::array<unsigned int, 3> &ia, const std::array<dealii::Point<3>, 3> &a,
                      const std::array<unsigned int, 3> &ib, const std::array<dealii::Point<3>, 3> &b)
  {
    Corners ca, cb;
    ca.v = ia;
    cb.v = ib;
    for (unsigned int k = 0; k < 3; ++k)
      {
        ca.p[k] = ExactPoint(a[k][0], a[k][1], a[k][2]);
        cb.p[k] = ExactPoint(b[k][0], b[k][1], b[k][2]);
      }
    if (degenerate(ca) || degenerate(cb))
      return true;
    const unsigned int n = shared_first(ca, cb);
    return meet_beyond_shared(ca, cb, TrianglePlane(ca.p[0], ca.p[1], ca.p[2]), TrianglePlane(cb.p[0], cb.p[1], cb.p[2]), n);
  }

  std::string describe_intersections(const SurfaceMesh &mesh, const std::vector<std::array<unsigned int, 2>> &pairs)
  {
    if (pairs.empty())
      return "";
    const auto [t, s]  = pairs.front();
    const Corners a    = corners(mesh, t), b = corners(mesh, s);
    const bool    flat_t = degenerate(a), flat_s = degenerate(b);

    std::string line;
    ExactPoint  where;
    if (flat_t || flat_s)
      {
        const Corners &flat = flat_t ? a : b;
        where = CGAL::centroid(flat.p[0], flat.p[1], flat.p[2]);
        line  = "triangle " + std::to_string((flat_t ? t : s) + 1) + " is degenerate (zero area; beside triangle " +
               std::to_string((flat_t ? s : t) + 1) + ")";
      }
    else
      {
        where = meeting_point(a, b);
        line  = "triangles " + std::to_string(t + 1) + " and " + std::to_string(s + 1) + " intersect";
      }
    char at[96];
    std::snprintf(at, sizeof at, " near (%.6g, %.6g, %.6g)", where.x(), where.y(), where.z());
    line += at;
    if (pairs.size() > 1)
      line += " (and " + std::to_string(pairs.size() - 1) + " more pair(s) found)";
    return line;
  }
} // namespace lamella
