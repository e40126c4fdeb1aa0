// Control-law steps against the textbook form of the same law.
//
// Ours: SB_ijC (eq. 3) with G1⁻¹ in closed form, the singularity test and
// the NaN guard; the convoy of 1000 robots computes each link's relative
// state from the world poses and steps the chain in one pass
// (ConvoyControlFromPoses: one sincos, atan2 and sqrt per robot), feeding each
// robot's command forward to the next (convoy_controller.h).
// Peer: the same law as a textbook writes it, u = G⁻¹ (p − F) with G and the
// vectors as dynamic Eigen::MatrixXd / VectorXd and G.inverse(), on relative
// states from SeparationBearingFromPoses — same poses, same answers (checked
// to 1e-9 relative, or the bench fails).
#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/benchmark.h"
#include "omniform/controllers/convoy_controller.h"
#include "omniform/controllers/separation_bearing_controller.h"

namespace omniform::bench {
namespace {

using controllers::ControllerGains;
using controllers::ControlOutput;
using controllers::Pose;
using controllers::SeparationBearingState;
using controllers::SeparationBearingTarget;
using controllers::VelocityCommand;
using Steady = std::chrono::steady_clock;

constexpr double kPi = 3.14159265358979323846;

// The textbook eq. 3: build G1, F1, p1 as dense matrices and invert G1.
VelocityCommand TextbookSeparationBearing(const SeparationBearingState& s, const SeparationBearingTarget& desired,
                                          const VelocityCommand& leader, const ControllerGains& gains) {
  const double gamma = s.bearing + s.relative_heading;
  Eigen::MatrixXd g(2, 2);
  g << std::cos(gamma), gains.d * std::sin(gamma), -std::sin(gamma) / s.separation,
      gains.d * std::cos(gamma) / s.separation;
  Eigen::VectorXd f(2);
  f << -leader.v * std::cos(s.bearing), leader.v * std::sin(s.bearing) / s.separation - leader.omega;
  Eigen::VectorXd p(2);
  p << gains.k1 * (desired.separation - s.separation), gains.k2 * controllers::WrapAngle(desired.bearing - s.bearing);
  const Eigen::VectorXd u = g.inverse() * (p - f);
  return {u(0), u(1)};
}

void CheckSame(const VelocityCommand& ours, const VelocityCommand& peer, const char* what) {
  auto close = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b)); };
  if (!close(ours.v, peer.v) || !close(ours.omega, peer.omega)) {
    throw std::runtime_error(std::string(what) + ": peer's answer differs: (" + std::to_string(ours.v) + ", " +
                             std::to_string(ours.omega) + ") vs (" + std::to_string(peer.v) + ", " +
                             std::to_string(peer.omega) + ")");
  }
}

template <typename Fn>
double BestMicroseconds(Fn fn, int repeats) {
  double best = 1e300;
  for (int round = 0; round < 7; ++round) {
    const auto start = Steady::now();
    for (int i = 0; i < repeats; ++i) fn();
    best = std::min(best, std::chrono::duration<double, std::micro>(Steady::now() - start).count() / repeats);
  }
  return best;
}

volatile double g_sink = 0;  // keeps the optimizer from dropping the work

std::vector<Result> ControllerBenchmarks() {
  std::vector<Result> results;
  const ControllerGains gains{1.0, 1.0, 1.0, 0.25};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);

  // ---- one controller step, over 1024 varied states so that neither side
  // is timed on one cached input.
  {
    std::vector<SeparationBearingState> states(1024);
    for (auto& s : states) s = {1.0 + 0.5 * unit(rng), kPi + 0.5 * unit(rng), 0.5 * unit(rng)};
    const SeparationBearingTarget desired{1.0, kPi};
    const VelocityCommand leader{0.3, 0.1};
    for (const auto& s : states) {
      CheckSame(controllers::SeparationBearingControl(s, desired, leader, gains).command,
                TextbookSeparationBearing(s, desired, leader, gains), "sbc_step");
    }
    const double ours = BestMicroseconds(
        [&] {
          double sum = 0;
          for (const auto& s : states) sum += controllers::SeparationBearingControl(s, desired, leader, gains).command.v;
          g_sink = sum;
        },
        200) / static_cast<double>(states.size());
    const double peer = BestMicroseconds(
        [&] {
          double sum = 0;
          for (const auto& s : states) sum += TextbookSeparationBearing(s, desired, leader, gains).v;
          g_sink = sum;
        },
        200) / static_cast<double>(states.size());
    results.push_back({"controllers_sbc_step", ours, peer, "same law, Eigen::MatrixXd G1.inverse()",
                       "us per SB_ijC step"});
  }

  // ---- 1000 robots in a convoy: relative states from poses + the chain.
  {
    constexpr int kRobots = 1000;
    std::vector<Pose> poses{{0, 0, 0}};
    for (int i = 1; i < kRobots; ++i) {
      poses.push_back(controllers::FollowerPoseFromSeparationBearing(
          poses.back(), {0.5 + 0.05 * unit(rng), kPi + 0.05 * unit(rng), 0.05 * unit(rng)}, gains.d));
    }
    const std::vector<SeparationBearingTarget> desired{{0.5, kPi}};
    const VelocityCommand leader{0.3, 0.0};
    std::vector<SeparationBearingState> links;
    std::vector<ControlOutput> outputs;
    auto ours_step = [&] { controllers::ConvoyControlFromPoses(poses, desired, leader, gains, links, outputs); };
    std::vector<SeparationBearingState> peer_links(kRobots - 1);
    std::vector<VelocityCommand> peer_commands(kRobots - 1);
    auto peer_step = [&] {
      VelocityCommand ahead = leader;
      for (int k = 0; k + 1 < kRobots; ++k) {
        peer_links[k] = controllers::SeparationBearingFromPoses(poses[k], poses[k + 1], gains.d);
        peer_commands[k] = TextbookSeparationBearing(peer_links[k], desired[0], ahead, gains);
        ahead = peer_commands[k];
      }
    };
    ours_step();
    peer_step();
    for (int k = 0; k + 1 < kRobots; ++k) {
      if (outputs[k].status != controllers::ControlStatus::kOk) throw std::runtime_error("convoy: a link is singular");
      CheckSame(outputs[k].command, peer_commands[k], "convoy_1000");
    }
    const double ours = BestMicroseconds(
        [&] {
          ours_step();
          g_sink = outputs.back().command.v;
        },
        50) / (kRobots - 1);
    const double peer = BestMicroseconds(
        [&] {
          peer_step();
          g_sink = peer_commands.back().v;
        },
        50) / (kRobots - 1);
    results.push_back({"controllers_convoy_1000", ours, peer,
                       "same chain, Eigen::MatrixXd G1.inverse() per robot", "us per robot-step, 1000 robots"});
  }
  return results;
}

const Registrar kRegistrar("controllers", ControllerBenchmarks);

}  // namespace
}  // namespace omniform::bench
