#include "omniform/sim/sensing_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>

namespace omniform::sim {

namespace {

constexpr double kMadToSigma = 1.4826;  // σ of a Gaussian per median absolute deviation
constexpr double kDegreesPerRadian = 57.29577951308232;

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid), values.end());
  const double upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid)));
}

// Robust σ and the median of `values`.
double RobustSigma(const std::vector<double>& values, double* median) {
  *median = Median(values);
  std::vector<double> deviations;
  deviations.reserve(values.size());
  for (double v : values) deviations.push_back(std::abs(v - *median));
  return kMadToSigma * Median(deviations);
}

// Weighted least squares of σ = c0 + c1 f(ρ) with c0, c1 ≥ 0.
void FitLine(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& w,
             std::array<double, 2>* coefficients) {
  double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t k = 0; k < x.size(); ++k) {
    sw += w[k], sx += w[k] * x[k], sy += w[k] * y[k], sxx += w[k] * x[k] * x[k], sxy += w[k] * x[k] * y[k];
  }
  if (!(sw > 0)) return;
  const double det = sw * sxx - sx * sx;
  double c0 = sy / sw, c1 = 0.0;
  if (x.size() >= 2 && det > 1e-12 * sw * sxx) {
    c1 = (sw * sxy - sx * sy) / det;
    c0 = (sy - c1 * sx) / sw;
  }
  if (c1 < 0.0) {  // a σ that falls with range: the constant alone
    c1 = 0.0;
    c0 = sy / sw;
  } else if (c0 < 0.0) {  // through the origin
    c0 = 0.0;
    c1 = sxx > 0 ? sxy / sxx : 0.0;
  }
  *coefficients = {c0, c1};
}

std::string Number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

}  // namespace

SensingFitter::SensingFitter(double bin_width, int min_bin_samples)
    : bin_width_(bin_width), min_bin_samples_(min_bin_samples) {
  if (!(bin_width > 0.0) || min_bin_samples < 1) {
    throw std::invalid_argument("SensingFitter: bin_width must be > 0 and min_bin_samples >= 1");
  }
}

void SensingFitter::AddDetection(double true_range, double bearing_error, double range_error) {
  if (!std::isfinite(true_range) || !std::isfinite(bearing_error) || !std::isfinite(range_error)) return;
  detections_.push_back({true_range, bearing_error, range_error});
}

void SensingFitter::AddInView(double true_range, bool detected) {
  if (std::isfinite(true_range)) in_view_.emplace_back(true_range, detected);
}

void SensingFitter::AddObstacle(double distance_error) {
  if (std::isfinite(distance_error)) obstacle_errors_.push_back(distance_error);
}

SensingFit SensingFitter::Fit(const config::GeometricSensingParams& start) const {
  SensingFit fit;
  fit.params = start;
  fit.detections = static_cast<int>(detections_.size());
  std::map<long, std::vector<const Sample*>> bins;
  for (const Sample& s : detections_) {
    bins[std::lround(std::floor(s.range / bin_width_))].push_back(&s);
    fit.max_detected_range = std::max(fit.max_detected_range, s.range);
  }
  std::vector<double> x_bearing, x_range, y_bearing, y_range, weights;
  for (const auto& [index, samples] : bins) {
    if (static_cast<int>(samples.size()) < min_bin_samples_) continue;
    SensingFitBin bin;
    bin.range = (static_cast<double>(index) + 0.5) * bin_width_;
    bin.samples = static_cast<int>(samples.size());
    std::vector<double> bearing, range;
    for (const Sample* s : samples) {
      bearing.push_back(s->bearing_error);
      range.push_back(s->range_error);
    }
    bin.bearing_sigma = RobustSigma(bearing, &bin.bearing_bias);
    bin.range_sigma = RobustSigma(range, &bin.range_bias);
    fit.bins.push_back(bin);
    x_bearing.push_back(bin.range);
    x_range.push_back(bin.range * bin.range);
    y_bearing.push_back(bin.bearing_sigma);
    y_range.push_back(bin.range_sigma);
    weights.push_back(bin.samples);
  }
  FitLine(x_bearing, y_bearing, weights, &fit.params.bearing_sigma);
  FitLine(x_range, y_range, weights, &fit.params.range_sigma);
  // The camera's reach, then the detection rate within it.
  std::map<long, std::pair<int, int>> view_bins;  // in view, detected
  for (const auto& [range, detected] : in_view_) {
    auto& bin = view_bins[std::lround(std::floor(range / bin_width_))];
    ++bin.first;
    bin.second += detected ? 1 : 0;
  }
  fit.params.max_range = std::max(start.max_range, fit.max_detected_range);
  for (const auto& [index, counts] : view_bins) {
    if (counts.first < min_bin_samples_) continue;
    if (2 * counts.second < counts.first) {
      fit.params.max_range = std::max(fit.params.min_range + bin_width_, static_cast<double>(index) * bin_width_);
      break;
    }
  }
  for (const auto& [range, detected] : in_view_) {
    if (range > fit.params.max_range) continue;
    ++fit.in_view;
    fit.detected += detected ? 1 : 0;
  }
  if (fit.in_view > 0) fit.params.detection_probability = static_cast<double>(fit.detected) / fit.in_view;
  fit.obstacle_samples = static_cast<int>(obstacle_errors_.size());
  if (!obstacle_errors_.empty()) fit.params.obstacle_sigma = RobustSigma(obstacle_errors_, &fit.obstacle_bias);
  return fit;
}

std::string WriteGeometricSensing(const std::string& text, const config::GeometricSensingParams& p) {
  const std::string entry = "geometric: {max_range_m: " + Number(p.max_range) + ", bearing_sigma_deg: [" + Number(p.bearing_sigma[0] * kDegreesPerRadian) +
                            ", " + Number(p.bearing_sigma[1] * kDegreesPerRadian) + "], range_sigma: [" +
                            Number(p.range_sigma[0]) + ", " + Number(p.range_sigma[1]) +
                            "], detection_probability: " + Number(p.detection_probability) +
                            ", obstacle_sigma_m: " + Number(p.obstacle_sigma) + "}";
  std::vector<std::string> lines;
  {
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
  }
  const auto indent_of = [](const std::string& line) { return line.find_first_not_of(' '); };
  const auto is_blank_or_comment = [&](const std::string& line) {
    const size_t first = indent_of(line);
    return first == std::string::npos || line[first] == '#';
  };
  size_t sensing = lines.size();
  for (size_t k = 0; k < lines.size(); ++k) {
    if (lines[k].rfind("sensing:", 0) == 0) {
      sensing = k;
      break;
    }
  }
  if (sensing == lines.size()) {
    if (!lines.empty() && !lines.back().empty()) lines.emplace_back();
    lines.emplace_back("sensing:");
    lines.push_back("  " + entry);
  } else {
    const std::string rest = lines[sensing].substr(8);
    const size_t first = rest.find_first_not_of(' ');
    if (first != std::string::npos && rest[first] != '#') {
      throw std::invalid_argument("line " + std::to_string(sensing + 1) +
                                  ": `sensing` is written inline; write it as a block map to have geometric: set in it");
    }
    // The block: the indented lines after `sensing:`.
    size_t end = sensing + 1;
    std::string indent = "  ";
    bool indent_known = false;
    while (end < lines.size() && (is_blank_or_comment(lines[end]) || indent_of(lines[end]) > 0)) {
      if (!indent_known && !is_blank_or_comment(lines[end])) {
        indent = lines[end].substr(0, indent_of(lines[end]));
        indent_known = true;
      }
      ++end;
    }
    size_t geometric = lines.size();
    for (size_t k = sensing + 1; k < end; ++k) {
      if (!is_blank_or_comment(lines[k]) && lines[k].compare(0, indent.size() + 10, indent + "geometric:") == 0) {
        geometric = k;
      }
    }
    if (geometric == lines.size()) {
      // After the block's last key line.
      size_t at = end;
      while (at > sensing + 1 && is_blank_or_comment(lines[at - 1])) --at;
      lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(at), indent + entry);
    } else {
      size_t last = geometric + 1;  // a block-map entry's own lines, indented deeper
      while (last < end && !is_blank_or_comment(lines[last]) && indent_of(lines[last]) > indent.size()) ++last;
      lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(geometric + 1),
                  lines.begin() + static_cast<std::ptrdiff_t>(last));
      lines[geometric] = indent + entry;
    }
  }
  std::string out;
  for (const std::string& line : lines) out += line + "\n";
  return out;
}

}  // namespace omniform::sim
