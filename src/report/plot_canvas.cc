#include "omniform/report/plot_canvas.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace omniform::report {

namespace {

constexpr int kLeft = 90, kRight = 24, kTop = 40, kBottom = 52;  // px margins
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickFontScale = 0.45, kTitleFontScale = 0.6;
const cv::Scalar kInk(30, 30, 30), kGrid(225, 225, 225), kWhite(255, 255, 255);

struct Range {
  double low = std::numeric_limits<double>::infinity();
  double high = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (!std::isfinite(v)) return;
    low = std::min(low, v);
    high = std::max(high, v);
  }
  bool Empty() const { return !(low <= high); }
  double Span() const { return high - low; }
};

/// Maps data to pixels inside `area`.
struct Mapping {
  cv::Rect area;
  Range x, y;
  cv::Point2d ToPixel(const cv::Point2d& p) const {
    return {area.x + (p.x - x.low) / x.Span() * area.width, area.y + area.height - (p.y - y.low) / y.Span() * area.height};
  }
};

std::string TickText(double value, double step) {
  char text[32];
  const int decimals = step >= 1 ? 0 : std::min(6, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  std::snprintf(text, sizeof(text), "%.*f", decimals, std::abs(value) < step * 1e-6 ? 0.0 : value);
  return text;
}

// Pads the range by 5 % and never lets it be empty or zero-wide.
void Settle(Range* range) {
  if (range->Empty()) {
    range->low = 0;
    range->high = 1;
  }
  if (range->Span() <= 1e-12) {
    const double half = std::max(1e-3, std::abs(range->low) * 0.1);
    range->low -= half;
    range->high += half;
  }
  const double pad = 0.05 * range->Span();
  range->low -= pad;
  range->high += pad;
}

// Widens the range that is too short so one unit has the same length in pixels on both axes.
void EqualAspect(Mapping* m) {
  const double x_scale = m->area.width / m->x.Span(), y_scale = m->area.height / m->y.Span();
  const double scale = std::min(x_scale, y_scale);
  const double x_half = m->area.width / scale / 2, y_half = m->area.height / scale / 2;
  const double xc = (m->x.low + m->x.high) / 2, yc = (m->y.low + m->y.high) / 2;
  m->x = {xc - x_half, xc + x_half};
  m->y = {yc - y_half, yc + y_half};
}

void DrawLine(cv::Mat& image, const cv::Rect& clip, cv::Point2d a, cv::Point2d b, const cv::Scalar& color,
              int thickness, bool dashed) {
  cv::Point pa(cvRound(a.x), cvRound(a.y)), pb(cvRound(b.x), cvRound(b.y));
  if (!cv::clipLine(clip, pa, pb)) return;
  if (!dashed) {
    cv::line(image, pa, pb, color, thickness, cv::LINE_AA);
    return;
  }
  const double length = std::hypot(pb.x - pa.x, pb.y - pa.y);
  constexpr double kDash = 8.0;
  for (double s = 0; s < length; s += 2 * kDash) {
    const double e = std::min(length, s + kDash);
    const cv::Point2d from = cv::Point2d(pa) + (cv::Point2d(pb) - cv::Point2d(pa)) * (s / length);
    const cv::Point2d to = cv::Point2d(pa) + (cv::Point2d(pb) - cv::Point2d(pa)) * (e / length);
    cv::line(image, from, to, color, thickness, cv::LINE_AA);
  }
}

void DrawAxes(cv::Mat& image, const PlotPanel& panel, const Mapping& m) {
  const cv::Rect& a = m.area;
  // y ticks: numbers or categories.
  std::vector<std::pair<double, std::string>> y_ticks;
  if (!panel.y_categories.empty()) {
    for (size_t k = 0; k < panel.y_categories.size(); ++k) y_ticks.emplace_back(static_cast<double>(k), panel.y_categories[k]);
  } else {
    const std::vector<double> ticks = NiceTicks(m.y.low, m.y.high);
    const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : 1.0;
    for (const double t : ticks) y_ticks.emplace_back(t, TickText(t, step));
  }
  for (const auto& [value, text] : y_ticks) {
    const int py = cvRound(m.ToPixel({m.x.low, value}).y);
    if (py < a.y || py > a.y + a.height) continue;
    cv::line(image, {a.x, py}, {a.x + a.width, py}, kGrid, 1);
    cv::line(image, {a.x - 5, py}, {a.x, py}, kInk, 1);
    int baseline = 0;
    const cv::Size size = cv::getTextSize(text, kFont, kTickFontScale, 1, &baseline);
    cv::putText(image, text, {a.x - 8 - size.width, py + size.height / 2}, kFont, kTickFontScale, kInk, 1, cv::LINE_AA);
  }
  const std::vector<double> x_ticks = NiceTicks(m.x.low, m.x.high, 8);
  const double x_step = x_ticks.size() > 1 ? x_ticks[1] - x_ticks[0] : 1.0;
  for (const double t : x_ticks) {
    const int px = cvRound(m.ToPixel({t, m.y.low}).x);
    if (px < a.x || px > a.x + a.width) continue;
    cv::line(image, {px, a.y}, {px, a.y + a.height}, kGrid, 1);
    cv::line(image, {px, a.y + a.height}, {px, a.y + a.height + 5}, kInk, 1);
    const std::string text = TickText(t, x_step);
    int baseline = 0;
    const cv::Size size = cv::getTextSize(text, kFont, kTickFontScale, 1, &baseline);
    cv::putText(image, text, {px - size.width / 2, a.y + a.height + 8 + size.height}, kFont, kTickFontScale, kInk, 1,
                cv::LINE_AA);
  }
  cv::rectangle(image, a, kInk, 1);
  int baseline = 0;
  const cv::Size x_size = cv::getTextSize(panel.x_label, kFont, 0.5, 1, &baseline);
  cv::putText(image, panel.x_label, {a.x + (a.width - x_size.width) / 2, a.y + a.height + 44}, kFont, 0.5, kInk, 1,
              cv::LINE_AA);
  // OpenCV draws no rotated text: the y label sits above the axis, left-aligned.
  const cv::Size y_size = cv::getTextSize(panel.y_label, kFont, 0.45, 1, &baseline);
  const int y_label_x = std::max(2, a.x - 8 - y_size.width);
  cv::putText(image, panel.y_label, {y_label_x, a.y - 4}, kFont, 0.45, kInk, 1, cv::LINE_AA);
  // The title starts right of the y label when that is wider than the margin.
  const int title_x = std::max(a.x, y_label_x + y_size.width + 12);
  cv::putText(image, panel.title, {title_x, a.y - 14}, kFont, kTitleFontScale, kInk, 1, cv::LINE_AA);
}

void DrawLegend(cv::Mat& image, const PlotPanel& panel, const cv::Rect& area) {
  std::vector<const PlotSeries*> entries;
  int width = 0;
  for (const PlotSeries& s : panel.series) {
    if (s.label.empty()) continue;
    entries.push_back(&s);
    int baseline = 0;
    width = std::max(width, cv::getTextSize(s.label, kFont, kTickFontScale, 1, &baseline).width);
  }
  if (entries.empty()) return;
  constexpr int kRow = 18, kSample = 28;
  const cv::Rect box(area.x + area.width - width - kSample - 24, area.y + 8, width + kSample + 16,
                     kRow * static_cast<int>(entries.size()) + 8);
  cv::rectangle(image, box, kWhite, cv::FILLED);
  cv::rectangle(image, box, cv::Scalar(150, 150, 150), 1);
  for (size_t k = 0; k < entries.size(); ++k) {
    const int y = box.y + 4 + kRow * static_cast<int>(k) + kRow / 2;
    DrawLine(image, box, {box.x + 6.0, static_cast<double>(y)}, {box.x + 6.0 + kSample, static_cast<double>(y)},
             entries[k]->color, entries[k]->thickness, entries[k]->dashed);
    cv::putText(image, entries[k]->label, {box.x + kSample + 12, y + 5}, kFont, kTickFontScale, kInk, 1, cv::LINE_AA);
  }
}

void DrawPanel(cv::Mat& image, const PlotPanel& panel) {
  Mapping m;
  int left = kLeft;  // room for the widest category label
  for (const std::string& label : panel.y_categories) {
    int baseline = 0;
    left = std::max(left, cv::getTextSize(label, kFont, kTickFontScale, 1, &baseline).width + 16);
  }
  left = std::min(left, image.cols / 2);
  m.area = cv::Rect(left, kTop, image.cols - left - kRight, image.rows - kTop - kBottom);
  for (const PlotSeries& s : panel.series) {
    for (const auto& segment : s.segments) {
      for (const cv::Point2d& p : segment) {
        m.x.Add(p.x);
        m.y.Add(p.y);
      }
    }
    for (const cv::Point2d& p : s.marks) {
      m.x.Add(p.x);
      m.y.Add(p.y);
    }
  }
  for (const PlotPolygon& polygon : panel.polygons) {
    for (const cv::Point2d& p : polygon.points) {
      m.x.Add(p.x);
      m.y.Add(p.y);
    }
  }
  if (!panel.y_categories.empty()) m.y = {-0.5, static_cast<double>(panel.y_categories.size()) - 0.5};
  Settle(&m.x);
  if (panel.y_categories.empty()) Settle(&m.y);
  if (panel.equal_aspect) EqualAspect(&m);
  DrawAxes(image, panel, m);
  for (const PlotPolygon& polygon : panel.polygons) {
    std::vector<cv::Point> pixels;
    for (const cv::Point2d& p : polygon.points) {
      const cv::Point2d q = m.ToPixel(p);
      pixels.emplace_back(cvRound(q.x), cvRound(q.y));
    }
    cv::Mat plot = image(m.area);
    for (cv::Point& p : pixels) p -= m.area.tl();
    if (pixels.size() >= 3) cv::fillConvexPoly(plot, pixels, polygon.color, cv::LINE_AA);
  }
  for (const PlotSeries& s : panel.series) {
    for (const auto& segment : s.segments) {
      for (size_t k = 1; k < segment.size(); ++k) {
        DrawLine(image, m.area, m.ToPixel(segment[k - 1]), m.ToPixel(segment[k]), s.color, s.thickness, s.dashed);
      }
      if (segment.size() == 1) DrawLine(image, m.area, m.ToPixel(segment[0]), m.ToPixel(segment[0]), s.color, s.thickness, false);
    }
    for (const cv::Point2d& p : s.marks) {
      const cv::Point2d q = m.ToPixel(p);
      if (m.area.contains(cv::Point(cvRound(q.x), cvRound(q.y)))) cv::circle(image, q, 6, s.color, 2, cv::LINE_AA);
    }
  }
  DrawLegend(image, panel, m.area);
}

}  // namespace

void PlotSeries::Add(double x, std::optional<double> y) {
  if (!y || !std::isfinite(*y) || !std::isfinite(x)) {
    if (!segments.empty() && !segments.back().empty()) segments.emplace_back();
    return;
  }
  if (segments.empty()) segments.emplace_back();
  segments.back().emplace_back(x, *y);
}

cv::Mat RenderPanels(const std::vector<PlotPanel>& panels, cv::Size panel_size) {
  const int count = std::max<int>(1, static_cast<int>(panels.size()));
  cv::Mat image(panel_size.height * count, panel_size.width, CV_8UC3, kWhite);
  for (size_t k = 0; k < panels.size(); ++k) {
    cv::Mat tile = image(cv::Rect(0, panel_size.height * static_cast<int>(k), panel_size.width, panel_size.height));
    DrawPanel(tile, panels[k]);
  }
  return image;
}

cv::Scalar PaletteColor(int index) {
  static const cv::Scalar kPalette[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44},  {40, 39, 214},
                                        {189, 103, 148}, {75, 86, 140}, {194, 119, 227}, {34, 189, 188}};
  return kPalette[((index % 8) + 8) % 8];
}

std::vector<double> NiceTicks(double low, double high, int target) {
  std::vector<double> ticks;
  if (!(high > low) || !std::isfinite(low) || !std::isfinite(high) || target < 1) return ticks;
  const double raw = (high - low) / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (const double f : {1.0, 2.0, 5.0, 10.0}) {
    step = f * magnitude;
    if (step >= raw) break;
  }
  const double first = std::ceil(low / step - 1e-9);
  for (double k = first; k * step <= high + step * 1e-9; k += 1.0) ticks.push_back(k * step);
  return ticks;
}

}  // namespace omniform::report
