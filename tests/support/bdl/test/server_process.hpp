// A server executable (lbm_server, dem_adapter) started as a real child
// process on an ipc:// socket in a fresh folder, for the integration tests.
// Its stdout goes to NAME.log and its stderr to NAME.err in that folder; the
// process is killed and the folder removed on destruction.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "bdl/protocol/transport.hpp"

extern char** environ;

namespace bdl::test {

class ServerProcess {
 public:
  // Runs `exe ARGS... --bind ipc://DIR/NAME.sock`.
  ServerProcess(const std::string& exe, const std::string& name, std::vector<std::string> args = {}) {
    static int count = 0;
    dir_ = std::filesystem::temp_directory_path() /
           ("bdl-it-" + name + "-" + std::to_string(::getpid()) + "-" + std::to_string(count++));
    std::filesystem::create_directories(dir_);
    endpoint_ = "ipc://" + (dir_ / (name + ".sock")).string();
    stderr_ = (dir_ / (name + ".err")).string();
    const std::string log = (dir_ / (name + ".log")).string();
    args.insert(args.begin(), exe);
    args.push_back("--bind");
    args.push_back(endpoint_);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, stderr_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, exe.c_str(), &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~ServerProcess() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  const std::string& endpoint() const { return endpoint_; }
  pid_t pid() const { return pid_; }

  void kill_hard() {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    reaped_ = true;
  }
  // Waits for the exit; returns the exit status, or -1 (signal or still running).
  int wait_exit(std::chrono::milliseconds limit) {
    const auto end = std::chrono::steady_clock::now() + limit;
    int status = 0;
    while (std::chrono::steady_clock::now() < end) {
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        reaped_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return -1;
  }
  std::vector<std::string> stderr_lines() const {
    std::ifstream in(stderr_);
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
  }

 private:
  std::filesystem::path dir_;
  std::string endpoint_, stderr_;
  pid_t pid_ = -1;
  bool reaped_ = false;
};

// The server binds shortly after start: retry Hello until it answers.
inline v1::Hello connect(protocol::Client& c, v1::Role peer) {
  for (int k = 0;; ++k) {
    try {
      return c.handshake(v1::ROLE_ORCHESTRATOR, peer);
    } catch (const protocol::TimeoutError&) {
      if (k > 20) throw;
    }
  }
}

}  // namespace bdl::test
