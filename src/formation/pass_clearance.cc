#include "omniform/formation/pass_clearance.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace omniform::formation {

void ValidatePassClearanceParams(const PassClearanceParams& p) {
  const auto require = [](bool ok, const std::string& field, double value) {
    if (!ok) throw std::invalid_argument("PassClearanceParams: " + field + " out of range: " + std::to_string(value));
  };
  require(std::isfinite(p.clearance) && p.clearance >= 0.0, "clearance", p.clearance);
  require(std::isfinite(p.lookahead) && p.lookahead > 0.0, "lookahead", p.lookahead);
  require(std::isfinite(p.behind) && p.behind >= 0.0, "behind", p.behind);
  require(std::isfinite(p.max_rate) && p.max_rate > 0.0, "max_rate", p.max_rate);
  require(std::isfinite(p.hold) && p.hold >= 0.0, "hold", p.hold);
}

PassClearance::PassClearance(const PassClearanceParams& params) : params_(params) {
  ValidatePassClearanceParams(params_);
}

double PassClearance::Update(double time_s, bool valid, double x, double y) {
  if (params_.clearance == 0.0 || !std::isfinite(time_s)) return offset_;
  const double dt = std::isfinite(last_time_) ? std::clamp(time_s - last_time_, 0.0, 1.0) : 0.0;
  last_time_ = time_s;
  valid = valid && std::isfinite(x) && std::isfinite(y);
  if (valid) {
    last_seen_ = time_s;
    // The point's offset across the formation's track (header comment).
    const double across = y + offset_;
    if (x < params_.lookahead && x > -params_.behind && std::abs(across) < params_.clearance) {
      // Away from the point; a point on the track itself: the side the
      // offset already has, else the right.
      const double away = across > 0.0 ? -1.0 : (across < 0.0 ? 1.0 : (offset_ > 0.0 ? 1.0 : -1.0));
      target_ = away * (params_.clearance - std::abs(across));
    } else {
      target_ = 0.0;
    }
  } else if (time_s - last_seen_ > params_.hold) {
    target_ = 0.0;
  }
  const double step = params_.max_rate * dt;
  offset_ += std::clamp(target_ - offset_, -step, step);
  return offset_;
}

}  // namespace omniform::formation
