// The study interface's next-query latency on the facility (issue 16, item 2): over loopback HTTP, the
// time from posting an answer until the response with the next query has arrived and its image has
// been fetched, with the real learner (minVertex, |L'| = 5, 20 iterations) and query renderer, for
// participants with the facility's typical rule set (21 rules).
//   BM_StudyNextQueryFacility  one participant after another; each benchmark iteration is one answer
//   BM_StudyThinkTime/50       50 participants at once, each thinking 3-8 s (uniform) before every
//                              answer, on the real clock (no compression: a study's 20 answers take
//                              about 2 minutes); p50, p95 and max over every answer
//   BM_StudyNoPause/20         20 participants at once answering as soon as the query is there
// The first query of each participant (after the specification questionnaire) is not counted in the
// answer figures; its own worst case is reported as first_max_ms. engine_p50_ms and engine_p95_ms are
// the server's own part of the answers' times (the learner and the image; FacilityServer::engine_ms).
// The clients send with TCP_NODELAY, as browsers do.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <mutex>
#include <random>
#include <thread>

#include "study/export.h"
#include "study/results.h"
#include "study/planner_preview.h"
#include "study/learner.h"
#include "study/query_renderer.h"
#include "study/server.h"
#include "worlds/rules.h"

// after Eigen: glibc's <resolv.h>, which httplib includes, defines a macro `_res` that Eigen uses
#include <httplib.h>

namespace {

using nlohmann::json;
using namespace aplnav;
using Clock = std::chrono::steady_clock;

// The page's JSON for a rules.yaml file.
json page_rules(const RuleSet& rules) {
  json out = json::array();
  for (const Rule& r : rules.rules) {
    json pts = json::array();
    for (const Vec2& p : r.polygon.points) pts.push_back({p.x(), p.y()});
    json j = {{"id", r.id}, {"type", to_string(r.type)}, {"polygon", pts}};
    if (rule_kind(r.type).road) {
      const Vec2 c = r.polygon.centroid();
      j["direction"] = {{c.x(), c.y()}, {c.x() + r.direction.x(), c.y() + r.direction.y()}};
    }
    if (rule_kind(r.type).speed_factor) j["factor"] = r.speed_factor;
    out.push_back(j);
  }
  return json{{"rules", out}};
}

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// A study server on the facility with the real engines and a fresh database, serving on a thread.
class FacilityServer {
 public:
  // On a fresh database, or (`db_path`) on a copy of that one.
  explicit FacilityServer(const std::string& db_path = "") {
    if (!mkdtemp(dir_)) throw std::runtime_error("mkdtemp failed");
    if (!db_path.empty()) std::filesystem::copy_file(db_path, std::string(dir_) + "/study.db");
    db_ = std::make_unique<study::StudyDb>(std::string(dir_) + "/study.db");
    preview_ = std::make_unique<study::PlannerPreview>(base());
    if (!std::getenv("APLNAV_BENCH_NO_IMAGES")) renderer_ = std::make_unique<study::OsmesaQueryRenderer>(base().world());
    engine_ = std::make_unique<study::LearnerInteraction>(base(), study::LearnerSettings{}, renderer_.get());
    exporter_ = std::make_unique<study::BackgroundExport>(*db_, base(), std::string(dir_) + "/exports");
    study::ServerOptions options;
    options.exporter = exporter_.get();
    options.web_dir = std::string(APLNAV_SOURCE_DIR) + "/study/web";
    server_ = std::make_unique<study::StudyServer>(base().world(), *db_, engine_.get(), preview_.get(), options);
    port_ = server_->bind("127.0.0.1", 0);
    serving_ = std::thread([this] { server_->run(); });
  }
  ~FacilityServer() {
    server_->stop();
    serving_.join();
    server_.reset();
    exporter_->wait();
    exporter_.reset();
    engine_.reset();
    std::filesystem::remove_all(dir_);
  }
  int port() const { return port_; }
  // The experimenter's exports, as /api/admin/export starts them.
  study::BackgroundExport& exporter() { return *exporter_; }

  // The server's own time for each query after the first of every participant, sorted: from the
  // answer's arrival at the engine until the next query and its image were ready (QueryRecord::
  // compute_ms; without HTTP, the database and waiting for the connection's thread) [ms].
  std::vector<double> engine_ms() {
    std::vector<double> out;
    for (const study::ParticipantRecord& p : db_->participants()) {
      for (const study::QueryRecord& q : db_->queries(p.id)) {
        if (q.iteration > 1) out.push_back(q.compute_ms);
      }
    }
    std::sort(out.begin(), out.end());
    return out;
  }

  static const planner::Scenario& base() {
    static const planner::Scenario s = planner::Scenario::load([] {
      planner::ScenarioOptions o;
      o.rules_path = "none";
      return o;
    }());
    return s;
  }

 private:
  char dir_[32] = "/tmp/aplnav-bench-XXXXXX";
  std::unique_ptr<study::StudyDb> db_;
  std::unique_ptr<study::PlannerPreview> preview_;
  std::unique_ptr<study::OsmesaQueryRenderer> renderer_;
  std::unique_ptr<study::LearnerInteraction> engine_;
  std::unique_ptr<study::BackgroundExport> exporter_;
  std::unique_ptr<study::StudyServer> server_;
  int port_ = 0;
  std::thread serving_;
};

// One simulated participant over HTTP: registered and taken to their first query by start(), then
// answer() posts an answer and fetches the next query's image.
class BenchParticipant {
 public:
  BenchParticipant(int port, std::string code) : client_("127.0.0.1", port), code_(std::move(code)) {
    client_.set_read_timeout(120);
    client_.set_keep_alive(true);
    // as browsers do: a request's headers and body go out at once, not 40 ms apart (Nagle's algorithm
    // waiting for the server's delayed acknowledgement)
    client_.set_tcp_nodelay(true);
  }

  // Registers, answers the trust question, submits the typical rules and the specification
  // questionnaire; returns the time until the first query (and its image) was there [ms].
  double start() {
    static const json rules =
        page_rules(load_rules(std::string(APLNAV_SOURCE_DIR) + "/worlds/facility/rules/typical.yaml"));
    token_ = post("/api/participants", {{"participant_id", code_}, {"consent", true}})["token"];
    post("/api/questionnaire/trust", {{"answers", {{"trust", 5}}}});
    const auto r = client_.Put("/api/rules", {{"Authorization", "Bearer " + token_}}, rules.dump(), "application/json");
    if (!r || r->status != 200) throw std::runtime_error("rules refused: " + (r ? r->body : std::string()));
    post("/api/specification/submit", json::object());
    const auto t0 = Clock::now();
    query_ = post("/api/questionnaire/specification_assessment", {{"answers", {{"how_well", 5}, {"confidence", 5}}}})
                 .value("query", json());
    fetch_image();
    return ms_since(t0);
  }

  bool done() const { return query_.is_null(); }

  // Answers the open query (path A on odd iterations, B on even ones, a reason when asked) and
  // waits for the next query and its image; returns that time [ms].
  double answer() {
    const auto t0 = Clock::now();
    const int k = query_["iteration"];
    json a = {{"iteration", k}, {"choice", k % 2 ? "A" : "B"}, {"rating_a", 3}, {"rating_b", 3}};
    if (query_.value("reason_asked", false)) a["reason"] = "bench";
    query_ = post("/api/answer", a).value("query", json());
    fetch_image();
    return ms_since(t0);
  }

 private:
  json post(const std::string& path, const json& body) {
    const auto r = client_.Post(path.c_str(), {{"Authorization", "Bearer " + token_}}, body.dump(), "application/json");
    if (!r || r->status >= 400) throw std::runtime_error(path + ": " + (r ? r->body : std::string("no reply")));
    return json::parse(r->body);
  }
  void fetch_image() {
    if (query_.is_null() || !query_.value("image", false)) return;
    const auto img = client_.Get(("/api/query/" + std::to_string(query_["iteration"].get<int>()) + "/image").c_str(),
                                 {{"Authorization", "Bearer " + token_}});
    if (!img || img->status != 200) throw std::runtime_error("image missing");
    benchmark::DoNotOptimize(img->body.size());
  }

  httplib::Client client_;
  std::string code_;
  std::string token_;
  json query_;
};

// The p-quantile (0..1) of sorted values, by the nearest rank.
double quantile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(sorted.size())));
  return sorted[std::min(sorted.size() - 1, k == 0 ? 0 : k - 1)];
}

void BM_StudyNextQueryFacility(benchmark::State& state) {
  try {
    FacilityServer server;
    int participants = 0;
    auto participant = std::make_unique<BenchParticipant>(server.port(), "B" + std::to_string(++participants));
    participant->start();
    std::vector<double> times_ms;  // per answer, for the median and the worst case
    for (auto _ : state) {
      if (participant->done()) {
        state.PauseTiming();
        participant = std::make_unique<BenchParticipant>(server.port(), "B" + std::to_string(++participants));
        participant->start();
        state.ResumeTiming();
      }
      times_ms.push_back(participant->answer());
    }
    std::sort(times_ms.begin(), times_ms.end());
    state.counters["median_ms"] = quantile(times_ms, 0.5);
    state.counters["max_ms"] = times_ms.back();
    const std::vector<double> engine = server.engine_ms();
    state.counters["engine_p50_ms"] = quantile(engine, 0.5);
    state.counters["participants"] = participants;
    state.counters["answers"] = static_cast<double>(times_ms.size());
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}
BENCHMARK(BM_StudyNextQueryFacility)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(40);

// `n` participants at once, each on its own connection and thread, arriving over the first 5 s and
// thinking uniformly 3-8 s before each answer when `think` (else not at all), until their sessions end.
// With `db_path`, on a copy of that database, and the experimenter's exports run one after another
// in the background (BackgroundExport at nice 19, as /admin starts them) from the first answer until
// the last participant is done.
void run_concurrent(benchmark::State& state, bool think, const std::string& db_path = "") {
  const int n = static_cast<int>(state.range(0));
  for (auto _ : state) {
    try {
      FacilityServer server(db_path);
      std::atomic<int> running{n};
      std::thread exports;
      int exports_done = 0;
      if (!db_path.empty()) {
        exports = std::thread([&] {
          std::this_thread::sleep_for(std::chrono::seconds(10));
          while (running.load() > 0) {
            server.exporter().start();
            server.exporter().wait();
            if (server.exporter().status()["state"] != "done") break;
            if (running.load() > 0) ++exports_done;  // finished while participants were live
          }
        });
      }
      std::mutex mutex;
      std::vector<double> answers_ms, first_ms;
      std::string error;
      std::vector<std::thread> threads;
      for (int i = 0; i < n; ++i) {
        threads.emplace_back([&, i] {
          try {
            std::mt19937_64 rng(1000 + static_cast<std::uint64_t>(i));
            std::uniform_real_distribution<double> arrival(0.0, 5.0), pause(3.0, 8.0);
            std::this_thread::sleep_for(std::chrono::duration<double>(arrival(rng)));
            BenchParticipant p(server.port(), "C" + std::to_string(i + 1));
            const double first = p.start();
            {
              std::lock_guard lock(mutex);
              first_ms.push_back(first);
            }
            while (!p.done()) {
              if (think) std::this_thread::sleep_for(std::chrono::duration<double>(pause(rng)));
              const double t = p.answer();
              std::lock_guard lock(mutex);
              answers_ms.push_back(t);
            }
          } catch (const std::exception& e) {
            std::lock_guard lock(mutex);
            error = e.what();
          }
          --running;
        });
      }
      for (std::thread& t : threads) t.join();
      if (exports.joinable()) exports.join();
      if (!db_path.empty()) {
        state.counters["exports_done"] = exports_done;
        const json last = server.exporter().status();
        if (last["state"] == "failed") throw std::runtime_error("export failed: " + last.value("error", std::string()));
      }
      if (!error.empty()) throw std::runtime_error(error);
      std::sort(answers_ms.begin(), answers_ms.end());
      std::sort(first_ms.begin(), first_ms.end());
      state.counters["p50_ms"] = quantile(answers_ms, 0.5);
      state.counters["p95_ms"] = quantile(answers_ms, 0.95);
      state.counters["max_ms"] = answers_ms.empty() ? 0.0 : answers_ms.back();
      state.counters["first_max_ms"] = first_ms.empty() ? 0.0 : first_ms.back();
      state.counters["answers"] = static_cast<double>(answers_ms.size());
      const std::vector<double> engine = server.engine_ms();
      state.counters["engine_p50_ms"] = quantile(engine, 0.5);
      state.counters["engine_p95_ms"] = quantile(engine, 0.95);
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());
      break;
    }
  }
}

void BM_StudyThinkTime(benchmark::State& state) { run_concurrent(state, true); }
void BM_StudyNoPause(benchmark::State& state) { run_concurrent(state, false); }
BENCHMARK(BM_StudyThinkTime)->Arg(50)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);
BENCHMARK(BM_StudyNoPause)->Arg(20)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace

namespace {

// A study database of `n` participants through the API (no HTTP, no images) who all finished the
// interaction phase on the facility with the typical rules (20 iterations), answering A and B by turns.
void fill_finished_study(study::StudyDb& db, int n) {
  const planner::Scenario& base = FacilityServer::base();
  study::LearnerInteraction engine(base, study::LearnerSettings{}, nullptr);
  study::StudyApi api(base.world(), db, &engine, nullptr, study::ApiOptions{});
  const json rules = page_rules(load_rules(std::string(APLNAV_SOURCE_DIR) + "/worlds/facility/rules/typical.yaml"));
  std::vector<std::thread> threads;
  std::mutex mutex;
  std::string error;
  for (int w = 0; w < 2; ++w) {
    threads.emplace_back([&, w] {
      try {
        for (int i = w; i < n; i += 2) {
          const auto ok = [](const study::ApiReply& r) {
            if (r.status >= 400) throw std::runtime_error(r.body);
            return r.json();
          };
          study::ApiRequest r;
          r.body = json{{"participant_id", "E" + std::to_string(i + 1)}, {"consent", true}}.dump();
          r.token = ok(api.join(r))["token"];
          r.body = json{{"answers", {{"trust", 5}}}}.dump();
          ok(api.questionnaire(r, "trust"));
          r.body = rules.dump();
          ok(api.save_rules(r));
          r.body = "";
          ok(api.submit_specification(r));
          r.body = json{{"answers", {{"how_well", 5}, {"confidence", 5}}}}.dump();
          json s = ok(api.questionnaire(r, "specification_assessment"));
          while (s.contains("query")) {
            const int k = s["query"]["iteration"];
            json a = {{"iteration", k}, {"choice", (k + i) % 2 ? "A" : "B"}, {"rating_a", 3}, {"rating_b", 3}};
            if (s["query"].value("reason_asked", false)) a["reason"] = "=1+1";
            r.body = a.dump();
            s = ok(api.answer(r));
          }
          for (const char* q : {"interaction_assessment"}) {
            r.body = json{{"answers", {{"how_well", 4}, {"confidence", 4}}}}.dump();
            ok(api.questionnaire(r, q));
          }
        }
      } catch (const std::exception& e) {
        std::lock_guard lock(mutex);
        error = e.what();
      }
    });
  }
  for (std::thread& t : threads) t.join();
  if (!error.empty()) throw std::runtime_error(error);
}

// A study of 31 finished participants on the facility, made once per process (not timed).
struct FinishedStudy {
  char dir[32] = "/tmp/aplnav-bench-XXXXXX";
  std::unique_ptr<study::StudyDb> db;
  double fill_s = 0.0;
  FinishedStudy() {
    if (!mkdtemp(dir)) throw std::runtime_error("mkdtemp failed");
    db = std::make_unique<study::StudyDb>(std::string(dir) + "/study.db");
    const auto t0 = Clock::now();
    fill_finished_study(*db, 31);
    fill_s = ms_since(t0) / 1000.0;
  }
  ~FinishedStudy() {
    db.reset();
    std::filesystem::remove_all(dir);
  }
};

// `aplnav study export` of a study of 31 participants on the facility who all finished (issue 16,
// item 6: within 10 s): arg 0 without the global time ratio (--no-global), measuring every session;
// arg 1 with it (the command's default), the sessions measured beforehand by the server's background
// measurer (BackgroundMeasurer at nice 19, as `aplnav serve` runs it; its time is background_s).
void BM_StudyExport(benchmark::State& state) {
  try {
    static FinishedStudy study;
    study::StudyResultsOptions options;
    options.global_metrics = state.range(0) != 0;
    if (options.global_metrics) {
      const auto t0 = Clock::now();
      study::BackgroundMeasurer measurer(*study.db, FacilityServer::base(), options);
      for (const study::ParticipantRecord& p : study.db->participants()) measurer.add(p.id);
      measurer.wait_idle();
      state.counters["background_s"] = ms_since(t0) / 1000.0;
    }
    for (auto _ : state) {
      const study::ExportSummary s =
          study::export_study(*study.db, FacilityServer::base(), std::string(study.dir) + "/out", options);
      if (s.participants != 31 || !s.left_out.empty()) throw std::runtime_error("participants left out");
    }
    state.counters["fill_s"] = study.fill_s;
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}
BENCHMARK(BM_StudyExport)->ArgName("global")->Arg(0)->Arg(1)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

// The export's session logs (sessions/<participant_id>.jsonl) of the same 31 finished facility
// participants (target: within 2 s): each session replayed through the learner from the database's
// answers, checked against the server's w_final and logged, on the export's 2 threads. The sessions
// are measured beforehand (study_results, as the export does before it writes the logs; measure_s).
void BM_StudySessionLogs(benchmark::State& state) {
  try {
    static FinishedStudy study;
    study::StudyResultsOptions options;
    options.global_metrics = false;
    const auto t0 = Clock::now();
    const study::StudyResults results = study::study_results(*study.db, FacilityServer::base(), options);
    state.counters["measure_s"] = ms_since(t0) / 1000.0;
    const study::ScenarioOf scenario_of = [](const study::ParticipantRecord&) -> const planner::Scenario& {
      return FacilityServer::base();
    };
    const std::string dir = std::string(study.dir) + "/sessions";
    std::vector<std::string> logs;
    // the whole process's CPU time (both threads), which says what an idle 2-core machine takes
    const auto process_cpu_s = [] {
      rusage usage{};
      getrusage(RUSAGE_SELF, &usage);
      return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
             1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
    };
    const double cpu_before = process_cpu_s();
    for (auto _ : state) {
      logs = study::write_session_logs(*study.db, scenario_of, results, dir, options);
      if (logs.size() != 31) throw std::runtime_error("not every participant's log was written");
    }
    state.counters["process_cpu_s"] = process_cpu_s() - cpu_before;
    double bytes = 0, records = 0;
    for (const std::string& path : logs) {
      bytes += static_cast<double>(std::filesystem::file_size(path));
      std::ifstream in(path);
      records += static_cast<double>(std::count(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>(), '\n'));
    }
    state.counters["logs"] = static_cast<double>(logs.size());
    state.counters["records"] = records;
    state.counters["MB"] = bytes / 1e6;
    state.counters["fill_s"] = study.fill_s;
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}
BENCHMARK(BM_StudySessionLogs)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace

namespace {

// Issue 16 item 3: 50 participants thinking 3-8 s, as BM_StudyThinkTime/50, while the experimenter's
// exports of a study holding 31 finished participants (none measured yet, so the first export
// measures every session with the global ratio, the slow case) run one after another at nice 19;
// the live participants' p95 and max are to stay within item 2's.
void BM_StudyThinkTimeExporting(benchmark::State& state) {
  try {
    static FinishedStudy study;
    // closed while it is copied: the last connection's close moves the write-ahead log into the file
    const std::string path = std::string(study.dir) + "/study.db";
    study.db.reset();
    run_concurrent(state, true, path);
    study.db = std::make_unique<study::StudyDb>(path);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}
BENCHMARK(BM_StudyThinkTimeExporting)->Arg(50)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace
