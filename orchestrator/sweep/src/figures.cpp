#include "shoal/sweep/figures.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>

#include "shoal/plot/plot.hpp"
#include "shoal/plot/png.hpp"
#include "shoal/sweep/stats.hpp"

namespace shoal::sweep {
namespace {

// A file-name-safe form of a column name.
std::string Slug(const std::string& s) {
  std::string o;
  for (char c : s) o += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return o;
}

struct Rate {
  double rate{NAN}, lo{0}, hi{0};
};
Rate RateOf(long k, long n) {
  Rate r;
  if (n == 0) return r;
  r.rate = static_cast<double>(k) / static_cast<double>(n);
  const auto [lo, hi] = WilsonInterval(k, n);
  r.lo = r.rate - lo;
  r.hi = hi - r.rate;
  return r;
}

// The x position of value v of parameter q: its number, or its index for words.
double XOf(const Parameter& q, std::size_t v) {
  return q.numeric ? std::strtod(q.values[v].c_str(), nullptr) : static_cast<double>(v);
}

void SuccessFigure(const Plan& p, const std::vector<RunRecord>& runs, std::size_t k, const std::string& path) {
  const Parameter& q = p.parameters[k];
  plot::Figure f(1100, 700, p.name + ": success rate against " + q.name);
  f.SetSubtitle(std::to_string(runs.size()) + " runs, " + std::to_string(p.seeds) +
                " seeds per cell; bars: Wilson 95 % interval");
  plot::Axes& a = f.AddAxes({0.0, 0.0, 1.0, 1.0});
  a.SetXLabel(q.name);
  a.SetYLabel("success rate");
  a.SetYRange(-0.05, 1.05);
  if (!q.numeric) {
    std::vector<plot::Tick> ticks;
    for (std::size_t v = 0; v < q.values.size(); ++v) ticks.push_back({static_cast<double>(v), q.values[v]});
    a.SetXTicks(ticks);
    a.SetXRange(-0.5, static_cast<double>(q.values.size()) - 0.5);
  }
  // With exactly two parameters, a line per value of the other one (up to
  // 8 lines); else pooled over the others.
  const bool split = p.parameters.size() == 2 && p.parameters[1 - k].values.size() <= 8;
  const std::size_t lines = split ? p.parameters[1 - k].values.size() : 1;
  for (std::size_t l = 0; l < lines; ++l) {
    std::vector<double> x, y, lo, hi;
    for (std::size_t v = 0; v < q.values.size(); ++v) {
      long n = 0, s = 0;
      for (const auto& r : runs) {
        const auto cv = p.CellValues(r.cell);
        if (static_cast<std::size_t>(cv[k]) != v) continue;
        if (split && static_cast<std::size_t>(cv[1 - k]) != l) continue;
        ++n;
        s += r.success;
      }
      const Rate rt = RateOf(s, n);
      if (n == 0) continue;
      // Lines side by side: a small offset so the error bars do not overlap.
      double dx = 0;
      if (lines > 1) {
        const double span = q.numeric && q.values.size() > 1
                                ? std::abs(XOf(q, q.values.size() - 1) - XOf(q, 0)) / static_cast<double>(q.values.size() - 1)
                                : 1.0;
        dx = (static_cast<double>(l) - 0.5 * static_cast<double>(lines - 1)) * 0.04 * span;
      }
      x.push_back(XOf(q, v) + dx);
      y.push_back(rt.rate);
      lo.push_back(rt.lo);
      hi.push_back(rt.hi);
    }
    const plot::Color c = plot::Palette(static_cast<int>(l));
    const std::string label = split ? p.parameters[1 - k].name + " = " + p.parameters[1 - k].values[l] : "";
    a.Line(x, y, {c, 2.0, plot::Marker::kNone}, "");
    a.ErrorBar(x, y, lo, hi, {c, 2.0, plot::Marker::kCircle, 5.0}, label);
  }
  a.SetLegend(split ? plot::Axes::LegendAt::kOutsideRight : plot::Axes::LegendAt::kNone);
  plot::WritePng(path, f.Render());
}

void MetricsFigure(const Plan& p, const std::vector<RunRecord>& runs, const std::string& path) {
  // Only the metrics with a value in some run.
  std::vector<std::size_t> shown;
  for (std::size_t m = 0; m < p.metrics.size(); ++m) {
    for (const auto& r : runs) {
      if (!r.metrics[m].empty()) {
        shown.push_back(m);
        break;
      }
    }
  }
  if (shown.empty()) return;
  const int cols = shown.size() > 4 ? 3 : static_cast<int>(std::min<std::size_t>(shown.size(), 2));
  const int rows = static_cast<int>((shown.size() + static_cast<std::size_t>(cols) - 1) / static_cast<std::size_t>(cols));
  plot::Figure f(450 * cols + 100, 330 * rows + 60, p.name + ": metric distributions over " +
                                                        std::to_string(runs.size()) + " runs");
  for (std::size_t i = 0; i < shown.size(); ++i) {
    const std::size_t m = shown[i];
    const double c0 = static_cast<double>(i % static_cast<std::size_t>(cols)) / cols;
    const double r0 = static_cast<double>(i / static_cast<std::size_t>(cols)) / rows;
    plot::Axes& a = f.AddAxes({c0, r0, c0 + 1.0 / cols, r0 + 1.0 / rows});
    std::vector<double> v;
    for (const auto& r : runs) {
      if (!r.metrics[m].empty()) v.push_back(std::strtod(r.metrics[m].c_str(), nullptr));
    }
    a.SetTitle(p.metrics[m].name + " (" + std::to_string(v.size()) + " runs)");
    a.SetYLabel("runs");
    a.Histogram(v, 20, {plot::Palette(static_cast<int>(i)), 1.0});
    a.SetLegend(plot::Axes::LegendAt::kNone);
  }
  plot::WritePng(path, f.Render());
}

}  // namespace

std::vector<std::string> WriteCampaignFigures(const Plan& p, const std::vector<RunRecord>& runs, const std::string& dir) {
  std::vector<std::string> out;
  if (runs.empty()) return out;
  for (std::size_t k = 0; k < p.parameters.size(); ++k) {
    const std::string name = "success_vs_" + Slug(p.parameters[k].name) + ".png";
    SuccessFigure(p, runs, k, dir + "/" + name);
    out.push_back(name);
  }
  MetricsFigure(p, runs, dir + "/metrics.png");
  out.push_back("metrics.png");
  return out;
}

}  // namespace shoal::sweep
