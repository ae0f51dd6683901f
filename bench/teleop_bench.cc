// Teleoperation in the browser, the server's side (study/teleop_service.h): 4 participants drive the
// facility at once, each trial simulated in real time on a thread of its own, fed by synthetic key
// events (a press or release of up, down, left, right or space every 100-300 ms, uniform, from a seed
// per participant) while a page thread per participant polls the state at 20 Hz with the trail since
// its last poll, as the browser would. Each trial runs for 30 s of simulated time (it ends with
// "timeout"; collisions do not end it here, so every trial runs the whole time).
//   BM_TeleopFacility/4   per trial: rtf = simulated time / wall time from the first step to the
//                         last (the trial is paced to the wall clock, so 1.0 means it kept real time;
//                         a simulation that fell behind would show less), max_lag_ms (largest lag of
//                         the simulation behind the wall clock) and max_lag_at_s (the simulated time
//                         it occurred at), cpu_rtf (simulated time / the trial
//                         thread's CPU time: how many times real time it could run on a core of its
//                         own), and over every trial's key events the command-to-pose latency p50, p95
//                         and max (from an event's submission to the publication of the first state
//                         after the control step it took effect at; the HTTP request and the page's
//                         poll interval come on top); start_ms (building the scene and the log at
//                         start, the worst of the 4).
// No HTTP here: the service's methods are called directly, as the routes will.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include <benchmark/benchmark.h>

#include "planner/scenario.h"
#include "study/teleop_service.h"
#include "worlds/world.h"

namespace {

namespace fs = std::filesystem;
using namespace aplnav;
using Clock = std::chrono::steady_clock;

constexpr double kTrialS = 30;

// The p-quantile (0..1) of sorted values, by the nearest rank.
double quantile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0;
  const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(sorted.size())));
  return sorted[std::min(sorted.size() - 1, rank == 0 ? 0 : rank - 1)];
}

const planner::Scenario& facility() {
  static const planner::Scenario s = [] {
    planner::ScenarioOptions o;
    o.rules_path = default_world_dir() + "/rules/typical.yaml";
    return planner::Scenario::load(o);
  }();
  return s;
}

void BM_TeleopFacility(benchmark::State& state) {
  const int participants = static_cast<int>(state.range(0));
  const std::string folder = (fs::temp_directory_path() / "aplnav_teleop_bench").string();
  for (auto _ : state) {
    fs::remove_all(folder);
    study::TeleopServiceOptions o;
    o.folder = folder;
    o.max_concurrent = participants;
    o.max_time_s = kTrialS;
    o.end_on_collision = false;
    study::TeleopService service(o);
    double start_ms = 0;
    std::vector<std::string> ids;
    for (int i = 0; i < participants; ++i) {
      ids.push_back("B" + std::to_string(i + 1));
      study::TeleopStart st;
      st.participant = ids.back();
      st.kind = "main";
      st.scenario = &facility();
      st.from = i % 2 == 0 ? "storage_a" : "storage_b";
      st.to = i % 2 == 0 ? "dock_1" : "dock_2";
      const auto t0 = Clock::now();
      const study::TeleopReply r = service.start(st);
      start_ms = std::max(start_ms, std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      if (r.status != 201) {
        state.SkipWithError(("start failed: " + r.body.dump()).c_str());
        return;
      }
    }
    std::vector<std::thread> threads;
    for (int i = 0; i < participants; ++i) {
      // the keys
      threads.emplace_back([&service, id = ids[i], i] {
        std::mt19937_64 rng(1234u + static_cast<unsigned>(i));
        std::uniform_int_distribution<int> pause_ms(100, 300), which(0, 4);
        const char* keys[] = {"up", "down", "left", "right", "space"};
        bool held[5] = {false, false, false, false, false};
        for (;;) {
          std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms(rng)));
          // forward most of the time, so that the robot travels
          int k = which(rng);
          if (k == 1 && rng() % 2 == 0) k = 0;
          const bool press = !held[k];
          held[k] = press && k != 4;
          const study::TeleopReply r =
              service.key(id, {{"trial", 1}, {"key", keys[k]}, {"action", press ? "press" : "release"}});
          if (r.status != 200) return;  // the trial has ended
        }
      });
      // the page
      threads.emplace_back([&service, id = ids[i]] {
        long since = 0;
        for (;;) {
          const study::TeleopReply r = service.state(id, since);
          since = r.body["trail_length"].get<long>();
          if (!r.body["outcome"].is_null()) return;
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
      });
    }
    for (auto& t : threads) t.join();

    std::vector<double> latencies_ms;
    double rtf_min = 1e9, cpu_rtf_min = 1e9, lag_max = 0;
    for (int i = 0; i < participants; ++i) {
      const auto s = service.stats(ids[i]);
      const double rtf = s->simulated_s / s->wall_s;
      const double cpu_rtf = s->simulated_s / s->cpu_s;
      state.counters["rtf_" + ids[i]] = rtf;
      state.counters["cpu_rtf_" + ids[i]] = cpu_rtf;
      state.counters["max_lag_ms_" + ids[i]] = 1000 * s->max_lag_s;
      state.counters["max_lag_at_s_" + ids[i]] = s->max_lag_t_s;
      rtf_min = std::min(rtf_min, rtf);
      cpu_rtf_min = std::min(cpu_rtf_min, cpu_rtf);
      lag_max = std::max(lag_max, s->max_lag_s);
      for (double l : s->latencies_s) latencies_ms.push_back(1000 * l);
    }
    std::sort(latencies_ms.begin(), latencies_ms.end());
    state.counters["rtf_min"] = rtf_min;
    state.counters["cpu_rtf_min"] = cpu_rtf_min;
    state.counters["max_lag_ms"] = 1000 * lag_max;
    state.counters["latency_p50_ms"] = quantile(latencies_ms, 0.5);
    state.counters["latency_p95_ms"] = quantile(latencies_ms, 0.95);
    state.counters["latency_max_ms"] = latencies_ms.empty() ? 0.0 : latencies_ms.back();
    state.counters["events"] = static_cast<double>(latencies_ms.size());
    state.counters["start_ms"] = start_ms;
  }
  fs::remove_all(folder);
}
BENCHMARK(BM_TeleopFacility)->Arg(4)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace
