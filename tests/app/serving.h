// `aplnav serve` run in the background by a test as a researcher runs it, for the app tests that talk to
// a live server: started with its arguments, its output kept in a file, stopped with SIGTERM.
#pragma once

#include <csignal>
#include <string>

#include <catch2/catch.hpp>

#include "tests/test_util.h"

namespace aplnav::test {

class Serving {
 public:
  // Starts `aplnav serve ARGS` with its output in `log` and waits (up to 10 s) for the line saying
  // where it listens; `output` is what it printed by then (check it for "listening on").
  Serving(const std::string& args, const std::string& log) : log_(log) {
    const auto start = run(aplnav_binary() + " serve " + args + " > " + log + " 2>&1 & echo $!");
    REQUIRE(start.exit_code == 0);
    pid_ = std::stoi(start.output);
    for (int i = 0; i < 200 && output.find("listening on") == std::string::npos; ++i) {
      run("sleep 0.05");
      output = read_file(log);
    }
  }
  ~Serving() { stop(); }
  Serving(const Serving&) = delete;
  Serving& operator=(const Serving&) = delete;

  // The port of the "listening on" line.
  std::string port() const {
    const std::size_t at = output.find("127.0.0.1:") + 10;
    return output.substr(at, output.find('/', at) - at);
  }
  // Stops the server (once; later calls only read) and returns its whole output.
  std::string stop() {
    if (pid_ != 0) {
      kill(pid_, SIGTERM);
      for (int i = 0; i < 100 && read_file(log_).find("stopped") == std::string::npos; ++i) run("sleep 0.05");
      pid_ = 0;
    }
    return read_file(log_);
  }

  std::string output;  // up to the "listening on" line

 private:
  std::string log_;
  int pid_ = 0;
};

}  // namespace aplnav::test
