#pragma once
// One piece of the lead robot's reference trajectory g(t) ∈ SE(2) (paper
// §IV-A, F = (g, r, H)): a line, an arc, a circle or a sinusoid, followed at
// a constant speed along the path, starting from a given pose and tangent to
// it (so that g is continuous in position and heading where segments join).
//
//   line      length L:            ω = 0,           duration L / v
//   arc       radius R, angle α:   ω = sign(α) v/R, duration |α| R / v (α > 0 turns left)
//   circle    radius R, duration T, clockwise:  ω = ∓ v/R for T seconds
//   sinusoid  amplitude A, wavelength λ, length L along its axis:
//             lateral offset A sin(2π x/λ) from an axis turned by −atan(2πA/λ)
//             from the entering heading, so the path leaves tangent to it;
//             v constant along the path (the arc length is integrated
//             numerically, to ~1e-12 m), ω = v κ with κ the curvature.
//
// Units: metres, seconds, radians; poses in the world frame, headings not
// wrapped (continuous along the path).

#include <vector>

#include "omniform/controllers/controller_types.h"

namespace omniform::controllers {

enum class SegmentKind { kLine, kArc, kCircle, kSinusoid };

/// A segment's parameters; fields a kind does not use are ignored.
struct SegmentSpec {
  SegmentKind kind = SegmentKind::kLine;
  double speed = 0.3;       ///< [m/s] > 0, along the path
  double length = 0.0;      ///< [m] line; sinusoid: along its axis; > 0
  double radius = 0.0;      ///< [m] arc, circle; > 0
  double angle = 0.0;       ///< [rad] arc: signed turn ≠ 0
  double duration = 0.0;    ///< [s] circle: time on it, > 0
  bool clockwise = false;   ///< circle
  double amplitude = 0.0;   ///< [m] sinusoid, ≥ 0
  double wavelength = 0.0;  ///< [m] sinusoid, > 0
};

/// g at one instant: the pose and the velocity (v, ω) that moves along g.
struct ReferenceSample {
  Pose pose;
  VelocityCommand velocity;
};

const char* ToString(SegmentKind kind);  ///< "line", "arc", "circle", "sinusoid"

class PathSegment {
 public:
  /// Throws std::invalid_argument naming the field ("arc: radius must be > 0, got 0").
  PathSegment(const SegmentSpec& spec, const Pose& start);

  double duration() const { return duration_; }  ///< [s]
  const Pose& start_pose() const { return start_; }
  const Pose& end_pose() const { return end_; }
  const SegmentSpec& spec() const { return spec_; }

  /// g at time `tau` [s] after the segment's start, clamped to [0, duration].
  ReferenceSample Sample(double tau) const;

 private:
  double SinusoidArcLength(double x) const;   // path length from x = 0 to x
  double SinusoidAxisPosition(double s) const;  // inverse of SinusoidArcLength
  ReferenceSample SinusoidAt(double x) const;

  SegmentSpec spec_;
  Pose start_;
  Pose end_;
  double duration_ = 0.0;
  double omega_ = 0.0;  // line, arc, circle
  // sinusoid
  double axis_heading_ = 0.0;
  double wavenumber_ = 0.0;              // 2π/λ
  double node_spacing_ = 0.0;            // [m] along the axis
  std::vector<double> cumulative_length_;  // arc length at each node
};

}  // namespace omniform::controllers
