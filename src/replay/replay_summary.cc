#include "omniform/replay/replay_summary.h"

#include <opencv2/core/persistence.hpp>

#include <cstdarg>
#include <cstdio>

namespace omniform::replay {

namespace {

std::string Format(const char* format, ...) __attribute__((format(printf, 1, 2)));

std::string Format(const char* format, ...) {
  char text[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(text, sizeof(text), format, args);
  va_end(args);
  return text;
}

}  // namespace

bool ReplaySummary::Identical() const { return replay::Identical(channels) && unanswered.empty() && handler_errors == 0; }

ReplaySummary Summarize(const LoggedRun& log, const ReplayResult& result, const std::vector<ChannelDiff>& diffs,
                        const std::string& scenario, const std::string& config_source) {
  ReplaySummary s;
  s.log = log.path;
  s.scenario = scenario;
  s.config = config_source;
  for (const auto& [robot, ticks] : result.scope.ticks) s.robots.push_back(robot);
  s.channels = diffs;
  s.log_problems = log.problems;
  if (log.rejected > 0) s.log_problems.push_back(std::to_string(log.rejected) + " messages do not decode");
  for (const auto& [robot, ticks] : log.refused_frames) {
    s.log_problems.push_back(Format("R%d: %zu frames damaged (their tick or time is not the log's), not replayed: "
                                    "first at tick %lld",
                                    robot, ticks.size(), static_cast<long long>(ticks.front())));
  }
  if (!log.ended) s.log_problems.push_back("the end of the run (SIM.CLOCK with running = false) is not in the log");
  if (result.frames_unreadable > 0) {
    s.log_problems.push_back(std::to_string(result.frames_unreadable) + " frames could not be read back");
  }
  s.log_complete = log.Complete() && result.frames_unreadable == 0;
  s.ticks_replayed = result.ticks_replayed;
  s.first_open_tick = result.first_open_tick;
  s.frames_fed = result.frames_fed;
  s.wall_seconds = result.wall_seconds;
  s.handler_errors = result.handler_errors;
  s.formations_relayed = result.formations_relayed;
  for (const auto& [robot, ticks] : result.unanswered) {
    if (!ticks.empty()) s.unanswered.push_back({robot, static_cast<int64_t>(ticks.size()), ticks.front()});
  }
  return s;
}

std::string FormatSummary(const ReplaySummary& s, bool channels_table) {
  std::string text;
  const double rate = s.wall_seconds > 0 ? static_cast<double>(s.ticks_replayed) / s.wall_seconds : 0.0;
  std::string robots;
  for (int r : s.robots) robots += (robots.empty() ? "R" : ", R") + std::to_string(r);
  text += Format("formation_replay: %s: '%s' (%s), %s: %lld ticks, %lld frames in %.2f s (%.1f ticks/s)\n",
                 s.log.c_str(), s.scenario.c_str(), s.config.c_str(), robots.c_str(),
                 static_cast<long long>(s.ticks_replayed), static_cast<long long>(s.frames_fed), s.wall_seconds,
                 rate);
  if (channels_table) {
    text += Format("%-20s %9s %9s %10s  %s\n", "channel", "compared", "differ", "first tick", "first difference");
    for (const ChannelDiff& d : s.channels) {
      text += Format("%-20s %9lld %9lld %10s  %s\n", d.channel.c_str(), static_cast<long long>(d.compared),
                     static_cast<long long>(d.differing),
                     d.first_tick >= 0 ? std::to_string(d.first_tick).c_str() : "-", d.first_detail.c_str());
    }
  }
  for (const ReplaySummary::Unanswered& u : s.unanswered) {
    text += Format("R%d did not answer %lld ticks within the timeout, the first at tick %lld\n", u.robot,
                   static_cast<long long>(u.count), static_cast<long long>(u.first_tick));
  }
  if (s.handler_errors > 0) {
    text += Format("%llu exceptions escaped the replayed agents' handlers\n",
                   static_cast<unsigned long long>(s.handler_errors));
  }
  if (s.first_open_tick >= 0) {
    text += Format("the log ends inside tick %lld: replayed up to the tick before\n",
                   static_cast<long long>(s.first_open_tick));
  }
  for (const std::string& p : s.log_problems) text += "log: " + p + "\n";
  int64_t differing = 0;
  for (const ChannelDiff& d : s.channels) differing += d.differing;
  if (s.Identical()) {
    text += s.Passed() ? "identical: every output of every replayed tick is bit for bit the logged one\n"
                       : "identical on what could be replayed, but the log is incomplete\n";
  } else {
    text += Format("DIFFERENT: %lld differing outputs\n", static_cast<long long>(differing));
  }
  return text;
}

bool WriteSummaryJson(const ReplaySummary& s, const std::string& path) {
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_JSON);
    if (!fs.isOpened()) return false;
    fs << "log" << s.log << "scenario" << s.scenario << "config" << s.config;
    fs << "robots" << "[";
    for (int r : s.robots) fs << r;
    fs << "]";
    fs << "ticks_replayed" << static_cast<int>(s.ticks_replayed);
    fs << "first_open_tick" << static_cast<int>(s.first_open_tick);
    fs << "frames_fed" << static_cast<int>(s.frames_fed);
    fs << "wall_s" << s.wall_seconds;
    fs << "ticks_per_s" << (s.wall_seconds > 0 ? static_cast<double>(s.ticks_replayed) / s.wall_seconds : 0.0);
    fs << "identical" << static_cast<int>(s.Identical());
    fs << "log_complete" << static_cast<int>(s.log_complete);
    fs << "log_problems" << "[";
    for (const std::string& p : s.log_problems) fs << p;
    fs << "]";
    fs << "handler_errors" << static_cast<int>(s.handler_errors);
    fs << "formations_relayed" << static_cast<int>(s.formations_relayed);
    fs << "channels" << "[";
    for (const ChannelDiff& d : s.channels) {
      fs << "{" << "robot" << d.robot << "channel" << d.channel << "compared" << static_cast<int>(d.compared)
         << "differing" << static_cast<int>(d.differing) << "first_tick" << static_cast<int>(d.first_tick)
         << "first_detail" << d.first_detail << "}";
    }
    fs << "]";
    fs << "unanswered" << "[";
    for (const ReplaySummary::Unanswered& u : s.unanswered) {
      fs << "{" << "robot" << u.robot << "count" << static_cast<int>(u.count) << "first_tick"
         << static_cast<int>(u.first_tick) << "}";
    }
    fs << "]";
    fs.release();
    return true;
  } catch (const cv::Exception&) {
    return false;
  }
}

}  // namespace omniform::replay
