#include "tools/plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace rover::tools {

namespace {

const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kGrey(150, 150, 150);
const cv::Scalar kLight(225, 225, 225);
const cv::Scalar kWhite(255, 255, 255);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

// the canvas is RGB: Scalar(r, g, b)
cv::Scalar ModeScalar(int mode) {
  const auto c = ModeColour(mode);
  return cv::Scalar(c[0], c[1], c[2]);
}

Image8 ToImage(const cv::Mat& m) {
  Image8 img;
  img.width = m.cols;
  img.height = m.rows;
  img.channels = 3;
  img.data.assign(m.data, m.data + static_cast<std::size_t>(m.total()) * 3);
  return img;
}

std::string Fmt(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

void Text(cv::Mat& m, const std::string& s, int x, int y, double scale = 0.45,
          const cv::Scalar& c = kBlack) {
  cv::putText(m, s, {x, y}, kFont, scale, c, 1, cv::LINE_AA);
}

// 1, 2 or 5 times a power of ten, about `target` long
double NiceLength(double target) {
  if (!(target > 0.0)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(target)));
  for (const double f : {5.0, 2.0, 1.0}) {
    if (f * p <= target) return f * p;
  }
  return p;
}

void Legend(cv::Mat& m, int x, int y) {
  const char* names[3] = {"efficient", "safe", "conservative"};
  for (int i = 0; i < 3; ++i) {
    cv::rectangle(m, {x, y + 18 * i - 10}, {x + 14, y + 18 * i + 2}, ModeScalar(i), cv::FILLED);
    Text(m, names[i], x + 20, y + 18 * i);
  }
}

// one time-series panel: a line of `v` against `t` in the box [x0,x1]×[y0,y1]
void LinePanel(cv::Mat& m, const std::vector<double>& t, const std::vector<double>& v,
               const std::vector<int>& mode, int x0, int y0, int x1, int y1,
               const std::string& label) {
  cv::rectangle(m, {x0, y0}, {x1, y1}, kGrey, 1);
  const double t0 = t.front(), t1 = std::max(t.back(), t.front() + 1e-9);
  double lo = *std::min_element(v.begin(), v.end());
  double hi = *std::max_element(v.begin(), v.end());
  lo = std::min(lo, 0.0);
  if (hi - lo < 1e-9) hi = lo + 1.0;
  const auto px = [&](double tt) {
    return x0 + static_cast<int>((tt - t0) / (t1 - t0) * (x1 - x0));
  };
  const auto py = [&](double vv) {
    return y1 - static_cast<int>((vv - lo) / (hi - lo) * (y1 - y0));
  };
  if (lo < 0.0) cv::line(m, {x0, py(0.0)}, {x1, py(0.0)}, kLight, 1);
  for (std::size_t i = 1; i < t.size(); ++i) {
    cv::line(m, {px(t[i - 1]), py(v[i - 1])}, {px(t[i]), py(v[i])}, ModeScalar(mode[i - 1]), 2,
             cv::LINE_AA);
  }
  Text(m, label, x0 + 6, y0 + 16);
  Text(m, Fmt(hi, 2), x0 - 55, y0 + 12, 0.4);
  Text(m, Fmt(lo, 2), x0 - 55, y1, 0.4);
}

}  // namespace

std::array<std::uint8_t, 3> ModeColour(int mode) {
  switch (mode) {
    case 0:
      return {40, 160, 60};
    case 1:
      return {240, 150, 20};
    case 2:
      return {210, 40, 40};
    default:
      return {140, 140, 140};
  }
}

Image8 PlotTrajectory(const Trajectory& tr, const std::string& title) {
  constexpr int kW = 800, kH = 800, kMargin = 60;
  cv::Mat m(kH, kW, CV_8UC3, kWhite);
  const auto [xmin_it, xmax_it] = std::minmax_element(tr.x_m.begin(), tr.x_m.end());
  const auto [ymin_it, ymax_it] = std::minmax_element(tr.y_m.begin(), tr.y_m.end());
  const double extent = std::max({*xmax_it - *xmin_it, *ymax_it - *ymin_it, 1.0});
  const double cx = 0.5 * (*xmin_it + *xmax_it), cy = 0.5 * (*ymin_it + *ymax_it);
  const double px_per_m = (kW - 2 * kMargin) / (1.1 * extent);
  // world → pixel, y up, equal scales
  const auto P = [&](double x, double y) {
    return cv::Point(static_cast<int>(kW / 2 + (x - cx) * px_per_m),
                     static_cast<int>(kH / 2 - (y - cy) * px_per_m));
  };
  // a light 1-2-5 grid
  const double grid_m = NiceLength(extent / 5.0);
  for (double g = std::floor((cx - extent) / grid_m) * grid_m; g <= cx + extent; g += grid_m) {
    cv::line(m, P(g, cy - extent), P(g, cy + extent), kLight, 1);
  }
  for (double g = std::floor((cy - extent) / grid_m) * grid_m; g <= cy + extent; g += grid_m) {
    cv::line(m, P(cx - extent, g), P(cx + extent, g), kLight, 1);
  }
  for (std::size_t i = 1; i < tr.x_m.size(); ++i) {
    cv::line(m, P(tr.x_m[i - 1], tr.y_m[i - 1]), P(tr.x_m[i], tr.y_m[i]),
             ModeScalar(tr.mode[i - 1]), 3, cv::LINE_AA);
  }
  cv::circle(m, P(tr.x_m.front(), tr.y_m.front()), 7, kBlack, 2, cv::LINE_AA);
  const cv::Point end = P(tr.x_m.back(), tr.y_m.back());
  cv::rectangle(m, end - cv::Point(6, 6), end + cv::Point(6, 6), kBlack, 2);
  // title, legend, scale bar
  m(cv::Rect(0, 0, kW, 30)).setTo(kWhite);
  Text(m, title, 10, 20, 0.55);
  Legend(m, 12, 50);
  Text(m, "o start   [] end   grid " + Fmt(grid_m, grid_m < 1 ? 1 : 0) + " m", 12, 110, 0.4);
  const double bar_m = NiceLength(extent / 4.0);
  const int bar_px = static_cast<int>(bar_m * px_per_m);
  cv::rectangle(m, {kW - 30 - bar_px - 10, kH - 50}, {kW - 20, kH - 12}, kWhite, cv::FILLED);
  cv::line(m, {kW - 30 - bar_px, kH - 20}, {kW - 30, kH - 20}, kBlack, 3);
  Text(m, Fmt(bar_m, bar_m < 1 ? 1 : 0) + " m", kW - 30 - bar_px, kH - 28);
  return ToImage(m);
}

Image8 PlotTimeSeries(const Trajectory& tr, const std::string& title) {
  constexpr int kW = 1000, kH = 640, kLeft = 70, kRight = 170;
  cv::Mat m(kH, kW, CV_8UC3, kWhite);
  Text(m, title, 10, 22, 0.55);
  LinePanel(m, tr.t_s, tr.speed_mps, tr.mode, kLeft, 40, kW - kRight, 250, "speed (m/s)");
  LinePanel(m, tr.t_s, tr.power_w, tr.mode, kLeft, 270, kW - kRight, 480, "power (W)");
  // the mode as a band
  const double t0 = tr.t_s.front(), t1 = std::max(tr.t_s.back(), t0 + 1e-9);
  const auto px = [&](double t) {
    return kLeft + static_cast<int>((t - t0) / (t1 - t0) * (kW - kRight - kLeft));
  };
  for (std::size_t i = 0; i + 1 < tr.t_s.size(); ++i) {
    cv::rectangle(m, {px(tr.t_s[i]), 500}, {std::max(px(tr.t_s[i + 1]), px(tr.t_s[i]) + 1), 560},
                  ModeScalar(tr.mode[i]), cv::FILLED);
  }
  cv::rectangle(m, {kLeft, 500}, {kW - kRight, 560}, kGrey, 1);
  Text(m, "mode", 20, 535);
  // time axis
  const double tick = NiceLength((t1 - t0) / 5.0);
  for (double t = 0.0; t <= t1 - t0 + 1e-9; t += tick) {
    const int x = px(t0 + t);
    cv::line(m, {x, 560}, {x, 566}, kBlack, 1);
    Text(m, Fmt(t0 + t, 0), x - 10, 584, 0.4);
  }
  Text(m, "time (s)", (kW - kRight) / 2, 610);
  Legend(m, kW - kRight + 20, 60);
  return ToImage(m);
}

Image8 PlotModeBars(const std::vector<BarGroup>& groups, const std::string& title) {
  constexpr int kPanelW = 380, kH = 460, kTop = 60, kBottom = 380;
  const int n_groups = std::max<int>(1, static_cast<int>(groups.size()));
  const int w = 3 * kPanelW + 40;
  cv::Mat m(kH, w, CV_8UC3, kWhite);
  Text(m, title, 10, 22, 0.55);
  const char* panel_names[3] = {"time (s)", "distance (m)", "energy (Wh)"};
  for (int p = 0; p < 3; ++p) {
    const auto value = [p](const ModeSplit& s) {
      return p == 0 ? s.time_s : p == 1 ? s.distance_m : s.energy_wh;
    };
    double top = 1e-9;
    for (const auto& g : groups) {
      const double stacked =
          value(g.means.efficient) + value(g.means.safe) + value(g.means.conservative);
      top = std::max({top, stacked, value(g.means.total)});
    }
    const int x0 = 40 + p * kPanelW + 30, x1 = 40 + (p + 1) * kPanelW - 20;
    cv::line(m, {x0, kBottom}, {x1, kBottom}, kBlack, 1);
    Text(m, panel_names[p], x0, kTop - 15, 0.5);
    const int slot = (x1 - x0) / n_groups;
    const auto py = [&](double v) {
      return kBottom - static_cast<int>(v / top * (kBottom - kTop));
    };
    for (int i = 0; i < static_cast<int>(groups.size()); ++i) {
      const auto& g = groups[static_cast<std::size_t>(i)];
      const int bx0 = x0 + i * slot + slot / 6, bx1 = x0 + (i + 1) * slot - slot / 6;
      double base = 0.0;
      const ModeSplit* parts[3] = {&g.means.efficient, &g.means.safe, &g.means.conservative};
      for (int k = 0; k < 3; ++k) {
        const double v = value(*parts[k]);
        if (v <= 0.0) continue;
        cv::rectangle(m, {bx0, py(base + v)}, {bx1, py(base)}, ModeScalar(k), cv::FILLED);
        base += v;
      }
      // the run total (it includes time before the first mode, if any) as a black tick
      const int yt = py(value(g.means.total));
      cv::line(m, {bx0 - 4, yt}, {bx1 + 4, yt}, kBlack, 2);
      Text(m, Fmt(value(g.means.total), p == 2 ? 2 : 0), bx0, yt - 6, 0.4);
      Text(m, g.label, bx0, kBottom + 18, 0.4);
    }
  }
  Legend(m, 40, kH - 40);
  Text(m, "bars: mean per run, stacked by mode; black tick: run total", 220, kH - 22, 0.45);
  return ToImage(m);
}

}  // namespace rover::tools
