// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "daemon_process.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace stewart::test {
namespace {

std::atomic<int> g_counter{0};

std::vector<char*> argv_of(std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  return argv;
}

int decode(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); }

}  // namespace

std::string DaemonProcess::binary() { return STEWARTD_BINARY; }
std::string DaemonProcess::source_dir() { return STEWART_SOURCE_DIR; }

DaemonProcess::DaemonProcess(const std::string& config, std::vector<std::string> extra,
                             std::vector<std::string> env) {
  const int n = g_counter++;
  socket_ = "/tmp/stewartd-test-" + std::to_string(getpid()) + "-" + std::to_string(n) + ".sock";
  log_path_ = "/tmp/stewartd-test-" + std::to_string(getpid()) + "-" + std::to_string(n) + ".log";
  std::vector<std::string> args{binary(), "--config", config, "--socket", socket_};
  args.insert(args.end(), extra.begin(), extra.end());
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    const int fd = ::open(log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, STDERR_FILENO);
    ::dup2(fd, STDOUT_FILENO);
    for (auto& e : env) ::putenv(e.data());
    auto argv = argv_of(args);
    ::execv(argv[0], argv.data());
    _exit(127);
  }
  // The map build takes about a second; a loaded machine may need much longer.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    if (!running()) throw std::runtime_error("stewartd exited during start-up:\n" + log());
    try {
      daemon::Client c(socket_);
      const auto r = c.request({{"cmd", "hello"}}, std::chrono::seconds(5));
      if (r.value("ok", false)) return;
    } catch (const std::exception&) {
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  throw std::runtime_error("stewartd did not answer on " + socket_ + ":\n" + log());
}

DaemonProcess::~DaemonProcess() {
  if (running()) {
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }
  ::unlink(socket_.c_str());
  ::unlink(log_path_.c_str());
}

bool DaemonProcess::running() {
  if (status_) return false;
  int status = 0;
  const pid_t r = ::waitpid(pid_, &status, WNOHANG);
  if (r == pid_) {
    status_ = decode(status);
    return false;
  }
  return true;
}

std::optional<int> DaemonProcess::stop(int signal, std::chrono::seconds timeout) {
  if (!running()) return status_;
  ::kill(pid_, signal);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (!running()) return status_;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return std::nullopt;
}

std::string DaemonProcess::log() const {
  std::ifstream in(log_path_);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int run_stewartd(const std::vector<std::string>& args_in, std::string& output) {
  const std::string path = "/tmp/stewartd-test-run-" + std::to_string(getpid()) + ".out";
  std::vector<std::string> args{DaemonProcess::binary()};
  args.insert(args.end(), args_in.begin(), args_in.end());
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, STDERR_FILENO);
    ::dup2(fd, STDOUT_FILENO);
    auto argv = argv_of(args);
    ::execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  output = s.str();
  ::unlink(path.c_str());
  return decode(status);
}

}  // namespace stewart::test
