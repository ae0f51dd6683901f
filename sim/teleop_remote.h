// A command source driven from other threads: a server hands it the key events of a participant's
// browser while the trial's own thread polls it once per control step. Events are queued with the
// wall-clock time they arrived and applied, in order, at the next poll, so a key pressed and released
// between two polls still counts. A connection that has gone quiet (no event and no sign of life for
// the idle timeout) ends the trial as "abandoned"; the server may also end it ("stopped"). Keys map to
// twists as for the desktop keyboard (sim/teleop_source.h KeyState and KeyMapping).
#pragma once

#include <chrono>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "sim/teleop_source.h"

namespace aplnav::sim {

// A key of a browser's keyboard event: the names parse_key knows (up down left right w a s d space
// stop escape esc end) and the browser's KeyboardEvent.key names of the arrows (ArrowUp, ArrowDown,
// ArrowLeft, ArrowRight) and of the space bar (" "), case-insensitive. nullopt for any other name.
std::optional<TeleopKey> parse_remote_key(const std::string& name);

class RemoteKeySource : public CommandSource {
 public:
  using Clock = std::chrono::steady_clock;

  // An event as the trial's thread applied it.
  struct Applied {
    long sequence = 0;          // submit()'s number
    double t_s = 0;             // the control step's time it took effect at
    Clock::time_point submitted;
  };

  // `idle_timeout_s` > 0: the trial ends as "abandoned" at the first poll that finds no event and no
  // touch() for that long (counted from construction, the latest event or touch).
  RemoteKeySource(KeyMapping mapping, double idle_timeout_s);

  // Queues a key event (any thread). Returns its sequence number (1, 2, ...), or 0 if the source has
  // ended: it returned `end` from a poll, or finished() was called, so the event would never be applied.
  long submit(TeleopKey key, bool press);
  // Counts as a sign of life (any thread), e.g. a poll of the trial's state.
  void touch();
  // Ends the trial at the next poll with this outcome (any thread), e.g. "stopped" when the server shuts down.
  void request_end(const std::string& outcome);
  // Refuses further events (any thread): the trial has ended for another reason (goal, collision, time).
  void finished();
  bool ended() const;

  // The trial's thread.
  SourceCommand poll(double t_s) override;
  bool real_time() const override { return true; }
  std::string describe() const override { return "remote keys"; }

  // The events applied since the last call, in order (the trial's thread; e.g. its observer measures
  // how long each took to reach the published pose).
  std::vector<Applied> take_applied();

 private:
  struct Event {
    long sequence = 0;
    TeleopKey key = TeleopKey::kStop;
    bool press = true;
    Clock::time_point submitted;
  };

  const KeyMapping mapping_;
  const Clock::duration idle_timeout_;
  mutable std::mutex mutex_;
  // guarded by mutex_
  std::vector<Event> queue_;
  long next_sequence_ = 1;
  Clock::time_point last_activity_;
  std::string end_outcome_;   // request_end's
  bool end_requested_ = false;
  bool ended_ = false;
  // the trial's thread only
  KeyState keys_;
  std::vector<Applied> applied_;
};

}  // namespace aplnav::sim
