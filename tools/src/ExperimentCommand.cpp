// travex experiment: the paper's evaluation (Table 5) on one world. Every exploration and tour runs
// as its own `travex explore` / `travex tour` process (isolated, reproducible by its seed), J at a
// time; the results are aggregated into report.json and report.md.

#include <fcntl.h>
#include <pthread.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "Command.hpp"
#include "Common.hpp"
#include "DieOfSignal.hpp"
#include "WorldParams.hpp"
#include "travex/core/AtomicFile.hpp"
#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"
#include "travex/core/Progress.hpp"
#include "travex/core/Statistics.hpp"
#include "travex/robot/Explorer.hpp"
#include "travex/robot/Figures.hpp"
#include "travex/robot/World.hpp"

extern char** environ;

namespace travex::tools {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// Whether two runs' effective parameters give the same run: all of them but `threads`, which by
/// design changes no result (so a resume on another number of threads, or of runs recorded
/// before the parameter existed, keeps them).
bool sameRun(json a, json b) {
  if (a.is_object()) a.erase("threads");
  if (b.is_object()) b.erase("threads");
  return a == b;
}

/// One child process of the experiment and the jobs it waits for.
struct Job {
  std::vector<std::string> args;  ///< argv after the executable
  fs::path dir;                   ///< its --out folder (summary.json lands there)
  std::vector<int> after;         ///< indices of jobs that must succeed first
  int status = -1;                ///< exit code once finished; -2 skipped
  bool kept = false;              ///< --resume kept an earlier experiment's finished run
  std::string error;              ///< why it could not start (its folder or the spawn)
  /// The effective parameters the run records in its summary.json; --resume keeps a finished
  /// run only when they match (a run made under other --set/--config/--profile is redone).
  json parameters;
  /// What the run is (world, method or tour and navigator, seed): keys its summary.json must
  /// hold with these values for --resume to keep it. Two worlds of the same resolution,
  /// footprint, sensor and gaits give the same parameters, so the parameters alone kept another
  /// world's runs as this world's; the world's digest (World::digest) tells an edited world.
  json identity = json::object();
};

/// Whether `summary` (a finished run's summary.json) records the run `job` would make.
bool sameJob(const json& summary, const Job& job) {
  if (!summary.is_object() || !summary.contains("parameters") ||
      !sameRun(summary["parameters"], job.parameters))
    return false;
  for (const auto& [key, value] : job.identity.items())
    if (!summary.contains(key) || summary[key] != value) return false;
  return true;
}

std::string selfExecutable() {
  std::vector<char> buf(4096);
  const ssize_t n = ::readlink("/proc/self/exe", buf.data(), buf.size() - 1);
  if (n <= 0) throw Error("cannot locate the travex executable (/proc/self/exe)");
  return std::string(buf.data(), static_cast<std::size_t>(n));
}

/// "SIGKILL" for 9 and so on: the signals a run is likely to die of; "" for others.
const char* signalName(int sig) {
  switch (sig) {
    case SIGHUP:
      return "SIGHUP";
    case SIGINT:
      return "SIGINT";
    case SIGQUIT:
      return "SIGQUIT";
    case SIGILL:
      return "SIGILL";
    case SIGABRT:
      return "SIGABRT";
    case SIGBUS:
      return "SIGBUS";
    case SIGFPE:
      return "SIGFPE";
    case SIGKILL:
      return "SIGKILL";
    case SIGSEGV:
      return "SIGSEGV";
    case SIGPIPE:
      return "SIGPIPE";
    case SIGALRM:
      return "SIGALRM";
    case SIGTERM:
      return "SIGTERM";
    case SIGXCPU:
      return "SIGXCPU";
    case SIGXFSZ:
      return "SIGXFSZ";
    default:
      return "";
  }
}

/// "signal 9 (SIGKILL)".
std::string describeSignal(int sig) {
  const std::string name = signalName(sig);
  return "signal " + std::to_string(sig) + (name.empty() ? "" : " (" + name + ")");
}

/// The signals that stop an experiment: each is passed on to the running children, which are
/// waited for, and then the experiment dies of it (the shell sees 128 + signal).
constexpr int kStopSignals[] = {SIGHUP, SIGINT, SIGTERM};

/// The write end of runAll's wake-up pipe, for the signal handler (-1 outside runAll).
volatile std::sig_atomic_t g_wake_fd = -1;

/// Only async-signal-safe calls: one byte, the signal's number, into the wake-up pipe; the
/// waiting loop of runAll does the rest.
extern "C" void onStopSignal(int sig) {
  const int saved = errno;
  const unsigned char b = static_cast<unsigned char>(sig);
  if (g_wake_fd >= 0) (void)!::write(g_wake_fd, &b, 1);
  errno = saved;
}

/// The running children of the experiment, so that a stop signal reaches them. A pid stays
/// registered until its child is waited for but not yet reaped (waitid WNOWAIT), so a kill()
/// through this registry never hits a recycled pid.
class Children {
 public:
  /// Registers a started child; one started after stop() is sent the stop signal at once.
  void add(pid_t pid) {
    std::lock_guard<std::mutex> lk(m_);
    pids_.insert(pid);
    if (signal_ != 0) ::kill(pid, signal_);
  }
  void remove(pid_t pid) {
    std::lock_guard<std::mutex> lk(m_);
    pids_.erase(pid);
  }
  /// Sends `sig` to every running child and to every child started from now on.
  void stop(int sig) {
    std::lock_guard<std::mutex> lk(m_);
    signal_ = sig;
    for (pid_t p : pids_) ::kill(p, sig);
  }
  /// The stop signal, 0 while running.
  int stopped() const {
    std::lock_guard<std::mutex> lk(m_);
    return signal_;
  }

 private:
  mutable std::mutex m_;
  std::set<pid_t> pids_;
  int signal_ = 0;
};

/// Appends one line to a run's log.txt (when its folder exists): why the experiment counts it
/// as failed, which the child could not write itself when it was killed.
void appendToLog(const Job& job, const std::string& line) {
  std::error_code probe;
  if (!fs::is_directory(job.dir, probe)) return;
  std::ofstream log(job.dir / "log.txt", std::ios::app);
  log << "travex experiment: " << line << "\n";
}

/// Runs `exe args…` with stdout/stderr to dir/log.txt; returns its exit code (128 + signal when
/// a signal killed it, with a line saying so appended to its log), or 126 (folder) and 127
/// (spawn) with `job.error` set when it cannot start. Runs in a worker thread, so it must not
/// throw: an exception there would terminate the whole experiment.
int runProcess(const std::string& exe, Job& job, Children& children) {
  std::error_code ec;
  // A run starts from an empty folder: what an earlier experiment left there (its summary.json
  // above all) must not be reported as this run's result if this run fails.
  std::error_code probe;  // is_directory sets it when the folder does not exist yet
  if (fs::is_directory(job.dir, probe)) fs::remove_all(job.dir, ec);
  if (!ec) fs::create_directories(job.dir, ec);
  if (ec) {
    job.error = "cannot create folder " + job.dir.string() + ": " + ec.message();
    return 126;
  }
  const std::string log = (job.dir / "log.txt").string();
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  std::vector<std::string> all{exe};
  all.insert(all.end(), job.args.begin(), job.args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    job.error = "cannot start " + exe + ": " + std::strerror(rc);
    appendToLog(job, job.error);
    return 127;
  }
  children.add(pid);
  // Wait without reaping, forget the pid, then reap: see Children.
  siginfo_t info{};
  while (::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOWAIT) < 0 && errno == EINTR) {
  }
  children.remove(pid);
  int st = 0;
  while (waitpid(pid, &st, 0) < 0) {
    if (errno != EINTR) {
      job.error = "cannot wait for " + job.dir.string() + "'s run: " + std::strerror(errno);
      appendToLog(job, job.error);
      return 127;
    }
  }
  if (WIFSIGNALED(st)) {
    const int stop = children.stopped();
    appendToLog(job, "this run was killed by " + describeSignal(WTERMSIG(st)) +
                         (stop != 0 ? ", the experiment being stopped by " + describeSignal(stop)
                                    : std::string()));
    return 128 + WTERMSIG(st);
  }
  const int code = WIFEXITED(st) ? WEXITSTATUS(st) : 128;
  if (code != 0) appendToLog(job, "this run exited with code " + std::to_string(code));
  return code;
}

json readJson(const fs::path& p);

/// Runs the jobs respecting `after`, `jobs` at a time. A job whose prerequisite failed is skipped.
/// With `resume`, a job whose folder already holds a readable summary.json (written atomically
/// at the end of a finished run) of the same run (sameJob), and whose prerequisites were kept
/// too, counts as done and is not run again.
///
/// SIGHUP, SIGINT or SIGTERM (unless ignored when the experiment started) stop it: no job is
/// started any more, the signal is passed on to the running children, they are waited for, and
/// then the experiment dies of that signal (the runs it finished are kept by a --resume). Sent
/// to the experiment alone, the signal used to leave its children running as orphans.
void runAll(std::vector<Job>& all, int jobs, bool progress, bool resume) {
  const std::string exe = selfExecutable();
  std::mutex m;
  std::condition_variable cv;
  std::vector<int> state(all.size(), 0);  // 0 waiting, 1 running, 2 done
  std::size_t done = 0;
  Children children;
  Progress bar("experiment runs", static_cast<double>(all.size()), progress);

  // The self-pipe: the handler writes a signal's number, the last worker to end a 0.
  int wake[2];
  if (::pipe2(wake, O_CLOEXEC) != 0)
    throw Error(std::string("cannot create a pipe: ") + std::strerror(errno));
  ::fcntl(wake[1], F_SETFL, O_NONBLOCK);  // a signal storm must not block the handler
  g_wake_fd = wake[1];
  std::vector<std::pair<int, struct sigaction>> previous;
  for (int sig : kStopSignals) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0 || old.sa_handler == SIG_IGN) continue;  // nohup
    struct sigaction sa {};
    sa.sa_handler = onStopSignal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    ::sigaction(sig, &sa, nullptr);
    previous.emplace_back(sig, old);
  }

  auto ready = [&](std::size_t i) {
    for (int d : all[i].after)
      if (state[static_cast<std::size_t>(d)] != 2) return false;
    return true;
  };
  int active = std::max(1, jobs);
  auto worker = [&] {
    std::unique_lock<std::mutex> lk(m);
    for (;;) {
      if (children.stopped() != 0) break;
      std::size_t pick = all.size();
      for (std::size_t i = 0; i < all.size(); ++i)
        if (state[i] == 0 && ready(i)) {
          pick = i;
          break;
        }
      if (pick == all.size()) {
        if (done == all.size()) break;
        cv.wait(lk);
        continue;
      }
      state[pick] = 1;
      bool skip = false;
      // A run is kept only when what it used is kept too: a tour of a model whose exploration
      // was just redone (under another --max-time, say) drives a model it never saw.
      bool inputs_kept = true;
      for (int d : all[pick].after) {
        skip = skip || all[static_cast<std::size_t>(d)].status != 0;
        inputs_kept = inputs_kept && all[static_cast<std::size_t>(d)].kept;
      }
      int rc = -2;
      if (!skip) {
        lk.unlock();
        const bool reuse =
            resume && inputs_kept && sameJob(readJson(all[pick].dir / "summary.json"), all[pick]);
        rc = reuse ? 0 : runProcess(exe, all[pick], children);
        lk.lock();
        all[pick].kept = reuse;
      }
      all[pick].status = rc;
      state[pick] = 2;
      ++done;
      bar.update(static_cast<double>(done));
      cv.notify_all();
    }
    if (--active == 0) {
      const unsigned char b = 0;
      (void)!::write(wake[1], &b, 1);
    }
  };
  std::vector<std::thread> pool;
  for (int i = 0; i < std::max(1, jobs); ++i) pool.emplace_back(worker);
  // Wait for the end of all workers, passing a stop signal on to the children meanwhile.
  int stop = 0;
  for (;;) {
    unsigned char b = 0;
    const ssize_t n = ::read(wake[0], &b, 1);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0 || b == 0) break;
    if (stop == 0) stop = b;
    children.stop(b);
    {
      std::lock_guard<std::mutex> lk(m);  // wakes the workers waiting for a job
    }
    cv.notify_all();
  }
  for (auto& t : pool) t.join();
  for (const auto& [sig, old] : previous) ::sigaction(sig, &old, nullptr);
  g_wake_fd = -1;
  // A signal caught after the last worker ended is still a stop, not lost in the pipe.
  ::fcntl(wake[0], F_SETFL, O_NONBLOCK);
  for (unsigned char b = 0; stop == 0 && ::read(wake[0], &b, 1) == 1;)
    if (b != 0) stop = b;
  ::close(wake[0]);
  ::close(wake[1]);

  // The bar's last line says how the runs ended: "done" only when every one finished (a failed
  // or skipped run used to end it "done" too, and a stop left it at a stale percentage).
  std::size_t finished = 0;
  for (const auto& j : all) finished += j.status == 0;
  const std::string of_all = std::to_string(finished) + " of " + std::to_string(all.size());
  if (stop == 0) {
    if (finished == all.size())
      bar.finish();
    else
      bar.finish(of_all + " finished, " + std::to_string(all.size() - finished) +
                 " failed or skipped");
    return;
  }
  bar.finish("stopped, " + of_all + " finished");
  std::cerr << "travex experiment: stopped by " << describeSignal(stop) << "; " << finished
            << " of " << all.size()
            << " runs finished (--resume keeps them), the running ones were stopped" << std::endl;
  // Die of the same signal, so that whoever started the experiment sees it was stopped.
  dieOfSignal(stop);
}

json readJson(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return json();
  try {
    return json::parse(in);
  } catch (...) {
    return json();
  }
}

/// {"mean", "std"}: null without a value (a tour no run reached, a gait no model learned), where
/// 0.0 read as a measured time of 0 s or a rank agreement τ = 0.
json meanStd(const std::vector<double>& v) {
  if (v.empty()) return json{{"mean", nullptr}, {"std", nullptr}};
  const Summary s = summarize(v);
  return json{{"mean", s.mean}, {"std", s.std}};
}

json stats(const std::vector<double>& v) {
  json j = meanStd(v);
  j["values"] = v;
  return j;
}

/// A statistic's mean, or 0 without one.
double meanOrZero(const json& s) {
  return s.is_object() && s.contains("mean") && s["mean"].is_number() ? s["mean"].get<double>()
                                                                      : 0.0;
}

/// "mean ± std", or "–" without a value. Segment statistics carry no "values" (a const json's
/// operator[] on a missing key is undefined behaviour: it printed "–" for measured segments).
std::string pm(const json& s, int digits = 1) {
  if (!s.contains("mean") || !s["mean"].is_number()) return "–";
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << s["mean"].get<double>() << " ± "
    << s["std"].get<double>();
  return o.str();
}

class ExperimentCommand : public Command {
 public:
  std::string name() const override { return "experiment"; }
  std::string description() const override {
    return "The paper's evaluation (Table 5): N explorations per method, then every tour with "
           "every navigator (and the model-free baseline and oracle once per seed); "
           "report.md/report.json with mean ± std and Mann-Whitney U tests";
  }
  void configure(CLI::App& app) override {
    app.add_option("--world", world_, "world folder (world-format.md)")->required();
    app.add_option("--runs", runs_, "explorations per method")->check(unsignedInteger(1, 100000));
    tours_opt_ = app.add_option("--tours", tours_,
                                "comma-separated tour names (default: all of the world's)");
    app.add_option("--jobs", jobs_, "runs in parallel")->check(unsignedInteger(1, 1024));
    app.add_option("--methods", methods_,
                   "comma-separated exploration methods (default proposed,greedy,spatial-only)");
    app.add_option("--max-time", max_time_, "simulated-time bound of each exploration [s]")
        ->check(decimalNumber());
    app.add_flag("--resume", resume_,
                 "keep the runs an earlier experiment with the same arguments finished in --out "
                 "(their summary.json exists and records the same world, seed and effective "
                 "parameters, and a learned tour's exploration was kept too) and run only the "
                 "rest");
    opts_.add(app, "out/experiment");
  }

  int run() override {
    const fs::path world_yaml = fs::path(world_) / "world.yaml";
    if (!fs::exists(world_yaml)) throw InvalidInput(world_yaml.string() + ": no such world file");
    // Everything a child run would refuse is refused here, before --out is created and before
    // any run starts: the world (loaded as explore and tour load it), --config/--set/--profile,
    // --max-time, the methods and the tours. Otherwise every child fails on its own and the
    // report holds zeros.
    auto [world, checked] = loadWorldWithParameters(world_, opts_);
    const json tour_parameters = checked.toJson();  // tours take no --max-time
    if (max_time_) checked.set("max_time", *max_time_, "--max-time");
    const json explore_parameters = checked.toJson();
    (void)robot::explorationGeometry(*world, checked.get("cell_size"));  // the map fits in memory
    const std::vector<std::string> methods = split(methods_);
    if (methods.empty()) throw InvalidConfig("--methods: no method given");
    refuseRepeats(methods, "--methods");
    for (const auto& m : methods)
      if (m != "proposed" && m != "greedy" && m != "spatial-only")
        throw InvalidConfig("--methods: unknown method '" + m + "'");
    std::vector<std::string> tours = split(tours_);
    // As --methods: a --tours that names none ("", ",") is a mistake, not "all of them" (it ran
    // every tour of the world).
    if (tours.empty() && tours_opt_->count() > 0)
      throw InvalidConfig("--tours: no tour given ('" + tours_ + "')");
    if (tours.empty())
      for (const auto& t : world->tours()) tours.push_back(t.name);
    refuseRepeats(tours, "--tours");
    for (const auto& t : tours) {
      try {
        (void)world->tour(t);
      } catch (const InvalidInput& e) {
        throw InvalidConfig(std::string("--tours: ") + e.what());
      }
    }
    if (opts_.seed >
        std::numeric_limits<std::uint64_t>::max() - static_cast<std::uint64_t>(runs_ - 1))
      throw InvalidConfig("--seed: seeds " + std::to_string(opts_.seed) + " + 0 … " +
                          std::to_string(runs_ - 1) + " exceed 18446744073709551615");
    const fs::path out = opts_.outDir();
    // As summary.json (outDir): an earlier report describes runs this experiment replaces.
    for (const char* stale : {"report.json", "report.md"}) {
      std::error_code ec;
      fs::remove(out / stale, ec);
    }

    // The parameter flags of the children: the effective values themselves, not the --config
    // and --set that gave them. --config is read once, here: from a pipe (--config <(...),
    // --config /dev/stdin) every run read it empty, and a file edited during a long experiment
    // changed the later runs, while report.json recorded the parameters read here.
    const auto parameterFlags = [&](const json& values) {
      std::vector<std::string> flags;
      if (!opts_.profile.empty()) flags.insert(flags.end(), {"--profile", opts_.profile});
      for (const auto& [name, value] : values.items())
        if (name != "profile")  // the profile labels the values; --profile above picks it
          flags.insert(flags.end(), {"--set", name + "=" +
                                                  (value.is_string() ? value.get<std::string>()
                                                                     : value.dump())});
      return flags;
    };
    const std::vector<std::string> explore_flags = parameterFlags(explore_parameters),
                                   tour_flags = parameterFlags(tour_parameters);

    std::vector<Job> jobs;
    std::vector<std::uint64_t> seeds;
    for (int r = 0; r < runs_; ++r) seeds.push_back(opts_.seed + static_cast<std::uint64_t>(r));
    std::map<std::string, int> explore_job;  // "method/seed" → job index
    // Explorations first so that the long jobs start early.
    for (const auto& m : methods)
      for (auto s : seeds) {
        Job j;
        j.dir = out / "runs" / (m + "-" + std::to_string(s)) / "explore";
        j.args = {"explore", "--world",         world_,  "--method",    m,
                  "--seed",  std::to_string(s), "--out", j.dir.string()};
        if (max_time_) j.args.insert(j.args.end(), {"--max-time", formatNumber(*max_time_, 17)});
        j.args.insert(j.args.end(), explore_flags.begin(), explore_flags.end());
        j.parameters = explore_parameters;
        j.identity = {{"world", world->name()},
                      {"world_digest", world->digest()},
                      {"method", m},
                      {"seed", s}};
        explore_job[m + "/" + std::to_string(s)] = static_cast<int>(jobs.size());
        jobs.push_back(j);
      }
    for (const auto& t : tours)
      for (auto s : seeds) {
        Job b;
        b.dir = out / "runs" / ("baseline-" + std::to_string(s)) / ("tour-" + t);
        b.args = {"tour",   "--world",         world_,  "--tour",      t, "--navigator", "baseline",
                  "--seed", std::to_string(s), "--out", b.dir.string()};
        b.args.insert(b.args.end(), tour_flags.begin(), tour_flags.end());
        b.parameters = tour_parameters;
        b.identity = {{"world", world->name()},
                      {"world_digest", world->digest()},
                      {"tour", t},
                      {"navigator", "baseline"},
                      {"seed", s}};
        jobs.push_back(b);
        // The oracle (the world's true costs) is model-free too: the reference every learned
        // model is measured against.
        Job o;
        o.dir = out / "runs" / ("oracle-" + std::to_string(s)) / ("tour-" + t);
        o.args = {"tour",   "--world",         world_,  "--tour",      t, "--navigator", "oracle",
                  "--seed", std::to_string(s), "--out", o.dir.string()};
        o.args.insert(o.args.end(), tour_flags.begin(), tour_flags.end());
        o.parameters = tour_parameters;
        o.identity = {{"world", world->name()},
                      {"world_digest", world->digest()},
                      {"tour", t},
                      {"navigator", "oracle"},
                      {"seed", s}};
        jobs.push_back(o);
        for (const auto& m : methods)
          for (const std::string nav : {"learned", "gait-selection"}) {
            Job j;
            const fs::path run = out / "runs" / (m + "-" + std::to_string(s));
            j.dir = run / ("tour-" + t + "-" + nav);
            j.args = {"tour",
                      "--world",
                      world_,
                      "--tour",
                      t,
                      "--navigator",
                      nav,
                      "--model",
                      (run / "explore" / "model").string(),
                      "--seed",
                      std::to_string(s),
                      "--out",
                      j.dir.string()};
            j.args.insert(j.args.end(), tour_flags.begin(), tour_flags.end());
            j.parameters = tour_parameters;
            j.identity = {{"world", world->name()},
                          {"world_digest", world->digest()},
                          {"tour", t},
                          {"navigator", nav},
                          {"seed", s}};
            j.after = {explore_job[m + "/" + std::to_string(s)]};
            jobs.push_back(j);
          }
      }
    runAll(jobs, jobs_, opts_.showProgress(), resume_);

    // Aggregate the runs that succeeded in this experiment, and no other folder's files.
    std::set<fs::path> succeeded;
    for (const auto& j : jobs)
      if (j.status == 0) succeeded.insert(j.dir);
    // A run that succeeded but left an unreadable summary, or one without the keys the report
    // needs, is counted here (and makes the exit code 1), never averaged in as a 0.
    std::vector<std::string> unreadable;
    const auto readRun = [&](const fs::path& job_dir, const fs::path& file) {
      if (!succeeded.count(job_dir)) return json();
      json j = readJson(job_dir / file);
      if (!j.is_object()) {
        unreadable.push_back((job_dir / file).string());
        return json();
      }
      return j;
    };
    const auto number = [&](const json& sum, const char* key,
                            const fs::path& file) -> std::optional<double> {
      if (sum.contains(key) && sum[key].is_number()) return sum[key].get<double>();
      unreadable.push_back(file.string() + " (no number '" + key + "')");
      return std::nullopt;
    };
    json report{{"world", world->name()},
                {"world_digest", world->digest()},
                {"runs", runs_},
                {"seeds", seeds}};
    json expl = json::object(), finished = json::object(), wall = json::object();
    std::map<std::string, std::vector<double>> expl_values;
    for (const auto& m : methods) {
      std::vector<double> v, w;
      int fin = 0;
      for (auto s : seeds) {
        const fs::path dir = out / "runs" / (m + "-" + std::to_string(s)) / "explore";
        const json sum = readRun(dir, "summary.json");
        if (sum.is_null()) continue;
        const auto t = number(sum, "exploration_time_s", dir / "summary.json");
        if (!t) continue;
        v.push_back(*t);
        if (const auto wt = number(sum, "wall_time_s", dir / "summary.json")) w.push_back(*wt);
        fin += sum.value("finished", false) ? 1 : 0;
      }
      expl[m] = stats(v);
      finished[m] = fin;
      wall[m] = stats(w);
      expl_values[m] = v;
    }
    report["parameters"] = explore_parameters;
    report["exploration_time_s"] = expl;
    report["explorations_finished"] = finished;
    report["exploration_wall_time_s"] = wall;

    // How good each method's learned cost models are, from every exploration's
    // evaluation/summary.json (travex explore compares its model with the world: ratio error and
    // Kendall's τ per gait, docs/decisions/evaluation.md). A tour only shows a model's errors
    // where its route depends on them; this shows them all.
    json models_json = json::object(), choice_json = json::object();
    std::map<std::string, std::map<std::string, std::vector<double>>> ratio_values;
    std::vector<std::string> gait_names;
    for (const auto& g : world->gaits()) gait_names.push_back(g.name);
    for (const auto& m : methods) {
      std::map<std::string, std::vector<double>> ratio, tau;
      std::vector<double> choice, choice_cells;
      for (auto s : seeds) {
        const json ev = readRun(out / "runs" / (m + "-" + std::to_string(s)) / "explore",
                                fs::path("evaluation") / "summary.json");
        // Whether the model orders the gaits right per terrain (Eq. 13's choice), which the
        // per-gait figures, each scaled to its own cheapest terrain, cannot show.
        if (ev.is_object() && ev.contains("gait_choice") && ev["gait_choice"].is_object()) {
          const json& gc = ev["gait_choice"];
          if (gc.contains("agreement") && gc["agreement"].is_number())
            choice.push_back(gc["agreement"].get<double>());
          if (gc.contains("agreement_cells") && gc["agreement_cells"].is_number())
            choice_cells.push_back(gc["agreement_cells"].get<double>());
        }
        if (!ev.is_object() || !ev.contains("cost") || !ev["cost"].is_object()) continue;
        for (const auto& [g, c] : ev["cost"].items()) {
          if (c.contains("ratio_error") && c["ratio_error"].is_number())
            ratio[g].push_back(c["ratio_error"].get<double>());
          if (c.contains("rank_agreement") && c["rank_agreement"].is_number())
            tau[g].push_back(c["rank_agreement"].get<double>());
        }
      }
      json mj = json::object();
      for (const auto& g : gait_names)
        mj[g] = {{"ratio_error", stats(ratio[g])}, {"rank_agreement", stats(tau[g])}};
      models_json[m] = mj;
      ratio_values[m] = ratio;
      if (gait_names.size() > 1)
        choice_json[m] = {{"agreement", stats(choice)}, {"agreement_cells", stats(choice_cells)}};
    }
    report["cost_models"] = models_json;
    if (gait_names.size() > 1) report["gait_choice"] = choice_json;

    json tours_json = json::object();
    std::map<std::string, std::map<std::string, std::vector<double>>> totals;
    for (const auto& t : tours) {
      json tj = json::object();
      auto collect = [&](const std::string& key,
                         const std::function<fs::path(std::uint64_t)>& dir) {
        std::vector<double> total;
        std::vector<std::vector<double>> segs;
        int unreached = 0;
        for (auto s : seeds) {
          const json sum = readRun(dir(s), "summary.json");
          if (sum.is_null()) continue;
          if (!sum.value("reached", false)) {
            ++unreached;
            continue;
          }
          const auto t = number(sum, "total_s", dir(s) / "summary.json");
          if (!t) continue;
          total.push_back(*t);
          std::vector<double> sv;
          if (sum.contains("segments_s") && sum["segments_s"].is_array())
            for (const auto& x : sum["segments_s"])
              if (x.is_number()) sv.push_back(x.get<double>());
          if (segs.size() < sv.size()) segs.resize(sv.size());
          for (std::size_t k = 0; k < sv.size(); ++k) segs[k].push_back(sv[k]);
        }
        json e{{"total_s", stats(total)}, {"segments_s", json::array()}, {"unreached", unreached}};
        for (const auto& sg : segs) e["segments_s"].push_back(meanStd(sg));
        tj[key] = e;
        totals[t][key] = total;
      };
      collect("baseline", [&](std::uint64_t s) {
        return out / "runs" / ("baseline-" + std::to_string(s)) / ("tour-" + t);
      });
      collect("oracle", [&](std::uint64_t s) {
        return out / "runs" / ("oracle-" + std::to_string(s)) / ("tour-" + t);
      });
      for (const auto& m : methods)
        for (const std::string nav : {"learned", "gait-selection"})
          collect(m + "/" + nav, [&, m, nav](std::uint64_t s) {
            return out / "runs" / (m + "-" + std::to_string(s)) / ("tour-" + t + "-" + nav);
          });
      tours_json[t] = tj;
    }
    report["tours"] = tours_json;

    json mw = json::object();
    auto test = [&](const std::string& label, const std::vector<double>& a,
                    const std::vector<double>& b) {
      if (a.empty() || b.empty()) return;
      const auto r = mannWhitneyU(a, b);
      mw[label] = {{"U", r.U},
                   {"p_two_sided", r.p_two_sided},
                   {"p_less", r.p_less},
                   {"exact", r.exact},
                   {"n", {a.size(), b.size()}}};
    };
    if (expl_values.count("proposed") && expl_values.count("greedy"))
      test("exploration_time_s proposed vs greedy", expl_values["proposed"], expl_values["greedy"]);
    for (const auto& t : tours)
      for (const auto& m : methods)
        test(t + " total_s " + m + "/learned vs baseline", totals[t][m + "/learned"],
             totals[t]["baseline"]);
    // A smaller ratio error is a model closer to the world's costs.
    if (ratio_values.count("proposed"))
      for (const auto& m : methods)
        if (m != "proposed")
          for (const auto& g : gait_names)
            test("cost_models " + g + " ratio_error proposed vs " + m, ratio_values["proposed"][g],
                 ratio_values[m][g]);
    report["mann_whitney"] = mw;

    writeJsonFile(out / "report.json", report);
    writeTextAtomically(out / "report.md", markdown(report, methods, tours));
    writeFigures(out / "figures", world->name(), methods, tours, expl_values, totals, gait_names,
                 ratio_values);
    int failed = 0, kept = 0;
    for (const auto& j : jobs) {
      failed += j.status != 0;
      kept += j.kept;
    }
    // The experiment's own summary (cli.md: every subcommand records its effective parameters;
    // those of its explorations, --max-time included).
    writeSummary(out,
                 json{{"world", world->name()},
                      {"world_digest", world->digest()},
                      {"runs", runs_},
                      {"seeds", seeds},
                      {"methods", methods},
                      {"tours", tours},
                      {"jobs", jobs.size()},
                      {"jobs_failed", failed},
                      {"jobs_kept", kept},
                      {"summaries_unreadable", unreadable},
                      {"report", "report.json"}},
                 checked);
    std::cout << "experiment: " << jobs.size() << " runs";
    if (resume_) std::cout << ", " << kept << " of them finished earlier and kept (--resume)";
    std::cout << "; report in " << (out / "report.md").string() << "\n";
    if (failed > 0 || !unreadable.empty()) {
      // The inputs were checked before the first run, so a failed run is an internal failure:
      // the report holds the others, and the exit code says that it is incomplete.
      std::string first_error;
      for (const auto& j : jobs)
        if (first_error.empty() && !j.error.empty()) first_error = "; " + j.error;
      std::cerr << "experiment: " << failed << " runs failed or were skipped; see runs/*/log.txt"
                << first_error;
      if (!unreadable.empty())
        std::cerr << "; " << unreadable.size() << " summaries left out as unreadable, first "
                  << unreadable.front();
      std::cerr << "\n";
      return 1;
    }
    return 0;
  }

 private:
  /// The report's distributions as strip charts: figures/exploration_time.png (per method) and
  /// figures/TOUR_total.png (per navigator, the model-free ones first).
  static void writeFigures(
      const fs::path& dir, const std::string& world, const std::vector<std::string>& methods,
      const std::vector<std::string>& tours,
      const std::map<std::string, std::vector<double>>& expl_values,
      const std::map<std::string, std::map<std::string, std::vector<double>>>& totals,
      const std::vector<std::string>& gaits,
      const std::map<std::string, std::map<std::string, std::vector<double>>>& ratio_values) {
    namespace fig = robot::figures;
    std::vector<fig::Series> e;
    for (const auto& m : methods) {
      const auto it = expl_values.find(m);
      e.push_back({m, it == expl_values.end() ? std::vector<double>{} : it->second});
    }
    fig::writePng(dir / "exploration_time.png",
                  fig::annotate(fig::stripChart(e, "exploration time [s], simulated"),
                                {"Exploration time per method, " + world, {}, {}}));
    for (const auto& t : tours) {
      const auto tt = totals.find(t);
      if (tt == totals.end()) continue;
      std::vector<fig::Series> rows;
      const auto add = [&](const std::string& key, const std::string& label) {
        const auto it = tt->second.find(key);
        if (it != tt->second.end()) rows.push_back({label, it->second});
      };
      add("baseline", "baseline");
      add("oracle", "oracle (true costs)");
      for (const auto& m : methods)
        for (const std::string nav : {"learned", "gait-selection"})
          add(m + "/" + nav, m + " / " + nav);
      fig::writePng(dir / (t + "_total.png"),
                    fig::annotate(fig::stripChart(rows, "time to drive " + t + " [s], simulated"),
                                  {"Tour " + t + " per navigator and model, " + world, {}, {}}));
    }
    // One chart per gait: the gaits' errors differ by orders of magnitude.
    for (const auto& g : gaits) {
      std::vector<fig::Series> rows;
      for (const auto& m : methods) {
        std::vector<double> v;
        if (const auto it = ratio_values.find(m); it != ratio_values.end())
          if (const auto jt = it->second.find(g); jt != it->second.end()) v = jt->second;
        rows.push_back({m, v});
      }
      fig::writePng(
          dir / ("cost_model_error_" + g + ".png"),
          fig::annotate(fig::stripChart(rows, "ratio error (0 = the world's costs)"),
                        {"Learned " + g + "-gait cost models per method, " + world, {}, {}}));
    }
  }

  /// A name given twice would run the same runs twice into the same folders (and list the row
  /// twice in the report): InvalidConfig naming the flag and the name.
  static void refuseRepeats(const std::vector<std::string>& names, const std::string& flag) {
    std::set<std::string> seen;
    for (const auto& n : names)
      if (!seen.insert(n).second) throw InvalidConfig(flag + ": '" + n + "' is given twice");
  }

  static std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> v;
    std::stringstream ss(s);
    for (std::string item; std::getline(ss, item, ',');)
      if (!item.empty()) v.push_back(item);
    return v;
  }

  static std::string markdown(const json& r, const std::vector<std::string>& methods,
                              const std::vector<std::string>& tours) {
    std::ostringstream o;
    o << "# Experiment on " << r["world"].get<std::string>() << "\n\n"
      << r["runs"] << " runs per method, seeds " << r["seeds"].dump() << ".\n\n"
      << "## Exploration time [s] (simulated)\n\n| method | mean ± std | finished | wall time [s] "
         "|\n|---|---|---|---|\n";
    for (const auto& m : methods)
      o << "| " << m << " | " << pm(r["exploration_time_s"][m]) << " | "
        << r["explorations_finished"][m] << "/" << r["runs"] << " | "
        << pm(r["exploration_wall_time_s"][m]) << " |\n";
    for (const auto& t : tours) {
      const json& tj = r["tours"][t];
      std::size_t nseg = 0;
      for (const auto& [k, v] : tj.items()) nseg = std::max(nseg, v["segments_s"].size());
      o << "\n## " << t << ": time to traverse [s], mean ± std\n\n| navigator |";
      for (std::size_t k = 0; k < nseg; ++k) o << " segment " << k + 1 << " |";
      o << " full tour | unreached |\n|---|";
      for (std::size_t k = 0; k <= nseg + 1; ++k) o << "---|";
      o << "\n";
      for (const auto& [k, v] : tj.items()) {
        o << "| " << k << " |";
        for (std::size_t s = 0; s < nseg; ++s)
          o << " " << (s < v["segments_s"].size() ? pm(v["segments_s"][s]) : "–") << " |";
        o << " " << pm(v["total_s"]) << " | " << v["unreached"] << " |\n";
      }
      const double base = meanOrZero(tj["baseline"]["total_s"]);
      const double oracle = tj.contains("oracle") ? meanOrZero(tj["oracle"]["total_s"]) : 0.0;
      for (const auto& m : methods) {
        const double l = meanOrZero(tj[m + "/learned"]["total_s"]);
        if (base > 0 && l > 0)
          o << "\n" << m << "/learned ÷ baseline = " << std::setprecision(3) << l / base << "\n";
        if (oracle > 0 && l > 0)
          o << "\n" << m << "/learned ÷ oracle = " << std::setprecision(3) << l / oracle << "\n";
      }
    }
    if (r.contains("cost_models") && !r["cost_models"].empty()) {
      o << "\n## Learned cost models against the world's costs, mean ± std\n\n"
           "Each exploration's `evaluation/summary.json`: the mean |log| ratio error of the "
           "model's cost per terrain (0 = the world's relative costs) and Kendall's τ_b of its "
           "ranking (1 = the world's order), over the terrains the gait can walk.\n\n"
           "| method | gait | ratio error | rank agreement τ_b |\n|---|---|---|---|\n";
      for (const auto& m : methods) {
        if (!r["cost_models"].contains(m)) continue;
        for (const auto& [g, v] : r["cost_models"][m].items())
          o << "| " << m << " | " << g << " | " << pm(v["ratio_error"], 3) << " | "
            << pm(v["rank_agreement"], 3) << " |\n";
      }
      if (r.contains("gait_choice") && !r["gait_choice"].empty()) {
        o << "\nGait choice: the share of terrains (and of the model's cells) on which the "
             "model's cheapest gait is the world's (1 = Eq. 13 picks the right gait on every "
             "terrain).\n\n| method | gait choice agreement | cells-weighted |\n|---|---|---|\n";
        for (const auto& m : methods) {
          if (!r["gait_choice"].contains(m)) continue;
          const json& v = r["gait_choice"][m];
          o << "| " << m << " | " << pm(v["agreement"], 3) << " | " << pm(v["agreement_cells"], 3)
            << " |\n";
        }
      }
    }
    o << "\n## Mann–Whitney U tests\n\n| comparison | U | p (two-sided) | p (first smaller) "
         "|\n|---|---|---|---|\n";
    for (const auto& [k, v] : r["mann_whitney"].items())
      o << "| " << k << " | " << v["U"] << " | " << std::setprecision(4)
        << v["p_two_sided"].get<double>() << " | " << v["p_less"].get<double>() << " |\n";
    o << "\nStrip charts of these times: `figures/exploration_time.png` and "
         "`figures/TOUR_total.png`; of the cost models' errors: "
         "`figures/cost_model_error_GAIT.png`. "
         "Per-run outputs (maps, models, figures, logs) are under `runs/`.\n";
    return o.str();
  }

  std::string world_, tours_, methods_ = "proposed,greedy,spatial-only";
  CLI::Option* tours_opt_ = nullptr;
  int runs_ = 10, jobs_ = 2;
  std::optional<double> max_time_;
  bool resume_ = false;
  CommonOptions opts_;
};

}  // namespace
}  // namespace travex::tools

using travex::tools::ExperimentCommand;
TRAVEX_REGISTER_COMMAND(ExperimentCommand)
