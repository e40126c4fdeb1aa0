// formation_sweep CONFIG --seeds N: the scenario once per seed, to see how
// often the closed loop succeeds (the verdict of report/run_metrics.h) over
// the random sources a seed drives — perception noise, corrupted frames and,
// with --vary-start, the initial conditions of the paper's Remark 6.
//
//   formation_sweep CONFIG --seeds N [--first-seed K] [--jobs J] [--duration S]
//                   [--vary-start X_M,Y_M,THETA_DEG] [--corruption F] [--out DIR]
//                   [--frames raw|jpeg] [--keep-logs] [--timeout S]
//
// Each seed S in K … K+N−1 is one child process, the formation_sim next to
// this binary: `formation_sim CONFIG --inproc --quiet --seed S --metrics
// DIR/runs/seed_S.json` (in-process over memq://, lockstep), plus --duration,
// --vary-start, --corruption (the fraction of corrupted frames, in [0, 1]:
// formation_sim's, recorded as sweep.json's "corruption"), --frames as given
// and `--log DIR/runs/seed_S.lcm` with
// --keep-logs. J children run at once (default: the number of cores). A
// child that outlives --timeout (default 10 × duration + 60 s: a run at a
// tenth of real time — a sanitizer build, a busy machine — is slow, not
// hung) is killed and counted as
// failed to run, as is one that exits non-zero, dies of a signal or leaves no
// metrics. What a child wrote on stderr is kept in DIR/runs/seed_S.stderr.txt
// when it is not empty.
//
// Writes DIR/sweep.json, sweep.csv and sweep.png (report/sweep_results.h;
// DIR defaults to out/sweep/<scenario name>), a progress line on stderr and
// the summary table on stdout. SIGINT/SIGTERM stop the sweep: the running
// children are stopped and counted as failed to run, the files written for
// what finished.
//
// Exit codes: 0 every run ran (whatever its verdict); 1 a run failed to run;
// 2 bad arguments or config.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "cli/command_line.h"
#include "omniform/config/scenario_config.h"
#include "omniform/report/sweep_results.h"

extern char** environ;

namespace {

namespace report = omniform::report;

const char* kKeys =
    "{@config    |       | scenario YAML (see configs/README.md)}"
    "{seeds      |       | number of runs N >= 1 (seeds K .. K+N-1)}"
    "{first-seed |       | the first seed K >= 0 (default 1)}"
    "{jobs       |       | runs at once, J >= 1 (default: the number of cores)}"
    "{duration   |       | simulated seconds of each run (default: the config's run.duration_s)}"
    "{vary-start |       | X_M,Y_M,THETA_DEG: each run's starts drawn within +-X m, +-Y m, +-THETA deg (formation_sim)}"
    "{corruption |       | F in [0, 1]: each run's fraction of corrupted frames (default: the config's sensing.corruption_fraction)}"
    "{out        |       | output directory (default out/sweep/<scenario name>)}"
    "{frames     |       | how R<i>.IMAGE travels in each run: raw or jpeg (formation_sim's default: raw)}"
    "{keep-logs  | false | also record each run's LCM log as runs/seed_<S>.lcm (frames JPEG-encoded, as formation_sim --log-frames jpeg)}"
    "{timeout    |       | wall seconds a run may take before it is killed (default 10 x duration + 60)}";

constexpr const char* kProgram = "formation_sweep";
// Options that take a value, for counting the positional arguments.
constexpr const char* kValued[] = {"seeds", "first-seed", "jobs",   "duration", "vary-start",
                                   "corruption", "out", "frames", "timeout"};

std::atomic<int> stop_signal{0};
extern "C" void OnStopSignal(int signal_number) { stop_signal.store(signal_number); }

using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

bool BadArgument(const std::string& option, const std::string& value, const char* expected) {
  std::fprintf(stderr, "%s: --%s %s: expected %s\n", kProgram, option.c_str(), value.c_str(), expected);
  return false;
}

/// A whole number >= `low` written in full ("12", not "12x" or "1e3").
bool ParseWhole(const std::string& option, const std::string& text, long low, long* value) {
  errno = 0;
  char* end = nullptr;
  const long parsed = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || end == text.c_str() || *end != '\0' || errno != 0 || parsed < low || parsed > 1'000'000'000) {
    return BadArgument(option, text, low == 0 ? "a whole number >= 0" : "a whole number >= 1");
  }
  *value = parsed;
  return true;
}

/// Seconds > 0, finite, written in full.
bool ParseSeconds(const std::string& option, const std::string& text, double* value) {
  char* end = nullptr;
  const double parsed = std::strtod(text.c_str(), &end);
  if (text.empty() || end == text.c_str() || *end != '\0' || !std::isfinite(parsed) || !(parsed > 0)) {
    return BadArgument(option, text, "seconds > 0");
  }
  *value = parsed;
  return true;
}

/// A fraction in [0, 1], written in full (formation_sim parses it again, the same way).
bool ParseFraction(const std::string& option, const std::string& text, double* value) {
  char* end = nullptr;
  const double parsed = std::strtod(text.c_str(), &end);
  if (text.empty() || end == text.c_str() || *end != '\0' || !(parsed >= 0.0 && parsed <= 1.0)) {
    return BadArgument(option, text, "a fraction in [0, 1]");
  }
  *value = parsed;
  return true;
}

/// X,Y,THETA: three numbers >= 0 (formation_sim parses them again, the same way).
bool CheckStartBounds(const std::string& text) {
  const char* at = text.c_str();
  for (int k = 0; k < 3; ++k) {
    char* end = nullptr;
    const double value = std::strtod(at, &end);
    if (end == at || !std::isfinite(value) || value < 0) return false;
    at = end;
    if (k < 2 && *at++ != ',') return false;
  }
  return *at == '\0';
}

/// Arguments that are neither an option nor an option's value.
int CountPositional(int argc, char** argv) {
  int count = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool negative_number = arg.size() > 1 && arg[0] == '-' && std::isdigit(static_cast<unsigned char>(arg[1]));
    if (arg.size() < 2 || arg[0] != '-' || negative_number) {
      ++count;
      continue;
    }
    const std::string body = arg.substr(arg.find_first_not_of('-'));
    if (body.find('=') != std::string::npos) continue;
    for (const char* valued : kValued) {
      if (body == valued) {
        ++i;  // its value
        break;
      }
    }
  }
  return count;
}

/// The formation_sim next to this executable.
std::string SimulatorPath() {
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  return error ? std::string() : (self.parent_path() / "formation_sim").string();
}

struct Settings {
  std::string config_path;
  std::string scenario;
  int seeds = 0;
  int first_seed = 1;
  int jobs = 1;
  std::optional<double> duration;
  double simulated = 0.0;  // [s] each run's duration
  std::string vary_start;
  std::optional<double> corruption;  // sensing.corruption_fraction of every run
  std::string out;
  std::string frames;
  bool keep_logs = false;
  double timeout = 0.0;  // [s] wall
};

/// One child: the run of one seed.
struct Child {
  size_t index = 0;  // into SweepResults::runs
  pid_t pid = 0;
  Clock::time_point started;
  std::string metrics_path, stderr_path;
  bool killed_for_timeout = false;
  bool interrupted = false;
};

std::vector<std::string> ChildArguments(const Settings& settings, const std::string& simulator, int seed,
                                        const std::string& metrics_path, const std::string& log_path) {
  std::vector<std::string> args = {simulator, settings.config_path, "--inproc", "--quiet",
                                   "--seed",  std::to_string(seed), "--metrics", metrics_path};
  if (settings.duration) {
    char text[32];
    std::snprintf(text, sizeof(text), "%.17g", *settings.duration);
    args.insert(args.end(), {"--duration", text});
  }
  if (!settings.vary_start.empty()) args.insert(args.end(), {"--vary-start", settings.vary_start});
  if (settings.corruption) {
    char text[32];
    std::snprintf(text, sizeof(text), "%.17g", *settings.corruption);
    args.insert(args.end(), {"--corruption", text});
  }
  if (!settings.frames.empty()) args.insert(args.end(), {"--frames", settings.frames});
  // A kept log's frames JPEG-encoded (formation_sim --log-frames jpeg): raw
  // YUYV frames are about 2 GB for each minute of a three-robot run, so a
  // sweep of raw logs fills a disk; JPEG keeps them replayable at a ninth.
  if (settings.keep_logs) args.insert(args.end(), {"--log", log_path, "--log-frames", "jpeg"});
  return args;
}

/// Starts a child with stdout and stderr into `stderr_path`, the default
/// disposition of the stop signals and none blocked; 0 when it cannot start.
pid_t Spawn(const std::vector<std::string>& args, const std::string& stderr_path) {
  const int fd = ::open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return 0;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fd, STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, fd, STDERR_FILENO);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  posix_spawnattr_setsigmask(&attributes, &none);
  posix_spawnattr_setsigdefault(&attributes, &defaults);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int status = posix_spawn(&pid, argv[0], &actions, &attributes, argv.data(), environ);
  posix_spawnattr_destroy(&attributes);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fd);
  return status == 0 ? pid : 0;
}

/// The child's exit turned into the run's result.
void Finish(const Child& child, int status, report::SweepRun* run) {
  run->wall_s = SecondsSince(child.started);
  if (child.killed_for_timeout) {
    char text[96];
    std::snprintf(text, sizeof(text), "killed after %.1f s of wall time (over --timeout)", run->wall_s);
    run->error = text;
  } else if (child.interrupted) {
    run->error = "stopped: the sweep was interrupted";
  } else if (WIFSIGNALED(status)) {
    run->error = std::string("formation_sim died of signal ") + std::to_string(WTERMSIG(status)) + " (" +
                 strsignal(WTERMSIG(status)) + ")";
  } else if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    run->error = "formation_sim exited with " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1);
  } else {
    std::string error;
    run->ran = report::ReadRunMetrics(child.metrics_path, run, &error);
    if (!run->ran) run->error = "no metrics: " + error;
  }
  std::error_code ignored;
  if (!run->ran) std::filesystem::remove(child.metrics_path, ignored);  // none, empty or partial
  if (!run->error.empty()) run->error += " (see " + child.stderr_path + ")";
  if (std::filesystem::file_size(child.stderr_path, ignored) == 0) {
    std::filesystem::remove(child.stderr_path, ignored);
    if (!run->error.empty()) run->error.resize(run->error.rfind(" (see "));
  }
}

void PrintProgress(const report::SweepResults& results, size_t done, Clock::time_point start, bool final) {
  static const bool terminal = ::isatty(STDERR_FILENO) != 0;
  int successes = 0, failed = 0;
  for (const auto& run : results.runs) {
    successes += run.ran && run.success.value_or(false);
    failed += !run.ran && (!run.error.empty());
  }
  std::fprintf(stderr, "%s%s: %zu/%zu runs done, %d successes, %d failed to run, %.1f s elapsed%s", terminal ? "\r" : "",
               kProgram, done, results.runs.size(), successes, failed, SecondsSince(start),
               terminal && !final ? "" : "\n");
  std::fflush(stderr);
}

/// Parses and checks the command line; an exit code when the sweep must not run.
std::optional<int> ParseSettings(int argc, char** argv, Settings* settings) {
  using omniform::cli::kExitBadInput;
  omniform::cli::CommandLine command_line(
      argc, argv, kKeys,
      "formation_sweep: run a scenario once per seed and summarise the verdicts (omniform). Usage: formation_sweep "
      "CONFIG --seeds N [--first-seed K] [--jobs J] [--duration S] [--vary-start X,Y,THETA] [--corruption F] "
      "[--out DIR] [--frames raw|jpeg] [--keep-logs] [--timeout S]");
  if (!command_line.Ok()) return command_line.ExitCode();
  settings->config_path = command_line.Positional(0);
  if (settings->config_path.empty()) {
    std::fprintf(stderr, "%s: a CONFIG file is required (see --help)\n", kProgram);
    return kExitBadInput;
  }
  if (CountPositional(argc, argv) > 1) {
    std::fprintf(stderr, "%s: one CONFIG only; unexpected extra arguments (see --help)\n", kProgram);
    return kExitBadInput;
  }
  if (!command_line.Has("seeds")) {
    std::fprintf(stderr, "%s: --seeds N is required\n", kProgram);
    return kExitBadInput;
  }
  long value = 0;
  if (!ParseWhole("seeds", command_line.Get<std::string>("seeds"), 1, &value)) return kExitBadInput;
  settings->seeds = static_cast<int>(value);
  if (command_line.Has("first-seed")) {
    if (!ParseWhole("first-seed", command_line.Get<std::string>("first-seed"), 0, &value)) return kExitBadInput;
    settings->first_seed = static_cast<int>(value);
  }
  if (static_cast<long>(settings->first_seed) + settings->seeds - 1 > 2'147'483'647L) {
    std::fprintf(stderr, "%s: --first-seed %d --seeds %d: the last seed does not fit an int\n", kProgram,
                 settings->first_seed, settings->seeds);
    return kExitBadInput;
  }
  settings->jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (command_line.Has("jobs")) {
    if (!ParseWhole("jobs", command_line.Get<std::string>("jobs"), 1, &value)) return kExitBadInput;
    settings->jobs = static_cast<int>(value);
  }
  settings->jobs = std::min(settings->jobs, settings->seeds);
  if (command_line.Has("duration")) {
    double duration = 0.0;
    if (!ParseSeconds("duration", command_line.Get<std::string>("duration"), &duration)) return kExitBadInput;
    settings->duration = duration;
  }
  if (command_line.Has("vary-start")) {
    settings->vary_start = command_line.Get<std::string>("vary-start");
    if (!CheckStartBounds(settings->vary_start)) {
      BadArgument("vary-start", settings->vary_start, "X_M,Y_M,THETA_DEG, three numbers >= 0");
      return kExitBadInput;
    }
  }
  if (command_line.Has("corruption")) {
    double corruption = 0.0;
    if (!ParseFraction("corruption", command_line.Get<std::string>("corruption"), &corruption)) return kExitBadInput;
    settings->corruption = corruption;
  }
  if (command_line.Has("frames")) {
    settings->frames = command_line.Get<std::string>("frames");
    if (settings->frames != "raw" && settings->frames != "jpeg") {
      BadArgument("frames", settings->frames, "raw or jpeg");
      return kExitBadInput;
    }
  }
  settings->keep_logs = command_line.Get<bool>("keep-logs");
  try {
    const omniform::config::ScenarioConfig scenario = omniform::config::LoadScenarioConfig(settings->config_path);
    settings->scenario = scenario.name;
    settings->simulated = settings->duration.value_or(scenario.run.duration);
  } catch (const omniform::config::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitBadInput;
  }
  // A run at a tenth of real time (a sanitizer build, a machine busy with
  // other sweeps) is slow, not hung: only a run slower than that is killed.
  settings->timeout = 10.0 * settings->simulated + 60.0;
  if (command_line.Has("timeout") &&
      !ParseSeconds("timeout", command_line.Get<std::string>("timeout"), &settings->timeout)) {
    return kExitBadInput;
  }
  settings->out = command_line.Has("out") ? command_line.Get<std::string>("out") : "out/sweep/" + settings->scenario;
  return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace omniform;
  Settings settings;
  if (const std::optional<int> exit_code = ParseSettings(argc, argv, &settings)) return *exit_code;

  const std::string simulator = SimulatorPath();
  if (simulator.empty() || ::access(simulator.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "%s: no formation_sim next to this binary (%s)\n", kProgram,
                 simulator.empty() ? "/proc/self/exe unreadable" : simulator.c_str());
    return cli::kExitRunFailed;
  }
  const std::string runs_dir = settings.out + "/runs";
  std::error_code error;
  std::filesystem::create_directories(runs_dir, error);
  if (error || !std::filesystem::is_directory(runs_dir)) {
    std::fprintf(stderr, "%s: --out %s: cannot create the directory%s%s\n", kProgram, settings.out.c_str(),
                 error ? ": " : "", error ? error.message().c_str() : "");
    return cli::kExitBadInput;
  }

  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);

  report::SweepResults results;
  results.scenario = settings.scenario;
  results.config = settings.config_path;
  results.first_seed = settings.first_seed;
  results.corruption = settings.corruption;
  for (int k = 0; k < settings.seeds; ++k) results.runs.push_back({});
  for (int k = 0; k < settings.seeds; ++k) results.runs[static_cast<size_t>(k)].seed = settings.first_seed + k;

  std::fprintf(stderr, "%s: '%s', seeds %d..%d, %d at a time, %.1f s simulated each, timeout %.3g s, into %s\n",
               kProgram, settings.scenario.c_str(), settings.first_seed, settings.first_seed + settings.seeds - 1,
               settings.jobs, settings.simulated, settings.timeout, settings.out.c_str());
  const Clock::time_point start = Clock::now();
  std::vector<Child> running;
  size_t next = 0, done = 0;
  bool stopping = false;
  while (done < results.runs.size()) {
    if (stop_signal.load() != 0 && !stopping) {
      stopping = true;
      std::fprintf(stderr, "\n%s: %s: stopping the %zu running children\n", kProgram, strsignal(stop_signal.load()),
                   running.size());
      for (Child& child : running) {
        child.interrupted = true;
        ::kill(child.pid, SIGTERM);
      }
    }
    // Start children while there is room.
    while (!stopping && running.size() < static_cast<size_t>(settings.jobs) && next < results.runs.size()) {
      Child child;
      child.index = next++;
      const int seed = results.runs[child.index].seed;
      const std::string stem = runs_dir + "/seed_" + std::to_string(seed);
      child.metrics_path = stem + ".json";
      child.stderr_path = stem + ".stderr.txt";
      std::filesystem::remove(child.metrics_path, error);  // never read a stale one
      child.started = Clock::now();
      child.pid = Spawn(ChildArguments(settings, simulator, seed, child.metrics_path, stem + ".lcm"), child.stderr_path);
      if (child.pid == 0) {
        results.runs[child.index].error = "cannot start " + simulator + ": " + std::strerror(errno);
        ++done;
        PrintProgress(results, done, start, done == results.runs.size());
        continue;
      }
      running.push_back(child);
    }
    if (stopping && running.empty()) {
      for (size_t k = next; k < results.runs.size(); ++k) results.runs[k].error = "not started: the sweep was interrupted";
      done = results.runs.size();
      break;
    }
    // Reap what ended; kill what overran.
    for (auto it = running.begin(); it != running.end();) {
      int status = 0;
      const pid_t reaped = ::waitpid(it->pid, &status, WNOHANG);
      if (reaped == it->pid) {
        Finish(*it, status, &results.runs[it->index]);
        ++done;
        it = running.erase(it);
        PrintProgress(results, done, start, done == results.runs.size());
        continue;
      }
      const double elapsed = SecondsSince(it->started);
      if (!it->killed_for_timeout && elapsed > settings.timeout) {
        it->killed_for_timeout = true;
        ::kill(it->pid, SIGKILL);
      } else if (it->interrupted && elapsed > settings.timeout) {
        ::kill(it->pid, SIGKILL);  // it did not stop on SIGTERM
      }
      ++it;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }

  int exit_code = results.FailedToRun() > 0 ? cli::kExitRunFailed : cli::kExitOk;
  const std::string json = settings.out + "/sweep.json", csv = settings.out + "/sweep.csv",
                    png = settings.out + "/sweep.png";
  for (const auto& [path, written] : {std::pair<std::string, bool>{json, report::WriteSweepJson(results, json)},
                                      std::pair<std::string, bool>{csv, report::WriteSweepCsv(results, csv)},
                                      std::pair<std::string, bool>{png, report::WriteSweepFigure(results, png)}}) {
    if (!written) {
      std::fprintf(stderr, "%s: %s: cannot be written\n", kProgram, path.c_str());
      exit_code = cli::kExitRunFailed;
    }
  }
  std::printf("%s", report::SweepSummary(results).c_str());
  std::printf("sweep: %s, %s, %s\n", json.c_str(), csv.c_str(), png.c_str());
  return exit_code;
}
