// Key events from other threads as a command source.
#include "sim/teleop_remote.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace aplnav::sim {

std::optional<TeleopKey> parse_remote_key(const std::string& name) {
  std::string n = name;
  for (char& c : n) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (n == "arrowup") return TeleopKey::kForward;
  if (n == "arrowdown") return TeleopKey::kBackward;
  if (n == "arrowleft") return TeleopKey::kLeft;
  if (n == "arrowright") return TeleopKey::kRight;
  if (n == " ") return TeleopKey::kStop;
  return parse_key(n);
}

namespace {

RemoteKeySource::Clock::duration idle_duration(double seconds) {
  if (!(seconds > 0) || !std::isfinite(seconds)) return RemoteKeySource::Clock::duration::max();
  return std::chrono::duration_cast<RemoteKeySource::Clock::duration>(std::chrono::duration<double>(seconds));
}

}  // namespace

RemoteKeySource::RemoteKeySource(KeyMapping mapping, double idle_timeout_s)
    : mapping_(mapping), idle_timeout_(idle_duration(idle_timeout_s)), last_activity_(Clock::now()) {}

long RemoteKeySource::submit(TeleopKey key, bool press) {
  const auto now = Clock::now();
  std::lock_guard<std::mutex> lock(mutex_);
  if (ended_) return 0;
  last_activity_ = now;
  const long sequence = next_sequence_++;
  queue_.push_back({sequence, key, press, now});
  return sequence;
}

void RemoteKeySource::touch() {
  const auto now = Clock::now();
  std::lock_guard<std::mutex> lock(mutex_);
  last_activity_ = std::max(last_activity_, now);
}

void RemoteKeySource::request_end(const std::string& outcome) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (end_requested_ || ended_) return;
  end_requested_ = true;
  end_outcome_ = outcome;
}

void RemoteKeySource::finished() {
  std::lock_guard<std::mutex> lock(mutex_);
  ended_ = true;
}

bool RemoteKeySource::ended() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return ended_;
}

SourceCommand RemoteKeySource::poll(double t_s) {
  std::vector<Event> events;
  SourceCommand cmd;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    events.swap(queue_);
    const bool idle = Clock::now() - last_activity_ > idle_timeout_;
    if (end_requested_) {
      cmd.end = true;
      cmd.outcome = end_outcome_;
    } else if (events.empty() && idle) {
      cmd.end = true;
      cmd.outcome = "abandoned";
    }
  }
  std::string cause;
  for (const Event& e : events) {
    if (e.press) {
      keys_.press(e.key);
    } else {
      keys_.release(e.key);
    }
    cause += (cause.empty() ? "key " : ",") + std::string(to_string(e.key)) + (e.press ? " pressed" : " released");
    applied_.push_back({e.sequence, t_s, e.submitted});
  }
  cmd.twist = keys_.twist(mapping_);
  cmd.cause = std::move(cause);
  if (keys_.end_requested() && !cmd.end) {
    cmd.end = true;
    cmd.outcome = "ended";
  }
  if (cmd.end) {
    std::lock_guard<std::mutex> lock(mutex_);
    ended_ = true;
  }
  return cmd;
}

std::vector<RemoteKeySource::Applied> RemoteKeySource::take_applied() {
  std::vector<Applied> out;
  out.swap(applied_);
  return out;
}

}  // namespace aplnav::sim
