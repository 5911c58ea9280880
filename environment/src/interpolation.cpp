#include "shoal/environment/interpolation.hpp"

#include <cmath>

namespace shoal::environment {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// The weight of a span's upper bound. The grid and a cell both call this with
// the same (lo, hi, inv_width), which is what makes them bit-identical.
inline double Weight(double x, double lo, double hi, double inv_width) {
  if (inv_width == 0.0) return 0.0;  // degenerate span: lower bound only
  if (x >= hi) return 1.0;           // exact at the upper grid point
  const double w = (x - lo) * inv_width;
  if (w < 0.0) return 0.0;
  return w < 1.0 ? w : 1.0;
}

inline void SpatialWeights(double wd, double wla, double wlo, double (&w)[Cell::kCorners]) {
  for (int c = 0; c < Cell::kCorners; ++c) {
    const double a = (c & 4) ? wd : 1.0 - wd;
    const double b = (c & 2) ? wla : 1.0 - wla;
    const double d = (c & 1) ? wlo : 1.0 - wlo;
    w[c] = a * b * d;
  }
}

// Inputs of the kernel: corner pointers (each to variable 0 of a corner) and weights.
struct Stencil {
  const double* corner[Cell::kSlices][Cell::kCorners];
  double w[Cell::kCorners];
  double wt{0.0};
};

inline void SliceSum(const double* const (&p)[Cell::kCorners], const double (&w)[Cell::kCorners], int vb, int ve,
                     double* s) {
  for (int v = vb; v < ve; ++v) s[v - vb] = w[0] * p[0][v];
  for (int c = 1; c < Cell::kCorners; ++c) {
    for (int v = vb; v < ve; ++v) s[v - vb] += w[c] * p[c][v];
  }
}

// Renormalised sum over valid weighted corners of one slice (NaN policy).
inline double SliceSumValid(const double* const (&p)[Cell::kCorners], const double (&w)[Cell::kCorners], int v,
                            std::uint32_t* flags) {
  double num = 0.0;
  double den = 0.0;
  bool dropped = false;
  for (int c = 0; c < Cell::kCorners; ++c) {
    if (w[c] == 0.0) continue;
    const double x = p[c][v];
    if (std::isnan(x)) {
      dropped = true;
      continue;
    }
    num += w[c] * x;
    den += w[c];
  }
  if (den == 0.0) return kNaN;
  if (!dropped) return num;  // sum of weights is 1 up to rounding: keep the plain sum
  *flags |= kPartialCorners;
  return num / den;
}

std::uint32_t BlendSlow(const Stencil& st, int vb, int ve, double* out) {
  std::uint32_t flags = 0;
  const bool use0 = st.wt != 1.0;
  const bool use1 = st.wt != 0.0;
  for (int v = vb; v < ve; ++v) {
    const double a = use0 ? SliceSumValid(st.corner[0], st.w, v, &flags) : kNaN;
    const double b = use1 ? SliceSumValid(st.corner[1], st.w, v, &flags) : kNaN;
    double r;
    if (use0 && use1) {
      if (std::isnan(a) || std::isnan(b)) {
        if (!std::isnan(a) || !std::isnan(b)) flags |= kPartialCorners;
        r = std::isnan(a) ? b : a;
      } else {
        r = (1.0 - st.wt) * a + st.wt * b;
      }
    } else {
      r = use0 ? a : b;
    }
    if (std::isnan(r)) flags |= kNoData;
    out[v - vb] = r;
  }
  return flags;
}

// The one interpolation kernel. out[v - vb] for variables [vb, ve).
inline std::uint32_t Blend(const Stencil& st, int vb, int ve, double* out) {
  const bool use0 = st.wt != 1.0;
  const bool use1 = st.wt != 0.0;
  double s0[kMaxVariables];
  double s1[kMaxVariables];
  const int n = ve - vb;
  if (use0) SliceSum(st.corner[0], st.w, vb, ve, s0);
  if (use1) SliceSum(st.corner[1], st.w, vb, ve, s1);
  bool any_nan = false;
  if (use0 && use1) {
    for (int i = 0; i < n; ++i) out[i] = (1.0 - st.wt) * s0[i] + st.wt * s1[i];
  } else {
    const double* s = use0 ? s0 : s1;
    for (int i = 0; i < n; ++i) out[i] = s[i];
  }
  for (int i = 0; i < n; ++i) any_nan |= std::isnan(out[i]);
  return any_nan ? BlendSlow(st, vb, ve, out) : 0u;
}

// Cell of one axis: indices and span.
struct AxisHit {
  std::uint32_t i0{0};
  std::uint32_t i1{0};
  double lo{0.0};
  double hi{0.0};
  double inv{0.0};
};

inline AxisHit Degenerate(const Axis& a, std::uint32_t i) { return {i, i, a[i], a[i], 0.0}; }
inline AxisHit CellHit(const Axis& a, std::uint32_t i) { return {i, i + 1, a[i], a[i + 1], a.inv_width(i)}; }

// Spatial axis: false if outside (a single-level axis is never outside).
template <bool kHint>
inline bool LocateSpace(const Axis& a, double x, std::uint32_t* hint, AxisHit* h) {
  if (a.size() == 1) {
    *h = Degenerate(a, 0);
    return true;
  }
  if (!a.Inside(x)) return false;
  std::uint32_t i;
  if (kHint && a.InCell(x, *hint)) {
    i = *hint;
  } else {
    i = a.FindCell(x);
    if (kHint) *hint = i;
  }
  *h = CellHit(a, i);
  return true;
}

// Time axis: held outside the range. Returns the time flags.
template <bool kHint>
inline std::uint32_t LocateTime(const Axis& a, double t, std::uint32_t* hint, AxisHit* h) {
  const auto last = static_cast<std::uint32_t>(a.size() - 1);
  if (t < a.front()) {
    *h = Degenerate(a, 0);
    return kTimeBeforeData;
  }
  if (t > a.back()) {
    *h = Degenerate(a, last);
    return kTimeAfterData;
  }
  if (a.size() == 1) {
    *h = Degenerate(a, 0);
    return 0;
  }
  std::uint32_t i;
  if (kHint && a.InCell(t, *hint)) {
    i = *hint;
  } else {
    i = a.FindCell(t);
    if (kHint) *hint = i;
  }
  *h = CellHit(a, i);
  return 0;
}

struct Located {
  bool outside{false};
  std::uint32_t flags{0};
  AxisHit hit[4];  // time, depth, lat, lon
};

template <bool kHint>
inline Located Locate(const Grid& g, const Position& p, double t_s, std::uint32_t* hints) {
  Located l;
  if (std::isnan(t_s)) {
    l.outside = true;
    l.flags = kOutsideGrid;
    return l;
  }
  l.flags = LocateTime<kHint>(g.time_s(), t_s, &hints[0], &l.hit[0]);
  const bool inside = LocateSpace<kHint>(g.depth_m(), p.depth_m, &hints[1], &l.hit[1]) &&
                      LocateSpace<kHint>(g.lat_deg(), p.lat_deg, &hints[2], &l.hit[2]) &&
                      LocateSpace<kHint>(g.lon_deg(), p.lon_deg, &hints[3], &l.hit[3]);
  if (!inside) {
    l.outside = true;
    l.flags |= kOutsideGrid;
  }
  return l;
}

inline void FillWeights(const Located& l, const Position& p, double t_s, Stencil* st) {
  const AxisHit* h = l.hit;
  st->wt = Weight(t_s, h[0].lo, h[0].hi, h[0].inv);
  SpatialWeights(Weight(p.depth_m, h[1].lo, h[1].hi, h[1].inv), Weight(p.lat_deg, h[2].lo, h[2].hi, h[2].inv),
                 Weight(p.lon_deg, h[3].lo, h[3].hi, h[3].inv), st->w);
}

inline void GridCorners(const Grid& g, const Located& l, Stencil* st) {
  const AxisHit* h = l.hit;
  const std::size_t nv = static_cast<std::size_t>(g.num_variables());
  const std::size_t nlo = g.lon_deg().size();
  const std::size_t nla = g.lat_deg().size();
  const std::size_t dd = (h[1].i1 - h[1].i0) * nla * nlo * nv;
  const std::size_t dla = (h[2].i1 - h[2].i0) * nlo * nv;
  const std::size_t dlo = (h[3].i1 - h[3].i0) * nv;
  for (int s = 0; s < Cell::kSlices; ++s) {
    const double* base = g.data() + g.Offset(s == 0 ? h[0].i0 : h[0].i1, h[1].i0, h[2].i0, h[3].i0);
    for (int c = 0; c < Cell::kCorners; ++c) {
      st->corner[s][c] = base + ((c & 4) ? dd : 0) + ((c & 2) ? dla : 0) + ((c & 1) ? dlo : 0);
    }
  }
}

inline Sample OutsideSample(int nv, std::uint32_t flags) {
  Sample s;
  s.num_variables = nv;
  s.flags = flags;
  s.values.fill(kNaN);
  return s;
}

template <bool kHint>
Sample InterpolateAll(const Grid& g, const Position& p, double t_s, std::uint32_t* hints) {
  const Located l = Locate<kHint>(g, p, t_s, hints);
  if (l.outside) return OutsideSample(g.num_variables(), l.flags);
  Stencil st;
  FillWeights(l, p, t_s, &st);
  GridCorners(g, l, &st);
  Sample s;
  s.num_variables = g.num_variables();
  s.flags = l.flags | Blend(st, 0, s.num_variables, s.values.data());
  for (int v = s.num_variables; v < kMaxVariables; ++v) s.values[static_cast<std::size_t>(v)] = kNaN;
  return s;
}

template <bool kHint>
double InterpolateOne(const Grid& g, const Position& p, double t_s, int var, std::uint32_t* hints) {
  if (var < 0 || var >= g.num_variables()) return kNaN;
  const Located l = Locate<kHint>(g, p, t_s, hints);
  if (l.outside) return kNaN;
  Stencil st;
  FillWeights(l, p, t_s, &st);
  GridCorners(g, l, &st);
  double out;
  Blend(st, var, var + 1, &out);
  return out;
}

CellSpan SpanOf(const AxisHit& h, double contain_lo, double contain_hi) {
  return {h.lo, h.hi, h.inv, contain_lo, contain_hi};
}

// Span of a spatial axis for a cell, also for a coordinate outside the grid.
CellSpan SpatialSpan(const Axis& a, double x, bool* outside) {
  if (a.size() == 1) return SpanOf(Degenerate(a, 0), -kInf, kInf);
  if (x < a.front()) {
    *outside = true;
    return SpanOf(Degenerate(a, 0), -kInf, std::nextafter(a.front(), -kInf));
  }
  if (x > a.back()) {
    *outside = true;
    return SpanOf(Degenerate(a, static_cast<std::uint32_t>(a.size() - 1)), std::nextafter(a.back(), kInf), kInf);
  }
  if (std::isnan(x)) {
    *outside = true;
    return SpanOf(Degenerate(a, 0), kNaN, kNaN);  // contains nothing
  }
  const AxisHit h = CellHit(a, a.FindCell(x));
  return SpanOf(h, h.lo, h.hi);
}

CellSpan TimeSpan(const Axis& a, const AxisHit& h) {
  const double lo = h.i0 == 0 ? -kInf : h.lo;
  const double hi = h.i1 + 1 == a.size() ? kInf : h.hi;
  if (h.i0 != h.i1) return SpanOf(h, h.lo, h.hi);
  return SpanOf(h, lo, hi);  // held or single slice: open towards the held side
}

}  // namespace

Position FromGeodetic(const world::Geodetic& g) { return {g.lat_deg, g.lon_deg, -g.height_m}; }

Position FromNed(const world::LocalFrame& frame, const Eigen::Vector3d& p_ned_m) {
  return FromGeodetic(frame.ToGeodetic(p_ned_m));
}

Sample Interpolate(const Grid& grid, const Position& p, double t_s) {
  return InterpolateAll<false>(grid, p, t_s, nullptr);
}

double Interpolate(const Grid& grid, const Position& p, double t_s, int var) {
  return InterpolateOne<false>(grid, p, t_s, var, nullptr);
}

Sample Sampler::At(const Position& p, double t_s) { return InterpolateAll<true>(*grid_, p, t_s, hint_.data()); }

double Sampler::At(const Position& p, double t_s, int var) {
  return InterpolateOne<true>(*grid_, p, t_s, var, hint_.data());
}

Cell ExtractCell(const Grid& grid, const Position& p, double t_s) {
  Cell cell;
  cell.num_variables = grid.num_variables();
  cell.values.fill(kNaN);
  const double t = std::isnan(t_s) ? grid.time_s().front() : t_s;
  AxisHit th;
  LocateTime<false>(grid.time_s(), t, nullptr, &th);
  cell.time_s = TimeSpan(grid.time_s(), th);
  if (std::isnan(t_s)) cell.time_s.contain_lo = cell.time_s.contain_hi = kNaN;
  // Which held-time flags this cell can produce (InterpolateCell checks t).
  if (th.i0 == th.i1 && th.i0 == 0) cell.flags |= kTimeBeforeData;
  if (th.i0 == th.i1 && th.i1 + 1 == grid.time_s().size()) cell.flags |= kTimeAfterData;

  bool outside = std::isnan(t_s);
  cell.depth_m = SpatialSpan(grid.depth_m(), p.depth_m, &outside);
  cell.lat_deg = SpatialSpan(grid.lat_deg(), p.lat_deg, &outside);
  cell.lon_deg = SpatialSpan(grid.lon_deg(), p.lon_deg, &outside);
  if (outside) {
    cell.flags |= kOutsideGrid;
    return cell;
  }
  std::uint32_t hints[4] = {0, 0, 0, 0};
  const Located l = Locate<false>(grid, p, t, hints);
  Stencil st;
  GridCorners(grid, l, &st);
  const auto nv = static_cast<std::size_t>(cell.num_variables);
  for (int s = 0; s < Cell::kSlices; ++s) {
    for (int c = 0; c < Cell::kCorners; ++c) {
      double* dst = cell.values.data() + static_cast<std::size_t>(s * Cell::kCorners + c) * nv;
      for (std::size_t v = 0; v < nv; ++v) dst[v] = st.corner[s][c][v];
    }
  }
  return cell;
}

Sample InterpolateCell(const Cell& cell, const Position& p, double t_s) {
  std::uint32_t time_flags = 0;
  if ((cell.flags & kTimeBeforeData) && t_s < cell.time_s.lo) time_flags |= kTimeBeforeData;
  if ((cell.flags & kTimeAfterData) && t_s > cell.time_s.hi) time_flags |= kTimeAfterData;
  if ((cell.flags & kOutsideGrid) || std::isnan(t_s)) {
    return OutsideSample(cell.num_variables, kOutsideGrid | (std::isnan(t_s) ? 0u : time_flags));
  }
  Located l;
  const CellSpan* spans[4] = {&cell.time_s, &cell.depth_m, &cell.lat_deg, &cell.lon_deg};
  for (int a = 0; a < 4; ++a) l.hit[a] = {0, 0, spans[a]->lo, spans[a]->hi, spans[a]->inv_width};
  Stencil st;
  FillWeights(l, p, t_s, &st);
  const auto nv = static_cast<std::size_t>(cell.num_variables);
  for (int s = 0; s < Cell::kSlices; ++s) {
    for (int c = 0; c < Cell::kCorners; ++c) {
      st.corner[s][c] = cell.values.data() + static_cast<std::size_t>(s * Cell::kCorners + c) * nv;
    }
  }
  Sample out;
  out.num_variables = cell.num_variables;
  out.flags = time_flags | Blend(st, 0, out.num_variables, out.values.data());
  for (int v = out.num_variables; v < kMaxVariables; ++v) out.values[static_cast<std::size_t>(v)] = kNaN;
  return out;
}

}  // namespace shoal::environment
