#pragma once
// Helpers shared by the controller tests: seeded random states, the output
// derivative by central differences along the exact flow of eq. 1, and the
// fit of an exponential rate to a sampled error.

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "omniform/controllers/controller_types.h"
#include "omniform/controllers/unicycle_model.h"

namespace omniform::controllers::testing {

constexpr double kPi = 3.14159265358979323846;

inline Pose RandomPose(std::mt19937_64& rng, double extent = 3.0) {
  std::uniform_real_distribution<double> position(-extent, extent);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  return {position(rng), position(rng), angle(rng)};
}

inline double Uniform(std::mt19937_64& rng, double low, double high) {
  return std::uniform_real_distribution<double>(low, high)(rng);
}

/// ż of an output map z(poses) along the exact flow of eq. 1 under constant
/// commands: central differences D(h) = (z(h) − z(−h)) / 2h combined by
/// Richardson extrapolation, (4 D(h/2) − D(h)) / 3, whose error is
/// O(h⁴ |z⁽⁵⁾|). The laws command large |ω| at random states (an error of
/// metres divided by d = 0.1 m, times l/d per link down a convoy), and
/// z⁽⁵⁾ ~ ω⁵ |z|, so the step is scaled to the fastest rotation, h = min(1e-4,
/// 1e-3 / max|ω|): then (hω)⁴ ≤ 1e-12 bounds the relative truncation and the
/// rounding, ≈ 1e-16 |z| / h, stays below 1e-9 for |ω| ≤ 1e4 rad/s — both far
/// below the 1e-6 asserted. Components flagged as angles are differenced modulo 2π.
template <typename OutputMap>
std::vector<double> OutputRate(OutputMap output, const std::vector<Pose>& poses,
                               const std::vector<VelocityCommand>& commands, const std::vector<bool>& is_angle,
                               double h = 1e-4) {
  for (const auto& c : commands) h = std::min(h, 1e-3 / std::max(1e-9, std::abs(c.omega)));
  auto central = [&](double step) {
    std::vector<Pose> forward(poses.size()), backward(poses.size());
    for (size_t i = 0; i < poses.size(); ++i) {
      forward[i] = StepUnicycle(poses[i], commands[i], step);
      backward[i] = StepUnicycle(poses[i], commands[i], -step);
    }
    const std::vector<double> plus = output(forward);
    const std::vector<double> minus = output(backward);
    std::vector<double> rate(plus.size());
    for (size_t k = 0; k < plus.size(); ++k) {
      const double difference = is_angle[k] ? WrapAngle(plus[k] - minus[k]) : plus[k] - minus[k];
      rate[k] = difference / (2.0 * step);
    }
    return rate;
  };
  const std::vector<double> coarse = central(h);
  std::vector<double> fine = central(0.5 * h);
  for (size_t k = 0; k < fine.size(); ++k) fine[k] = (4.0 * fine[k] - coarse[k]) / 3.0;
  return fine;
}

/// Least-squares slope of log|e| against t over the samples with |e| above
/// `floor` (so that round-off at the end does not bend the fit): the
/// exponential rate is minus this slope.
inline double FittedDecayRate(const std::vector<double>& times, const std::vector<double>& errors,
                              double floor = 1e-9) {
  double n = 0, st = 0, sy = 0, stt = 0, sty = 0;
  for (size_t i = 0; i < times.size(); ++i) {
    if (!(std::abs(errors[i]) > floor)) continue;
    const double y = std::log(std::abs(errors[i]));
    n += 1;
    st += times[i];
    sy += y;
    stt += times[i] * times[i];
    sty += times[i] * y;
  }
  if (n < 3) return std::nan("");
  return -(n * sty - st * sy) / (n * stt - st * st);
}

}  // namespace omniform::controllers::testing
