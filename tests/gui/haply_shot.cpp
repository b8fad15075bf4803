// Runs the GUI against the stand-in Haply board (tests/haptics/fake_haply) and keeps the board's trace: the
// board's pty replaces @PORT@ in the command, a scripted hand holds the handle and drags the five-bar's E
// straight down through its parallel singularity (the distal links aligned, E at (0.05, 0.048) m for the
// default five-bar), and the trace (hand, handle, torques, the mapping the path was planned with) is written
// as JSON for the checker (haply_screenshot_test.cpp). Usage: gui_haply_shot TRACE.json -- COMMAND ARGS...
// Exits with the command's status. HAPLY_SHOT_FAULT=unplug|garbage|stall and HAPLY_SHOT_FAULT_AT=SECONDS
// (from the host's first packet) make the board fail mid-drag; HAPLY_SHOT_SIGNAL=TERM|INT and
// HAPLY_SHOT_SIGNAL_AT=SECONDS send that signal to the kinhaptics process under the command then (the run
// ending by it counts as success: the checker looks at the torques). HAPLY_SHOT_FRESH=1: the board has never
// been set up.
#include <dirent.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "fake_haply.h"
#include "kinhaptics/haptics/haply_device.h"
#include "kinhaptics/haptics/mapping.h"
#include "kinhaptics/mechanisms/workspace_map.h"

namespace kh = kinhaptics;

namespace {

// The pid of the process named `comm` among the descendants of `root` (the command may be xvfb-run's shell
// with the program under it), 0 when there is none.
pid_t DescendantNamed(pid_t root, const std::string& comm) {
  std::vector<std::pair<pid_t, pid_t>> parent_of;  // (pid, ppid)
  std::vector<std::pair<pid_t, std::string>> names;
  if (DIR* d = opendir("/proc")) {
    while (const dirent* e = readdir(d)) {
      const pid_t pid = static_cast<pid_t>(std::atoi(e->d_name));
      if (pid <= 0) continue;
      std::ifstream f(std::string("/proc/") + e->d_name + "/stat");
      std::string line;
      if (!std::getline(f, line)) continue;
      const auto open = line.find('('), close = line.rfind(')');
      if (open == std::string::npos || close == std::string::npos || close + 4 > line.size()) continue;
      const pid_t ppid = static_cast<pid_t>(std::atoi(line.c_str() + close + 4));
      parent_of.emplace_back(pid, ppid);
      names.emplace_back(pid, line.substr(open + 1, close - open - 1));
    }
    closedir(d);
  }
  for (const auto& [pid, name] : names) {
    if (name != comm) continue;
    for (pid_t up = pid, steps = 0; up > 1 && steps < 16; ++steps) {
      if (up == root) return pid;
      pid_t next = 0;
      for (const auto& [p, pp] : parent_of) {
        if (p == up) next = pp;
      }
      up = next;
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4 || std::strcmp(argv[2], "--") != 0) {
    std::fprintf(stderr, "usage: gui_haply_shot TRACE.json -- COMMAND ARGS... (@PORT@ is the board's port)\n");
    return 2;
  }
  // The mapping the GUI will fit (the default five-bar's map box over the Haply's box), to plan the hand in P.
  const kh::mechanisms::FiveBar fb;  // the default scene's five-bar
  const kh::mechanisms::MapBox box = kh::mechanisms::DefaultBox(fb);
  const kh::haptics::HaplyParams hp;
  const kh::haptics::WorkspaceMapping map =
      kh::haptics::FitStylusMapping(box.min_W, box.max_W, kh::haptics::HaplyNominalInfo(hp));
  auto to_P = [&](const Eigen::Vector2d& p_W) {
    return kh::haptics::DeviceToPantograph(kh::haptics::SceneToDevice(map, p_W).head<2>());
  };
  // Scene path [s, m]: hold above (E is pulled there and the force engages), down to y = 0.12, then slowly
  // through the singularity to y = 0.02, hold.
  const std::vector<std::pair<double, Eigen::Vector2d>> path_W = {
      {0.0, {0.05, 0.22}}, {2.5, {0.05, 0.22}}, {4.5, {0.05, 0.12}}, {9.5, {0.05, 0.02}}, {14.0, {0.05, 0.02}}};
  kh::testing::FakeHaplyConfig cfg;
  cfg.hand_clock_from_setup = true;
  cfg.hand_stiffness = 400.0;
  cfg.hand_damping = 3.0;
  for (const auto& [t, p] : path_W) cfg.hand.push_back({t, to_P(p)});
  cfg.start_P = to_P(path_W.front().second);
  // HAPLY_SHOT_FRESH=1: a board just powered, never set up (the GUI asks for the handle to be parked).
  if (const char* fresh = std::getenv("HAPLY_SHOT_FRESH"); fresh != nullptr && *fresh == '1')
    cfg.set_up_at_start = false;
  kh::testing::FakeHaplyBoard board(cfg);
  if (!board.Start()) {
    std::fprintf(stderr, "gui_haply_shot: %s\n", board.error().c_str());
    return 1;
  }
  std::vector<std::string> args;
  for (int i = 3; i < argc; ++i) args.emplace_back(std::strcmp(argv[i], "@PORT@") == 0 ? board.port() : argv[i]);
  std::vector<char*> cargs;
  for (auto& a : args) cargs.push_back(a.data());
  cargs.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    execvp(cargs[0], cargs.data());
    std::perror("gui_haply_shot: exec");
    _exit(127);
  }
  // The fault, when asked for: set once the hand's clock has run that long.
  const char* fault_name = std::getenv("HAPLY_SHOT_FAULT");
  const char* fault_at = std::getenv("HAPLY_SHOT_FAULT_AT");
  kh::testing::FakeHaplyFault fault = kh::testing::FakeHaplyFault::kNone;
  if (fault_name != nullptr) {
    const std::string f = fault_name;
    fault = f == "unplug"    ? kh::testing::FakeHaplyFault::kUnplug
            : f == "garbage" ? kh::testing::FakeHaplyFault::kGarbage
            : f == "stall"   ? kh::testing::FakeHaplyFault::kStall
                             : kh::testing::FakeHaplyFault::kNone;
  }
  const double at = fault_at != nullptr ? std::atof(fault_at) : 0.0;
  const char* signal_name = std::getenv("HAPLY_SHOT_SIGNAL");
  const char* signal_at_text = std::getenv("HAPLY_SHOT_SIGNAL_AT");
  const int sig = signal_name == nullptr ? 0 : std::strcmp(signal_name, "INT") == 0 ? SIGINT : SIGTERM;
  const double signal_at = signal_at_text != nullptr ? std::atof(signal_at_text) : 0.0;
  bool signalled = false;
  std::uint64_t packets_at_signal = 0;
  double tau_at_signal = 0.0;
  int status = 0;
  bool faulted = false;
  for (;;) {
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    const double t0 = board.hand_t0();
    if (!faulted && fault != kh::testing::FakeHaplyFault::kNone && t0 >= 0 && board.Observe().t - t0 >= at) {
      board.SetFault(fault);
      faulted = true;
    }
    if (!signalled && sig != 0 && t0 >= 0 && board.Observe().t - t0 >= signal_at) {
      if (const pid_t gui = DescendantNamed(pid, "kinhaptics"); gui > 0) {
        const auto o = board.Observe();
        packets_at_signal = o.torque_packets;
        tau_at_signal = o.tau.norm();
        kill(gui, sig);
        signalled = true;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const auto after_fault = board.Observe();
  board.Stop();

  using nlohmann::json;
  json j;
  j["port"] = board.port();
  j["hand_t0"] = board.hand_t0();
  j["mapping"] = {{"scale", map.scale}, {"offset_W", {map.offset_W.x(), map.offset_W.y()}}};
  json path = json::array();
  for (const auto& [t, p] : path_W) path.push_back({{"t", t}, {"p_W", {p.x(), p.y()}}});
  j["hand_path_W"] = path;
  const auto o = board.Observe();
  j["setup_ok"] = o.setup_ok;
  j["protocol_error"] = o.protocol_error;
  j["torque_packets"] = o.torque_packets;
  j["fault"] = fault_name != nullptr ? fault_name : "";
  j["faulted"] = faulted;
  j["torque_packets_since_fault"] = after_fault.torque_packets_since_fault;
  j["tau_last_since_fault"] = {after_fault.tau_last_since_fault.x(), after_fault.tau_last_since_fault.y()};
  json samples = json::array();
  double last_t = -1;
  for (const auto& s : board.Trace()) {
    if (s.t - last_t < 0.005) continue;  // one sample per 5 ms
    last_t = s.t;
    samples.push_back(
        {s.t - board.hand_t0(), s.hand_P.x(), s.hand_P.y(), s.p_PE.x(), s.p_PE.y(), s.tau.x(), s.tau.y()});
  }
  j["samples"] = samples;  // [t from the set-up, hand x, y, handle x, y (P, m), tau1, tau2 (N*m)]
  j["signal"] = signal_name != nullptr ? signal_name : "";
  j["signalled"] = signalled;
  j["tau_at_signal"] = tau_at_signal;
  j["torque_packets_after_signal"] = o.torque_packets - packets_at_signal;
  j["tau_last"] = {o.tau.x(), o.tau.y()};
  j["exit_status"] = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ofstream(argv[1]) << j.dump();
  if (signalled) return 0;  // ended by the signal (or by its exit status): the checker judges the torques
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}
