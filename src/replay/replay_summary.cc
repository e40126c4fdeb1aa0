#include "omniform/replay/replay_summary.h"

#include <cstdarg>
#include <cstdio>

#include "omniform/report/json_writer.h"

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
  if (log.rejected > 0) {
    std::string channels;
    for (const auto& [channel, count] : log.rejected_by_channel) {
      channels += (channels.empty() ? ": " : ", ") + channel + " " + std::to_string(count);
    }
    s.log_problems.push_back(std::to_string(log.rejected) + " messages do not decode" + channels);
  }
  for (const auto& [robot, ticks] : result.undecodable_frames) {
    s.log_problems.push_back(Format("R%d: %zu logged JPEG frames do not decode (the recorder writes decodable ones), "
                                    "first at tick %lld",
                                    robot, ticks.size(), static_cast<long long>(ticks.front())));
  }
  s.comparable = !log.frames_lossy;
  for (const auto& [robot, ticks] : result.inputs_missing) {
    s.notes.push_back(Format("R%d: %zu ticks lack another robot's DETECTIONS in the log: their commands were not "
                             "waited for, first at tick %lld",
                             robot, ticks.size(), static_cast<long long>(ticks.front())));
  }
  for (const auto& [robot, tick] : result.unresponsive_from) {
    s.notes.push_back(Format("R%d declared unresponsive after %d unanswered ticks: not waited for from tick %lld on",
                             robot, kUnansweredBeforeUnresponsive, static_cast<long long>(tick)));
  }
  for (const auto& [robot, ticks] : log.refused_frames) {
    s.log_problems.push_back(Format("R%d: %zu frames damaged (their tick or time is not the log's), not replayed: "
                                    "first at tick %lld",
                                    robot, ticks.size(), static_cast<long long>(ticks.front())));
  }
  if (!log.ended) s.log_problems.push_back("the end of the run (SIM.CLOCK with running = false) is not in the log");
  if (result.frames_unreadable > 0) {
    s.log_problems.push_back(std::to_string(result.frames_unreadable) + " frames could not be read back");
  }
  s.log_complete = log.Complete() && result.frames_unreadable == 0 && result.undecodable_frames.empty();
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
  for (const std::string& note : s.notes) text += note + "\n";
  for (const std::string& p : s.log_problems) text += "log: " + p + "\n";
  int64_t differing = 0;
  for (const ChannelDiff& d : s.channels) differing += d.differing;
  if (!s.comparable) {
    text += Format("not comparable: frames logged lossy (JPEG) while the robots saw them raw; the replay perceived "
                   "the decoded JPEG, so %lld of its outputs differ from the live run's, as they may; %s\n",
                   static_cast<long long>(differing),
                   s.Passed() ? "every tick was answered" : "the replay did not run through");
  } else if (s.Identical()) {
    text += s.Passed() ? "identical: every output of every replayed tick is bit for bit the logged one\n"
                       : "identical on what could be replayed, but the log is incomplete\n";
  } else {
    text += Format("DIFFERENT: %lld differing outputs\n", static_cast<long long>(differing));
  }
  return text;
}

bool WriteSummaryJson(const ReplaySummary& s, const std::string& path) {
  report::JsonWriter json;
  json.BeginObject();
  json.Member("log", s.log).Member("scenario", s.scenario).Member("config", s.config);
  json.Key("robots").BeginArray();
  for (int r : s.robots) json.Value(r);
  json.EndArray();
  json.Member("ticks_replayed", s.ticks_replayed);
  json.Member("first_open_tick", s.first_open_tick);
  json.Member("frames_fed", s.frames_fed);
  json.Member("wall_s", s.wall_seconds);
  json.Member("ticks_per_s", s.wall_seconds > 0 ? static_cast<double>(s.ticks_replayed) / s.wall_seconds : 0.0);
  json.Member("identical", s.Identical());
  json.Member("comparable", s.comparable);
  json.Member("log_complete", s.log_complete);
  json.Key("log_problems").BeginArray();
  for (const std::string& p : s.log_problems) json.Value(p);
  json.EndArray();
  json.Member("handler_errors", s.handler_errors);
  json.Member("formations_relayed", s.formations_relayed);
  json.Key("channels").BeginArray();
  for (const ChannelDiff& d : s.channels) {
    json.BeginObject()
        .Member("robot", d.robot)
        .Member("channel", d.channel)
        .Member("compared", d.compared)
        .Member("differing", d.differing)
        .Member("first_tick", d.first_tick)
        .Member("first_detail", d.first_detail)
        .EndObject();
  }
  json.EndArray();
  json.Key("unanswered").BeginArray();
  for (const ReplaySummary::Unanswered& u : s.unanswered) {
    json.BeginObject().Member("robot", u.robot).Member("count", u.count).Member("first_tick", u.first_tick).EndObject();
  }
  json.EndArray();
  json.EndObject();
  return report::WriteJsonFile(json, path);
}

}  // namespace omniform::replay
