// `rover terrain preview SCENE|DIR --out FILE.png`: the overview image of a terrain.
#include "tools/terrain_preview.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "tools/atomic_file.h"
#include "tools/cli.h"
#include "tools/scene_loader.h"
#include "tools/terrain_commands.h"

namespace rover::tools {
namespace {

// colours are RGB (the canvas is handed to WriteImage as RGB bytes)
const cv::Scalar kRock{24, 20, 18};
const cv::Scalar kCrater{255, 214, 10};
const cv::Scalar kPit{0, 229, 255};
const cv::Scalar kCrack{255, 64, 200};
const cv::Scalar kStart{40, 220, 70};
const cv::Scalar kGoal{255, 50, 40};
const cv::Scalar kWaypoint{255, 255, 255};
const cv::Scalar kSurvey{90, 150, 255};
const cv::Scalar kText{235, 235, 235};
const cv::Scalar kBackground{32, 32, 36};
const cv::Scalar kBlack{0, 0, 0};
const cv::Scalar kWhite{255, 255, 255};

cv::Scalar ClassColour(sim::GroundClass c) {
  switch (c) {
    case sim::GroundClass::kFlat:
      return {60, 230, 110};
    case sim::GroundClass::kRocky:
      return {255, 165, 30};
    case sim::GroundClass::kChallenging:
      return {255, 60, 60};
  }
  return kWhite;
}

constexpr int kShift = 4;  // fixed-point bits for sub-pixel drawing
constexpr double kFixed = 1 << kShift;
constexpr double kPi = 3.14159265358979323846;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

// scene metres ↔ canvas pixels (north up)
struct MapFrame {
  double px_per_m{1.0};
  int x0{0}, y0{0};  // canvas position of the map's upper-left corner
  int width{0}, height{0};
  double size_y_m{0.0};

  cv::Point2d ToPx(const Eigen::Vector2d& p) const {
    return {x0 + p.x() * px_per_m, y0 + (size_y_m - p.y()) * px_per_m};
  }
  cv::Point Fixed(const Eigen::Vector2d& p) const {
    const cv::Point2d q = ToPx(p);
    return {static_cast<int>(std::lround(q.x * kFixed)),
            static_cast<int>(std::lround(q.y * kFixed))};
  }
  int Length(double metres) const {
    return static_cast<int>(std::lround(metres * px_per_m * kFixed));
  }
};

// cividis-like ramp, dark blue (low) → grey → yellow (high); readable under the hillshade and
// apart from the overlay colours
cv::Vec3f HeightTint(double t) {
  static const float stops[][3] = {
      {20, 45, 95}, {70, 85, 110}, {125, 124, 120}, {190, 175, 110}, {250, 230, 90}};
  t = std::clamp(t, 0.0, 1.0) * 4.0;
  const int i = std::min(3, static_cast<int>(t));
  const float f = static_cast<float>(t - i);
  return {stops[i][0] + f * (stops[i + 1][0] - stops[i][0]),
          stops[i][1] + f * (stops[i + 1][1] - stops[i][1]),
          stops[i][2] + f * (stops[i + 1][2] - stops[i][2])};
}

// a length with one significant digit of 1, 2 or 5 near `target`
double NiceLength(double target) {
  const double p = std::pow(10.0, std::floor(std::log10(target)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= target) return m * p;
  return p;
}

std::string Fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

void Text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.5,
          const cv::Scalar& colour = kText, int thickness = 1) {
  cv::putText(img, s, at, kFont, scale, colour, thickness, cv::LINE_AA);
}

// text on a dark translucent box, for labels over the map
void Label(cv::Mat& img, const std::string& s, cv::Point at, const cv::Scalar& colour,
           double scale = 0.5) {
  int base = 0;
  const cv::Size size = cv::getTextSize(s, kFont, scale, 1, &base);
  const cv::Rect box(at.x - 3, at.y - size.height - 4, size.width + 6, size.height + base + 6);
  const cv::Rect clipped = box & cv::Rect(0, 0, img.cols, img.rows);
  if (clipped.area() > 0) {
    cv::Mat roi = img(clipped);
    roi.convertTo(roi, -1, 0.35, 0.0);
  }
  Text(img, s, at, scale, colour);
}

void Arrow(cv::Mat& img, const cv::Point2d& p, double yaw, double length_px,
           const cv::Scalar& colour, int thickness) {
  const cv::Point2d tip = p + cv::Point2d(std::cos(yaw), -std::sin(yaw)) * length_px;
  cv::arrowedLine(img, p, tip, colour, thickness, cv::LINE_AA, 0, 0.35);
}

// relief: heights resampled to the map size, shaded by a north-west sun
struct Relief {
  cv::Mat rgb;  // CV_8UC3
  double exaggeration{1};
  double min_m{0}, max_m{0};
};

Relief ShadedRelief(const sim::TerrainModel& t, const MapFrame& f, double exaggeration) {
  // raster row 0 is the south edge; images put north on top
  cv::Mat h(t.grid.size_y, t.grid.size_x, CV_32F, const_cast<float*>(t.height_m.data()));
  cv::Mat flipped;
  cv::flip(h, flipped, 0);
  cv::Mat hm;
  const bool shrink = f.width < t.grid.size_x;
  cv::resize(flipped, hm, cv::Size(f.width, f.height), 0, 0,
             shrink ? cv::INTER_AREA : cv::INTER_LINEAR);

  Relief r;
  double lo = 0, hi = 0;
  cv::minMaxLoc(h, &lo, &hi);
  r.min_m = lo;
  r.max_m = hi;

  // gradients at the map's pixel size (central differences; x east, y north)
  const double d = 1.0 / f.px_per_m;
  cv::Mat gx(hm.size(), CV_32F), gy(hm.size(), CV_32F);
  for (int v = 0; v < hm.rows; ++v) {
    const float* up = hm.ptr<float>(std::max(v - 1, 0));
    const float* row = hm.ptr<float>(v);
    const float* down = hm.ptr<float>(std::min(v + 1, hm.rows - 1));
    const double dv = (std::min(v + 1, hm.rows - 1) - std::max(v - 1, 0)) * d;
    float* ox = gx.ptr<float>(v);
    float* oy = gy.ptr<float>(v);
    for (int u = 0; u < hm.cols; ++u) {
      const int ul = std::max(u - 1, 0), ur = std::min(u + 1, hm.cols - 1);
      ox[u] = ur > ul ? static_cast<float>((row[ur] - row[ul]) / ((ur - ul) * d)) : 0.0f;
      oy[u] = dv > 0 ? static_cast<float>((up[u] - down[u]) / dv) : 0.0f;  // north = up
    }
  }

  // automatic exaggeration: the 90th-percentile slope shown as about 30°
  if (exaggeration <= 0.0) {
    cv::Mat g;
    cv::magnitude(gx, gy, g);
    std::vector<float> slopes(g.begin<float>(), g.end<float>());
    const auto k = slopes.begin() + static_cast<std::ptrdiff_t>(0.9 * (slopes.size() - 1));
    std::nth_element(slopes.begin(), k, slopes.end());
    const double g90 = *k;
    exaggeration = g90 > 1e-9 ? std::tan(30.0 * kPi / 180.0) / g90 : 20.0;
    exaggeration = std::clamp(exaggeration, 1.0, 20.0);
    exaggeration =
        exaggeration < 3.0 ? std::round(exaggeration * 2.0) / 2.0 : std::round(exaggeration);
  }
  r.exaggeration = exaggeration;

  // sun from azimuth 315° (north-west), 45° above the horizon
  const double az = 315.0 * kPi / 180.0, alt = 45.0 * kPi / 180.0;
  const double sx = std::sin(az) * std::cos(alt), sy = std::cos(az) * std::cos(alt),
               sz = std::sin(alt);
  const double span = std::max(hi - lo, 1e-6);
  r.rgb.create(hm.size(), CV_8UC3);
  for (int v = 0; v < hm.rows; ++v) {
    const float* hr = hm.ptr<float>(v);
    const float* ax = gx.ptr<float>(v);
    const float* ay = gy.ptr<float>(v);
    cv::Vec3b* out = r.rgb.ptr<cv::Vec3b>(v);
    for (int u = 0; u < hm.cols; ++u) {
      const double nx = -exaggeration * ax[u], ny = -exaggeration * ay[u];
      const double shade =
          std::max(0.0, (nx * sx + ny * sy + sz) / std::sqrt(nx * nx + ny * ny + 1));
      const double light = 0.25 + 0.75 * shade / sz;  // flat ground keeps its tint
      const cv::Vec3f c = HeightTint((hr[u] - lo) / span);
      for (int k = 0; k < 3; ++k) out[u][k] = cv::saturate_cast<std::uint8_t>(c[k] * light);
    }
  }
  return r;
}

// a legend entry: a symbol drawn in a 22×22 box at `at` (its upper-left), then its text
using SymbolFn = void (*)(cv::Mat&, cv::Point);

struct LegendItem {
  SymbolFn symbol;
  std::string text;
};

void SymRock(cv::Mat& m, cv::Point p) {
  const std::vector<cv::Point> poly{p + cv::Point(4, 8), p + cv::Point(11, 3), p + cv::Point(19, 7),
                                    p + cv::Point(18, 17), p + cv::Point(8, 19)};
  cv::fillConvexPoly(m, poly, kRock, cv::LINE_AA);
  cv::polylines(m, poly, true, {150, 150, 150}, 1, cv::LINE_AA);
}
void SymCrater(cv::Mat& m, cv::Point p) {
  cv::circle(m, p + cv::Point(11, 11), 9, kCrater, 2, cv::LINE_AA);
}
void SymPit(cv::Mat& m, cv::Point p) {
  cv::circle(m, p + cv::Point(11, 11), 6, kPit, 2, cv::LINE_AA);
}
void SymCrack(cv::Mat& m, cv::Point p) {
  const std::vector<cv::Point> line{p + cv::Point(2, 16), p + cv::Point(9, 8),
                                    p + cv::Point(14, 13), p + cv::Point(20, 4)};
  cv::polylines(m, line, false, kCrack, 3, cv::LINE_AA);
}
void SymZone(cv::Mat& m, cv::Point p, sim::GroundClass c) {
  cv::rectangle(m, p + cv::Point(2, 4), p + cv::Point(20, 18), ClassColour(c), 2, cv::LINE_AA);
}
void SymFlat(cv::Mat& m, cv::Point p) { SymZone(m, p, sim::GroundClass::kFlat); }
void SymRocky(cv::Mat& m, cv::Point p) { SymZone(m, p, sim::GroundClass::kRocky); }
void SymChallenging(cv::Mat& m, cv::Point p) { SymZone(m, p, sim::GroundClass::kChallenging); }
void SymStart(cv::Mat& m, cv::Point p) {
  cv::circle(m, p + cv::Point(8, 11), 6, kStart, cv::FILLED, cv::LINE_AA);
  cv::circle(m, p + cv::Point(8, 11), 6, kBlack, 1, cv::LINE_AA);
  Arrow(m, p + cv::Point(8, 11), 0.0, 14, kStart, 2);
}
void SymGoal(cv::Mat& m, cv::Point p) {
  cv::circle(m, p + cv::Point(11, 11), 8, kGoal, 2, cv::LINE_AA);
  cv::circle(m, p + cv::Point(11, 11), 3, kGoal, cv::FILLED, cv::LINE_AA);
}
void SymWaypoint(cv::Mat& m, cv::Point p) {
  cv::circle(m, p + cv::Point(11, 11), 5, kWaypoint, cv::FILLED, cv::LINE_AA);
  cv::circle(m, p + cv::Point(11, 11), 5, kBlack, 1, cv::LINE_AA);
}
void SymSurvey(cv::Mat& m, cv::Point p) { Arrow(m, p + cv::Point(3, 15), 0.6, 18, kSurvey, 2); }
void SymClear(cv::Mat& m, cv::Point p) {
  for (int a = 0; a < 360; a += 40)
    cv::ellipse(m, p + cv::Point(11, 11), {9, 9}, 0, a, a + 20, kWhite, 1, cv::LINE_AA);
}

}  // namespace

Image8 RenderTerrainPreview(const sim::TerrainModel& t, const PreviewOptions& options) {
  const sim::SceneSpec& spec = t.spec;
  const double size_x_m = t.grid.size_x * t.grid.resolution_m;
  const double size_y_m = t.grid.size_y * t.grid.resolution_m;

  // map scale: the long side within [min, max] pixels, square pixels
  const int long_cells = std::max(t.grid.size_x, t.grid.size_y);
  const int long_px =
      std::clamp(long_cells, std::min(options.min_long_side_px, options.max_long_side_px),
                 options.max_long_side_px);
  MapFrame f;
  f.px_per_m = long_px / (long_cells * t.grid.resolution_m);
  f.width = std::max(1, static_cast<int>(std::lround(size_x_m * f.px_per_m)));
  f.height = std::max(1, static_cast<int>(std::lround(size_y_m * f.px_per_m)));
  f.size_y_m = size_y_m;

  // the legend entries, laid out in rows under the map
  std::vector<LegendItem> items;
  if (!t.rocks.empty()) items.push_back({SymRock, "rock footprint"});
  if (!t.craters.empty()) items.push_back({SymCrater, "crater rim"});
  if (!t.pits.empty()) items.push_back({SymPit, "pit"});
  if (!t.cracks.empty()) items.push_back({SymCrack, "crack"});
  items.push_back({SymStart, "start (heading)"});
  items.push_back({SymGoal, "goal"});
  if (!spec.waypoints_m.empty()) items.push_back({SymWaypoint, "waypoint"});
  if (!spec.survey_poses.empty()) items.push_back({SymSurvey, "survey pose"});
  items.push_back({SymClear, Fmt("clear radius %.3g m", spec.clear_radius_m)});
  const SymbolFn zone_symbol[3] = {SymFlat, SymRocky, SymChallenging};
  for (const auto& [c, name] : sim::kGroundClassNames) {
    bool used = false;
    for (const auto& z : spec.zones) used = used || z.ground_class == c;
    if (used) items.push_back({zone_symbol[static_cast<int>(c)], std::string("zone: ") + name});
  }

  constexpr int kMargin = 12, kTitleH = 40, kRowH = 30;
  const int canvas_w = std::max(f.width + 2 * kMargin, 1000);
  std::vector<cv::Point> item_at;
  int lx = kMargin, ly = 0;
  for (const auto& item : items) {
    int base = 0;
    const int w = 28 + cv::getTextSize(item.text, kFont, 0.5, 1, &base).width + 22;
    if (lx + w > canvas_w - kMargin) {
      lx = kMargin;
      ly += kRowH;
    }
    item_at.emplace_back(lx, ly);
    lx += w;
  }
  const int legend_h = ly + kRowH + 2 * kRowH + kMargin;  // symbol rows, colour bar, notes
  f.x0 = (canvas_w - f.width) / 2;
  f.y0 = kTitleH;
  cv::Mat img(kTitleH + f.height + kMargin + legend_h, canvas_w, CV_8UC3, kBackground);

  // the shaded relief
  const Relief relief = ShadedRelief(t, f, options.vertical_exaggeration);
  cv::Mat map = img(cv::Rect(f.x0, f.y0, f.width, f.height));
  relief.rgb.copyTo(map);

  // zones: a light wash of the class colour inside each rectangle
  for (const auto& z : spec.zones) {
    const cv::Point2d a = f.ToPx({z.min_m.x(), z.max_m.y()}),
                      b = f.ToPx({z.max_m.x(), z.min_m.y()});
    const cv::Rect r =
        cv::Rect(cv::Point(cvRound(a.x), cvRound(a.y)), cv::Point(cvRound(b.x), cvRound(b.y))) &
        cv::Rect(f.x0, f.y0, f.width, f.height);
    if (r.area() == 0) continue;
    cv::Mat roi = img(r);
    cv::Mat wash(roi.size(), roi.type(), ClassColour(z.ground_class));
    cv::addWeighted(roi, 0.88, wash, 0.12, 0.0, roi);
  }

  // hazards: crater rims, crack traces, pit outlines
  const int min_line = 1;
  for (const auto& c : t.craters)
    cv::circle(img, f.Fixed(c.center_m), std::max(f.Length(0.5 * c.diameter_m), 2 << kShift),
               kCrater, 2, cv::LINE_AA, kShift);
  for (const auto& c : t.cracks) {
    std::vector<cv::Point> line;
    for (const auto& p : c.polyline_m) line.push_back(f.Fixed(p));
    const int w = std::max(min_line + 1, static_cast<int>(std::lround(c.width_m * f.px_per_m)));
    cv::polylines(img, line, false, kCrack, w, cv::LINE_AA, kShift);
  }
  for (const auto& p : t.pits)
    cv::circle(img, f.Fixed(p.center_m), std::max(f.Length(0.5 * p.diameter_m), 2 << kShift), kPit,
               2, cv::LINE_AA, kShift);

  // rocks: footprints filled, at least visible as a dot when smaller than a pixel
  std::vector<cv::Point> poly;
  for (const auto& rock : t.rocks) {
    const Eigen::Rotation2Dd R(rock.yaw_rad);
    const Eigen::Vector2d c = rock.center_W.head<2>();
    if (rock.diameter_m * f.px_per_m < 1.2 || rock.footprint_R.size() < 3) {
      const cv::Point2d q = f.ToPx(c);
      cv::circle(img, cv::Point(cvRound(q.x), cvRound(q.y)), 0, kRock, cv::FILLED);
      continue;
    }
    poly.clear();
    for (const auto& v : rock.footprint_R) poly.push_back(f.Fixed(c + R * v));
    cv::fillConvexPoly(img, poly, kRock, cv::LINE_AA, kShift);
  }

  // zone outlines and labels
  for (const auto& z : spec.zones) {
    const cv::Point2d a = f.ToPx({z.min_m.x(), z.max_m.y()}),
                      b = f.ToPx({z.max_m.x(), z.min_m.y()});
    cv::rectangle(img, a, b, ClassColour(z.ground_class), 2, cv::LINE_AA);
    Label(
        img, z.name + " (" + sim::ToString(z.ground_class) + ")",
        cv::Point(cvRound(std::max(a.x, 1.0 * f.x0)) + 6, cvRound(std::max(a.y, 1.0 * f.y0)) + 20),
        ClassColour(z.ground_class));
  }

  // the route: start → waypoints → goal, clear radii, survey poses
  std::vector<Eigen::Vector2d> route{{spec.start.x_m, spec.start.y_m}};
  for (const auto& w : spec.waypoints_m) route.push_back(w);
  route.push_back(spec.goal_m);
  for (std::size_t i = 1; i < route.size(); ++i) {
    // dashed: 8 px on, 6 px off
    const cv::Point2d a = f.ToPx(route[i - 1]), b = f.ToPx(route[i]);
    const double len = cv::norm(b - a);
    for (double s = 0; s < len; s += 14.0) {
      const cv::Point2d p = a + (b - a) * (s / len),
                        q = a + (b - a) * (std::min(s + 8.0, len) / len);
      cv::line(img, p, q, kWhite, 2, cv::LINE_AA);
    }
  }
  for (const Eigen::Vector2d& p : {route.front(), route.back()}) {
    const cv::Point2d q = f.ToPx(p);
    const double r = spec.clear_radius_m * f.px_per_m;
    for (int a = 0; a < 360; a += 30)
      cv::ellipse(img, q, cv::Size(cvRound(r), cvRound(r)), 0, a, a + 15, kWhite, 1, cv::LINE_AA);
  }
  for (std::size_t i = 0; i < spec.survey_poses.size(); ++i) {
    const auto& s = spec.survey_poses[i];
    const cv::Point2d q = f.ToPx({s.x_m, s.y_m});
    Arrow(img, q, s.yaw_rad, 22, kSurvey, 2);
    std::string name = std::to_string(i + 1);
    name.insert(0, 1, 'S');  // (not "S" + …: GCC 12 warns falsely on it, -Wrestrict)
    Label(img, name, cv::Point(cvRound(q.x) + 6, cvRound(q.y) + 18), kSurvey, 0.45);
  }
  for (std::size_t i = 0; i < spec.waypoints_m.size(); ++i) {
    const cv::Point2d q = f.ToPx(spec.waypoints_m[i]);
    cv::circle(img, q, 6, kWaypoint, cv::FILLED, cv::LINE_AA);
    cv::circle(img, q, 6, kBlack, 1, cv::LINE_AA);
    Label(img, std::to_string(i + 1), cv::Point(cvRound(q.x) + 8, cvRound(q.y) - 8), kWaypoint,
          0.45);
  }
  {
    const cv::Point2d s = f.ToPx({spec.start.x_m, spec.start.y_m});
    cv::circle(img, s, 8, kStart, cv::FILLED, cv::LINE_AA);
    cv::circle(img, s, 8, kBlack, 1, cv::LINE_AA);
    Arrow(img, s, spec.start.yaw_rad, 26, kStart, 3);
    Label(img, "start", cv::Point(cvRound(s.x) - 20, cvRound(s.y) + 28), kStart, 0.5);
    const cv::Point2d g = f.ToPx(spec.goal_m);
    cv::circle(img, g, 11, kGoal, 3, cv::LINE_AA);
    cv::circle(img, g, 4, kGoal, cv::FILLED, cv::LINE_AA);
    Label(img, "goal", cv::Point(cvRound(g.x) - 18, cvRound(g.y) + 30), kGoal, 0.5);
  }

  // overlays end at the map's edge: clear what spilled over it
  {
    const cv::Rect m(f.x0, f.y0, f.width, f.height);
    cv::rectangle(img, cv::Rect(0, 0, img.cols, m.y), kBackground, cv::FILLED);
    cv::rectangle(img, cv::Rect(0, m.y, m.x, m.height), kBackground, cv::FILLED);
    cv::rectangle(img, cv::Rect(m.x + m.width, m.y, img.cols - m.x - m.width, m.height),
                  kBackground, cv::FILLED);
    cv::rectangle(img, cv::Rect(0, m.y + m.height, img.cols, img.rows - m.y - m.height),
                  kBackground, cv::FILLED);
  }

  // scale bar (lower left of the map) and north arrow (upper right)
  {
    const double bar_m = NiceLength(0.2 * std::min(f.width, 1200) / f.px_per_m);
    const int bar_px = cvRound(bar_m * f.px_per_m);
    const cv::Point o(f.x0 + 16, f.y0 + f.height - 18);
    const cv::Rect back(o.x - 8, o.y - 26, bar_px + 16 + 60, 38);
    cv::Mat roi = img(back & cv::Rect(0, 0, img.cols, img.rows));
    roi.convertTo(roi, -1, 0.35, 0.0);
    for (int k = 0; k < 4; ++k)
      cv::rectangle(img, cv::Point(o.x + k * bar_px / 4, o.y - 6),
                    cv::Point(o.x + (k + 1) * bar_px / 4, o.y), k % 2 ? kBlack : kWhite,
                    cv::FILLED);
    cv::rectangle(img, cv::Point(o.x, o.y - 6), cv::Point(o.x + bar_px, o.y), kWhite, 1);
    Text(img, "0", cv::Point(o.x - 4, o.y - 10), 0.45);
    Text(img, Fmt("%g m", bar_m), cv::Point(o.x + bar_px - 8, o.y - 10), 0.45);
    const cv::Point n(f.x0 + f.width - 26, f.y0 + 44);
    Arrow(img, n, kPi / 2, 30, kWhite, 2);
    Label(img, "N", n + cv::Point(-6, 20), kWhite, 0.6);
  }
  cv::rectangle(img, cv::Point(f.x0 - 1, f.y0 - 1), cv::Point(f.x0 + f.width, f.y0 + f.height),
                {120, 120, 120}, 1);

  // title
  {
    int zones_text = static_cast<int>(spec.zones.size());
    std::string title =
        (spec.name.empty() ? std::string("scene") : spec.name) + "   " + Fmt("%.4g", size_x_m) +
        " x " + Fmt("%.4g", size_y_m) + " m at " + Fmt("%.3g", t.grid.resolution_m) + " m   " +
        std::to_string(t.rocks.size()) + " rocks, " + std::to_string(t.craters.size()) +
        " craters, " + std::to_string(t.pits.size()) + " pits, " + std::to_string(t.cracks.size()) +
        " cracks, " + std::to_string(zones_text) + " zones";
    title += std::string("   ground outside zones: ") + sim::ToString(spec.ground_class);
    if (spec.base_dem) title += "   on a DEM";
    Text(img, title, cv::Point(kMargin, 27), 0.62, kWhite, 1);
  }

  // legend: symbols, the height colour bar, notes
  const int legend_y = f.y0 + f.height + kMargin;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const cv::Point at(item_at[i].x, legend_y + item_at[i].y);
    items[i].symbol(img, at);
    Text(img, items[i].text, at + cv::Point(28, 16));
  }
  {
    const int y = legend_y + ly + kRowH + 4;
    int x = kMargin;
    Text(img, "height", cv::Point(x, y + 13));
    x += 60;
    const std::string lo_text = Fmt("%.2f m", relief.min_m);
    Text(img, lo_text, cv::Point(x, y + 13));
    x += cv::getTextSize(lo_text, kFont, 0.5, 1, nullptr).width + 10;
    const int bar_w = 240;
    for (int k = 0; k < bar_w; ++k) {
      const cv::Vec3f c = HeightTint(static_cast<double>(k) / (bar_w - 1));
      cv::line(img, cv::Point(x + k, y), cv::Point(x + k, y + 16), cv::Scalar(c[0], c[1], c[2]));
    }
    cv::rectangle(img, cv::Point(x - 1, y - 1), cv::Point(x + bar_w, y + 17), {150, 150, 150}, 1);
    x += bar_w + 10;
    const std::string hi_text = Fmt("%.2f m", relief.max_m);
    Text(img, hi_text, cv::Point(x, y + 13));
    x += cv::getTextSize(hi_text, kFont, 0.5, 1, nullptr).width;
    const std::string datum = t.elevation_offset_m != 0.0
                                  ? Fmt("   (height 0 = elevation %.2f m)", t.elevation_offset_m)
                                  : std::string();
    Text(img, datum, cv::Point(x, y + 13));
    const std::string note = "hillshade: sun from the NW, 45 deg up, vertical exaggeration x" +
                             Fmt("%g", relief.exaggeration) +
                             "     1 px = " + Fmt("%.3g", 1.0 / f.px_per_m) + " m";
    Text(img, note, cv::Point(kMargin, y + kRowH + 13));
  }

  Image8 out;
  out.width = img.cols;
  out.height = img.rows;
  out.channels = 3;
  out.data.assign(img.data, img.data + img.total() * 3);
  return out;
}

int RunTerrainPreview(const std::vector<std::string>& args) {
  static constexpr const char* kUsage =
      R"(usage: rover terrain preview SCENE|DIR --out FILE.png [--max-px N]

Draws the overview of a terrain, north up: a hillshade (sun from the north-west) tinted by
height, rock footprints filled, craters, pits and cracks outlined, zones labelled with name and
class, start, goal, waypoints and survey poses, a scale bar and a legend. SCENE is a preset name,
a scene JSON or a directory written by 'rover terrain build'.

options:
  --out FILE.png   the image to write (PNG or JPEG by extension), written atomically
  --max-px N       long side of the map in pixels, 200..8000 (default 2400)
  --exaggeration Z vertical exaggeration of the hillshade, 1..100 (default: automatic)

example:
  rover terrain preview mixed --out mixed.png
)";
  const ParsedArgs a = ParseArgs(args, {{"--out"}, {"--max-px"}, {"--exaggeration"}});
  if (a.help()) {
    std::printf("%s", kUsage);
    return kExitOk;
  }
  if (a.positional().size() != 1) throw UsageError("expected one SCENE or DIR argument");
  const std::string out = a.Require("--out");
  PreviewOptions options;
  options.max_long_side_px = a.GetInt("--max-px", options.max_long_side_px);
  if (options.max_long_side_px < 200 || options.max_long_side_px > 8000)
    throw UsageError("--max-px: must be in [200, 8000], got " + a.GetOr("--max-px", ""));
  if (a.Has("--exaggeration")) {
    options.vertical_exaggeration = a.GetDouble("--exaggeration", 0.0);
    if (options.vertical_exaggeration < 1.0 || options.vertical_exaggeration > 100.0)
      throw UsageError("--exaggeration: must be in [1, 100], got " + a.GetOr("--exaggeration", ""));
  }
  // check the extension before the (possibly long) scene load
  std::string ext = std::filesystem::path(out).extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".png" && ext != ".jpg" && ext != ".jpeg")
    throw UsageError("--out: " + out + ": the image must end in .png or .jpg");

  const auto t0 = std::chrono::steady_clock::now();
  const sim::TerrainModel terrain = LoadTerrain(a.positional()[0]);
  const auto t1 = std::chrono::steady_clock::now();
  const Image8 image = RenderTerrainPreview(terrain, options);
  if (ext == ".png") {
    // fast zlib level: a preview full of rocks compresses slowly at the default level 6
    // (measured on the Gale preview: level 1 is 2.8x faster for a 10 % larger file)
    cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.data.data()));
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    std::vector<std::uint8_t> png;
    cv::imencode(".png", bgr, png, {cv::IMWRITE_PNG_COMPRESSION, 1});
    WriteFileAtomic(out, std::string(png.begin(), png.end()));
  } else {
    WriteImage(out, image);
  }
  const auto t2 = std::chrono::steady_clock::now();
  std::printf("%s: %d x %d px (scene loaded in %.2f s, drawn in %.2f s) -> %s\n",
              terrain.spec.name.c_str(), image.width, image.height,
              std::chrono::duration<double>(t1 - t0).count(),
              std::chrono::duration<double>(t2 - t1).count(), out.c_str());
  return kExitOk;
}

}  // namespace rover::tools
