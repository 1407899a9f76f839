#include "machining/gcode.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/error.h"

extern char** environ;

namespace povscan::machining {

namespace fs = std::filesystem;

namespace {

std::string Fixed(double v, int decimals = 4) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v == 0 ? 0.0 : v);  // no "-0.0000"
  return buf;
}

std::string Xyz(const Eigen::Vector3d& p) {
  return "X" + Fixed(p.x()) + " Y" + Fixed(p.y()) + " Z" + Fixed(p.z());
}

}  // namespace

std::string WriteNgc(const Toolpath& path, const std::vector<std::string>& comments) {
  std::ostringstream o;
  for (const auto& c : comments) {
    std::string clean = c;
    for (char& ch : clean)
      if (ch == '(' || ch == ')') ch = ' ';
    o << "(" << clean << ")\n";
  }
  o << "(" << path.name << ": " << path.tool.Describe() << ", T" << path.tool.number
    << "; coordinates of the tool tip in the part's frame, mm)\n"
    << "G21 G90 G17 G94 G40 G49 G80\n"
    << "T" << path.tool.number << " M6\n"
    << "G43 H" << path.tool.number << "\n"
    << "S" << Fixed(path.spindle_speed, 0) << " M3\n"
    << "G0 Z" << Fixed(RoundNgc(path.safe_z, true)) << "\n";
  double feed = -1;
  for (const Move& m : path.moves) {
    if (m.rapid) {
      o << "G0 " << Xyz(m.p) << "\n";
    } else {
      o << "G1 " << Xyz(m.p);
      if (m.feed != feed) o << " F" << Fixed(m.feed, 1);
      feed = m.feed;
      o << "\n";
    }
  }
  if (path.moves.empty() || path.moves.back().p.z() < path.safe_z)
    o << "G0 Z" << Fixed(RoundNgc(path.safe_z, true)) << "\n";
  o << "M5\nM30\n";
  return o.str();
}

std::string ToolTable(const std::vector<Tool>& tools) {
  std::ostringstream o;
  for (const Tool& t : tools)
    o << "T" << t.number << " P" << t.number << " D" << Fixed(t.diameter) << " Z0 ;" << t.Describe()
      << "\n";
  return o.str();
}

namespace {

// The numbers between the parentheses of a canonical call.
std::vector<double> Arguments(const std::string& line) {
  std::vector<double> v;
  const size_t open = line.find('('), close = line.rfind(')');
  if (open == std::string::npos || close == std::string::npos || close < open) return v;
  std::string inner = line.substr(open + 1, close - open - 1);
  for (char& c : inner)
    if (c == ',') c = ' ';
  std::istringstream is(inner);
  std::string tok;
  while (is >> tok) {
    double d = 0;
    if (ParseNumber(tok, &d)) v.push_back(d);
  }
  return v;
}

}  // namespace

Interpretation ParseCanonical(const std::string& text) {
  Interpretation r;
  std::istringstream is(text);
  std::string line;
  double feed = 0;
  bool any_call = false;
  while (std::getline(is, line)) {
    const size_t at = line.find("N..... ");
    if (at == std::string::npos) continue;
    const std::string call = line.substr(at + 7);
    const std::string name = call.substr(0, call.find('('));
    const std::vector<double> a = Arguments(call);
    if (name == "USE_LENGTH_UNITS") {
      if (!any_call) r.millimetres = call.find("CANON_UNITS_MM") != std::string::npos;
    } else if (name == "SET_FEED_RATE" && !a.empty()) {
      feed = a[0];
    } else if ((name == "STRAIGHT_TRAVERSE" || name == "STRAIGHT_FEED") && a.size() >= 3) {
      const bool rapid = name == "STRAIGHT_TRAVERSE";
      r.moves.push_back({rapid, {a[0], a[1], a[2]}, rapid ? 0.0 : feed});
    } else if (name == "ARC_FEED") {
      ++r.arcs;
    } else if (name == "SELECT_TOOL" && !a.empty()) {
      r.tools.push_back(static_cast<int>(a[0]));
    } else if (name == "CHANGE_TOOL") {
      ++r.tool_changes;
    } else if (name == "SET_SPINDLE_SPEED" && a.size() >= 2) {
      r.spindle.push_back(a[1]);
    } else if (name == "START_SPINDLE_CLOCKWISE") {
      bool fed = false;
      for (const Move& m : r.moves) fed = fed || !m.rapid;
      if (!fed) r.spindle_on = true;
    } else if (name == "PROGRAM_END") {
      r.program_end = true;
    }
    any_call = true;
  }
  return r;
}

std::optional<fs::path> FindRs274() {
  const char* env = std::getenv("PATH");
  std::istringstream is(env ? env : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(is, dir, ':')) {
    const fs::path p = fs::path(dir.empty() ? "." : dir) / "rs274";
    if (::access(p.c_str(), X_OK) == 0) return p;
  }
  return std::nullopt;
}

namespace {

std::string ReadAll(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

Interpretation RunRs274(const fs::path& rs274,
                        const fs::path& program,
                        const fs::path& tool_table,
                        double timeout_s) {
  const fs::path canon = fs::path(program).replace_extension(".canon");
  const fs::path err = fs::path(program).replace_extension(".rs274.err");
  std::vector<std::string> args = {
      rs274.string(), "-t", tool_table.string(), "-g", program.string(), canon.string()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  // LinuxCNC 2.9 shares its tool table through $HOME/.tool.mmap: two rs274 at once under one HOME
  // read each other's tools. Each run gets a HOME of its own.
  char home_template[] = "/tmp/povscan_rs274_XXXXXX";
  const char* home = ::mkdtemp(home_template);
  POVSCAN_THROW_UNLESS(
      home != nullptr, "/tmp", "cannot make a folder for rs274: ", std::strerror(errno));
  std::vector<std::string> env_text;
  for (char** e = environ; *e; ++e)
    if (std::strncmp(*e, "HOME=", 5) != 0) env_text.emplace_back(*e);
  env_text.push_back(std::string("HOME=") + home);
  std::vector<char*> env;
  for (auto& e : env_text) env.push_back(e.data());
  env.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, rs274.c_str(), &actions, nullptr, argv.data(), env.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) fs::remove_all(home);
  POVSCAN_THROW_UNLESS(rc == 0, rs274.string(), "cannot start rs274: ", std::strerror(rc));
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  bool timed_out = false;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::error_code ignored;
  fs::remove_all(home, ignored);
  Interpretation r = ParseCanonical(ReadAll(canon));
  r.exit_code = timed_out ? -1 : (WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status));
  r.errors = ReadAll(err);
  if (timed_out) r.errors += Str("\nkilled after ", timeout_s, " s");
  return r;
}

PathCheck CompareWithIntended(const Interpretation& run, const Toolpath& path, double tol) {
  PathCheck c;
  c.moves_intended = path.moves.size();
  c.moves_interpreted = run.moves.empty() ? 0 : run.moves.size() - 1;
  auto fail = [&](const std::string& why) {
    if (c.first_difference.empty()) c.first_difference = why;
  };
  if (run.exit_code != 0) fail(Str("rs274 exited with ", run.exit_code, ": ", run.errors));
  if (!run.millimetres) fail("the program does not set millimetres first");
  if (run.tools != std::vector<int>{path.tool.number} || run.tool_changes != 1)
    fail(Str("expected exactly one change to tool ", path.tool.number));
  if (run.spindle.empty() || std::abs(run.spindle[0] - path.spindle_speed) > 0.5)
    fail(Str("spindle speed is not ", path.spindle_speed));
  if (!run.spindle_on) fail("the spindle is not started before the first feed");
  if (!run.program_end) fail("no program end");
  if (run.arcs > 0) fail(Str(run.arcs, " arcs where povscan wrote none"));
  if (run.moves.empty() || !run.moves[0].rapid ||
      std::abs(run.moves[0].p.z() - RoundNgc(path.safe_z, true)) > tol)
    fail("the first move is not the retract to the safe height");
  // After the moves the program may retract once more to the safe height.
  size_t extra =
      c.moves_interpreted > c.moves_intended ? c.moves_interpreted - c.moves_intended : 0;
  if (c.moves_interpreted < c.moves_intended || extra > 1)
    fail(Str("rs274 made ", c.moves_interpreted, " moves; povscan meant ", c.moves_intended));
  const size_t n = std::min(c.moves_intended, c.moves_interpreted);
  for (size_t k = 0; k < n; ++k) {
    const Move& a = run.moves[k + 1];
    const Move& b = path.moves[k];
    const double d = (a.p - b.p).cwiseAbs().maxCoeff();
    c.max_deviation_mm = std::max(c.max_deviation_mm, d);
    if (a.rapid != b.rapid) fail(Str("move ", k, ": rapid/feed differs"));
    if (d > tol)
      fail(Str("move ", k, ": (", a.p.transpose(), ") instead of (", b.p.transpose(), ")"));
    if (!a.rapid && std::abs(a.feed - b.feed) > 0.01)
      fail(Str("move ", k, ": feed ", a.feed, " instead of ", b.feed));
  }
  c.equal = c.first_difference.empty();
  return c;
}

}  // namespace povscan::machining
