#include "omniform/controllers/lyapunov_functions.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace omniform::controllers {
namespace {

void CheckPositiveDefinite(const LyapunovWeight& weight) {
  const double det = weight.p11 * weight.p22 - weight.p12 * weight.p12;
  if (std::isfinite(det) && weight.p11 > 0.0 && det > 0.0) return;
  std::ostringstream message;
  message << "LyapunovWeight must be positive definite, got [[" << weight.p11 << ", " << weight.p12 << "], ["
          << weight.p12 << ", " << weight.p22 << "]]";
  throw std::invalid_argument(message.str());
}

double PairTerm(const SeparationBearingState& state, const SeparationBearingTarget& desired,
                const LyapunovWeight& weight) {
  const double e1 = desired.separation - state.separation;
  const double e2 = WrapAngle(desired.bearing - state.bearing);
  const double e3 = WrapAngle(state.relative_heading);
  return weight.p11 * e1 * e1 + 2.0 * weight.p12 * e1 * e2 + weight.p22 * e2 * e2 + 0.5 * e3 * e3;
}

}  // namespace

double LeaderFollowerLyapunov(const SeparationBearingState& state, const SeparationBearingTarget& desired,
                              const LyapunovWeight& weight) {
  CheckPositiveDefinite(weight);
  return PairTerm(state, desired, weight);
}

double ConvoyLyapunov(const std::vector<SeparationBearingState>& links,
                      const std::vector<SeparationBearingTarget>& desired, const LyapunovWeight& weight) {
  CheckPositiveDefinite(weight);
  if (desired.size() != 1 && desired.size() != links.size()) {
    std::ostringstream message;
    message << "ConvoyLyapunov: expected 1 or " << links.size() << " targets (one per link), got "
            << desired.size();
    throw std::invalid_argument(message.str());
  }
  double sum = 0.0;
  for (size_t k = 0; k < links.size(); ++k) sum += PairTerm(links[k], desired[desired.size() == 1 ? 0 : k], weight);
  return sum;
}

TriangleLyapunov FormationLyapunov(const TriangleState& state, const SeparationSeparationTarget& desired) {
  const double e1 = desired.separation13 - state.edge13.separation;
  const double e4 = desired.separation23 - state.edge23.separation;
  const double e3 = WrapAngle(state.edge13.relative_heading);
  const double e7 = desired.separation12 - state.edge12.separation;
  const double e8 = WrapAngle(desired.bearing12 - state.edge12.bearing);
  const double e9 = WrapAngle(state.edge12.relative_heading);
  return {0.5 * (e1 * e1 + e4 * e4 + e3 * e3), 0.5 * (e7 * e7 + e8 * e8 + e9 * e9)};
}

}  // namespace omniform::controllers
