#include "omniform/controllers/path_segment.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "omniform/controllers/unicycle_model.h"

namespace omniform::controllers {
namespace {

constexpr double kTwoPi = 6.28318530717958647692;

void Require(bool ok, SegmentKind kind, const char* field, const char* expected, double value) {
  if (ok) return;
  std::ostringstream message;
  message << ToString(kind) << ": " << field << " must be " << expected << ", got " << value;
  throw std::invalid_argument(message.str());
}

bool Positive(double value) { return std::isfinite(value) && value > 0.0; }

// 5-point Gauss–Legendre on [a, b]: exact for polynomials of degree 9; with
// nodes every λ/32 the sinusoid's arc length is integrated to ~1e-13 m.
template <typename F>
double GaussLegendre5(F f, double a, double b) {
  static const double kNodes[5] = {0.0, 0.5384693101056831, -0.5384693101056831, 0.9061798459386640,
                                   -0.9061798459386640};
  static const double kWeights[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                                     0.2369268850561891, 0.2369268850561891};
  const double half = 0.5 * (b - a);
  const double mid = 0.5 * (a + b);
  double sum = 0.0;
  for (int i = 0; i < 5; ++i) sum += kWeights[i] * f(mid + half * kNodes[i]);
  return half * sum;
}

}  // namespace

const char* ToString(SegmentKind kind) {
  switch (kind) {
    case SegmentKind::kLine:
      return "line";
    case SegmentKind::kArc:
      return "arc";
    case SegmentKind::kCircle:
      return "circle";
    case SegmentKind::kSinusoid:
      return "sinusoid";
  }
  return "unknown";
}

PathSegment::PathSegment(const SegmentSpec& spec, const Pose& start) : spec_(spec), start_(start) {
  Require(Positive(spec.speed), spec.kind, "speed", "> 0", spec.speed);
  switch (spec.kind) {
    case SegmentKind::kLine:
      Require(Positive(spec.length), spec.kind, "length", "> 0", spec.length);
      duration_ = spec.length / spec.speed;
      omega_ = 0.0;
      break;
    case SegmentKind::kArc:
      Require(Positive(spec.radius), spec.kind, "radius", "> 0", spec.radius);
      Require(std::isfinite(spec.angle) && spec.angle != 0.0, spec.kind, "angle", "finite and != 0", spec.angle);
      duration_ = std::abs(spec.angle) * spec.radius / spec.speed;
      omega_ = (spec.angle > 0.0 ? 1.0 : -1.0) * spec.speed / spec.radius;
      break;
    case SegmentKind::kCircle:
      Require(Positive(spec.radius), spec.kind, "radius", "> 0", spec.radius);
      Require(Positive(spec.duration), spec.kind, "duration", "> 0", spec.duration);
      duration_ = spec.duration;
      omega_ = (spec.clockwise ? -1.0 : 1.0) * spec.speed / spec.radius;
      break;
    case SegmentKind::kSinusoid: {
      Require(std::isfinite(spec.amplitude) && spec.amplitude >= 0.0, spec.kind, "amplitude", ">= 0",
              spec.amplitude);
      Require(Positive(spec.wavelength), spec.kind, "wavelength", "> 0", spec.wavelength);
      Require(Positive(spec.length), spec.kind, "length", "> 0", spec.length);
      wavenumber_ = kTwoPi / spec.wavelength;
      axis_heading_ = start.theta - std::atan(spec.amplitude * wavenumber_);
      const int nodes = std::max(16, static_cast<int>(std::ceil(32.0 * spec.length / spec.wavelength)));
      node_spacing_ = spec.length / nodes;
      cumulative_length_.assign(static_cast<size_t>(nodes) + 1, 0.0);
      const double ak = spec.amplitude * wavenumber_;
      auto speed_along_axis = [&](double x) { return std::hypot(1.0, ak * std::cos(wavenumber_ * x)); };
      for (int i = 0; i < nodes; ++i) {
        cumulative_length_[i + 1] =
            cumulative_length_[i] + GaussLegendre5(speed_along_axis, i * node_spacing_, (i + 1) * node_spacing_);
      }
      duration_ = cumulative_length_.back() / spec.speed;
      break;
    }
  }
  end_ = Sample(duration_).pose;
}

double PathSegment::SinusoidArcLength(double x) const {
  const double ak = spec_.amplitude * wavenumber_;
  auto speed_along_axis = [&](double u) { return std::hypot(1.0, ak * std::cos(wavenumber_ * u)); };
  const int last = static_cast<int>(cumulative_length_.size()) - 1;
  const int node = std::clamp(static_cast<int>(std::floor(x / node_spacing_)), 0, last - 1);
  return cumulative_length_[node] + GaussLegendre5(speed_along_axis, node * node_spacing_, x);
}

double PathSegment::SinusoidAxisPosition(double s) const {
  // The node interval by bisection on the table, then Newton on s(x) − s,
  // whose derivative √(1 + y'²) ≥ 1 makes it converge in a few steps.
  const auto it = std::upper_bound(cumulative_length_.begin(), cumulative_length_.end(), s);
  const int node = std::clamp(static_cast<int>(it - cumulative_length_.begin()) - 1, 0,
                              static_cast<int>(cumulative_length_.size()) - 2);
  const double s0 = cumulative_length_[node];
  const double s1 = cumulative_length_[node + 1];
  double x = node_spacing_ * (node + (s1 > s0 ? (s - s0) / (s1 - s0) : 0.0));
  const double ak = spec_.amplitude * wavenumber_;
  for (int iteration = 0; iteration < 8; ++iteration) {
    const double step = (SinusoidArcLength(x) - s) / std::hypot(1.0, ak * std::cos(wavenumber_ * x));
    x -= step;
    if (std::abs(step) < 1e-14) break;
  }
  return std::clamp(x, 0.0, spec_.length);
}

ReferenceSample PathSegment::SinusoidAt(double x) const {
  const double a = spec_.amplitude;
  const double k = wavenumber_;
  const double lateral = a * std::sin(k * x);
  const double slope = a * k * std::cos(k * x);
  const double second = -a * k * k * std::sin(k * x);
  const double curvature = second / std::pow(1.0 + slope * slope, 1.5);
  const double c = std::cos(axis_heading_);
  const double s = std::sin(axis_heading_);
  ReferenceSample sample;
  sample.pose = {start_.x + c * x - s * lateral, start_.y + s * x + c * lateral, axis_heading_ + std::atan(slope)};
  sample.velocity = {spec_.speed, spec_.speed * curvature};
  return sample;
}

ReferenceSample PathSegment::Sample(double tau) const {
  const double t = std::clamp(tau, 0.0, duration_);
  if (spec_.kind == SegmentKind::kSinusoid) {
    if (t >= duration_) return SinusoidAt(spec_.length);  // the end exactly, not a Newton solution
    return SinusoidAt(SinusoidAxisPosition(spec_.speed * t));
  }
  const VelocityCommand velocity{spec_.speed, omega_};
  return {StepUnicycle(start_, velocity, t), velocity};
}

}  // namespace omniform::controllers
