// Speed of the learner (issue 4, item 9): one query selection (Algorithm 3 with minVertex) on the
// facility with its large rule set, exact over all 72 tasks (target: median <= 100 ms) and over L' = 5
// (<= 25 ms), after 0 and after 10 answers of a simulated user; the same for maxregret over L' = 5
// (issue 12: <= 100 ms); and the default synthetic study
// (31 participants x 20 iterations, all metrics, --jobs 2: <= 120 s and 1 GB).
// Issue 12, item 9: the posterior policies' query selection over L' = 5 (volume, infogain; <= 100 ms)
// and one Bayesian update after an answer (<= 50 ms), with the bayes learner's default settings.
#include <sys/resource.h>

#include <cstdlib>
#include <filesystem>
#include <memory>

#include <benchmark/benchmark.h>

#include "learning/compare.h"
#include "learning/participants.h"
#include "learning/planner_problem.h"
#include "learning/query_selection.h"
#include "learning/random.h"
#include "learning/session.h"
#include "learning/shards.h"
#include "learning/study.h"
#include "learning/users.h"
#include "planner/constraints.h"
#include "planner/lattice_graph.h"
#include "planner/metrics.h"
#include "worlds/rules.h"
#include "worlds/world.h"

namespace {

using namespace aplnav;
using namespace aplnav::learning;

// The facility with the large rule set, built once.
struct Facility {
  planner::Scenario scenario = planner::Scenario::load([] {
    planner::ScenarioOptions o;
    o.rules_path = default_world_dir() + "/rules/large.yaml";
    return o;
  }());
  const planner::LatticeGraph& graph = scenario.graph();
  const planner::ConstraintSet& constraints = scenario.constraints();
  planner::MetricsBaseline baseline = planner::compute_baseline(graph, [] {
    planner::MetricsOptions o;
    o.global = false;
    return o;
  }());
};

const Facility& facility() {
  static const Facility f;
  return f;
}

// range(0): |L'| (0: all tasks); range(1): answers given before the measured selection.
void BM_SelectQuery(benchmark::State& state) {
  const Facility& f = facility();
  const PlannerProblem problem(f.scenario, f.baseline);
  SessionOptions o;
  o.sample = static_cast<int>(state.range(0));
  o.seed = 7;
  o.jobs = 2;
  o.iterations = 1000;
  Session session(problem, o);
  LinearUser user(draw_hidden_weights(problem.constraints(), 1.0, 99));
  for (int i = 0; i < state.range(1) && !session.done(); ++i) {
    const auto q = session.next_query();
    if (!q) break;
    session.answer(user.choose(*q, problem));
  }
  FeasibleSpace space = session.space();
  SelectionOptions sel;
  sel.sample = o.sample;
  sel.jobs = 2;
  std::mt19937_64 rng(1);
  int evaluated = 0;
  std::uint64_t round = 0;
  for (auto _ : state) {
    // no path of an earlier round may help this one
    PlannerProblem::forget_thread_cache();
    const auto c = select_query(problem, space, session.tasks(), sel, rng, ++round);
    benchmark::DoNotOptimize(c);
    if (c) evaluated = static_cast<int>(c->evaluated.size());
  }
  state.counters["constraints"] = problem.dim();
  state.counters["tasks_evaluated"] = evaluated;
  state.counters["rows_of_F"] = space.num_rows();
}
BENCHMARK(BM_SelectQuery)
    ->ArgNames({"sample", "answers"})
    ->Args({0, 0})
    ->Args({0, 10})
    ->Args({5, 0})
    ->Args({5, 10})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(7)
    ->ReportAggregatesOnly(true)
    ->UseRealTime();

// A bayes session with `policy` after `answers` answers of a linear user with drawn hidden weights.
std::unique_ptr<Session> bayes_session(const PlannerProblem& problem, const std::string& policy, int answers, int jobs) {
  SessionOptions o;
  o.policy.name = policy;
  o.learner.model = LearnerModel::kBayes;
  o.sample = 5;
  o.seed = 7;
  o.jobs = jobs;
  o.iterations = 1000;
  auto session = std::make_unique<Session>(problem, o);
  LinearUser user(draw_hidden_weights(problem.constraints(), 1.0, 99));
  for (int i = 0; i < answers && !session->done(); ++i) {
    const auto q = session->next_query();
    if (!q) break;
    session->answer(user.choose(*q, problem));
  }
  return session;
}

// One query selection over L' = 5 by a posterior policy; range(0): answers given before, range(1): the
// posterior samples tried per task (PolicyOptions::candidates, default 16).
void BM_SelectQueryPosterior(benchmark::State& state, const std::string& policy) {
  const Facility& f = facility();
  const PlannerProblem problem(f.scenario, f.baseline);
  const auto session = bayes_session(problem, policy, static_cast<int>(state.range(0)), 2);
  FeasibleSpace space = session->space();
  SelectionOptions sel;
  sel.policy.name = policy;
  sel.policy.candidates = static_cast<int>(state.range(1));
  sel.sample = 5;
  sel.jobs = 2;
  sel.posterior = session->posterior();
  std::mt19937_64 rng(1);
  std::uint64_t round = 0;
  PolicyStats stats;
  for (auto _ : state) {
    // no path of an earlier round may help this one
    PlannerProblem::forget_thread_cache();
    const auto c = select_query(problem, space, session->tasks(), sel, rng, ++round);
    benchmark::DoNotOptimize(c);
    if (c) stats = c->stats;
  }
  state.counters["constraints"] = problem.dim();
  state.counters["samples"] = session->posterior()->size();
  state.counters["path_searches"] = stats.path_searches;
  state.counters["scored"] = stats.scored;
  state.counters["near_ties"] = stats.near_ties;
}
BENCHMARK_CAPTURE(BM_SelectQueryPosterior, volume, std::string("volume"))
    ->ArgNames({"answers", "candidates"})
    ->Args({0, 16})
    ->Args({10, 16})
    ->Args({10, 8})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(7)
    ->ReportAggregatesOnly(true)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_SelectQueryPosterior, infogain, std::string("infogain"))
    ->ArgNames({"answers", "candidates"})
    ->Args({0, 16})
    ->Args({10, 16})
    ->Args({10, 8})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(7)
    ->ReportAggregatesOnly(true)
    ->UseRealTime();

// One Bayesian update: the posterior after range(0) answers takes in the next answer's half-space, on
// range(1) threads.
void BM_PosteriorUpdate(benchmark::State& state) {
  const Facility& f = facility();
  const PlannerProblem problem(f.scenario, f.baseline);
  const int jobs = static_cast<int>(state.range(1));
  const auto session = bayes_session(problem, "infogain", static_cast<int>(state.range(0)), jobs);
  // the next answer, as the linear user gives it
  const auto q = session->next_query();
  LinearUser user(draw_hidden_weights(problem.constraints(), 1.0, 99));
  const bool take = user.choose(*q, problem) == Choice::kAlternative;
  HalfSpace h;
  h.a = phi_vector(take ? q->alternative : q->best) - phi_vector(take ? q->best : q->alternative);
  h.b = (take ? q->best : q->alternative).time_s - (take ? q->alternative : q->best).time_s;
  PosteriorUpdate u;
  for (auto _ : state) {
    state.PauseTiming();
    Posterior post = *session->posterior();
    state.ResumeTiming();
    u = post.add(h, jobs);
    benchmark::DoNotOptimize(u);
  }
  state.counters["samples"] = session->posterior()->size();
  state.counters["ess"] = u.ess;
  state.counters["stages"] = u.stages;
  state.counters["evaluations"] = static_cast<double>(u.sampler.evaluations);
}
BENCHMARK(BM_PosteriorUpdate)
    ->ArgNames({"answers", "jobs"})
    ->Args({0, 1})
    ->Args({10, 1})
    ->Args({10, 2})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(7)
    ->ReportAggregatesOnly(true)
    ->UseRealTime();

// The maxregret policy's query selection (issue 12, item 9: L' = 5, median <= 100 ms), Algorithm 3
// choosing between tasks by regret (TaskChoice maxscore). range(0): |L'| (0: all tasks); range(1):
// answers of a simulated user to maxregret's own queries before the measured selection; range(2): i_max
// (pops of the vertexSearch that completes the policy, as for minVertex).
void BM_SelectQueryMaxRegret(benchmark::State& state) {
  const Facility& f = facility();
  const PlannerProblem problem(f.scenario, f.baseline);
  SessionOptions o;
  o.policy.name = "maxregret";
  o.policy.i_max = static_cast<int>(state.range(2));
  o.task_choice = make_task_choice(MaxScore::kName);
  o.sample = static_cast<int>(state.range(0));
  o.seed = 7;
  o.jobs = 2;
  o.iterations = 1000;
  Session session(problem, o);
  LinearUser user(draw_hidden_weights(problem.constraints(), 1.0, 99));
  for (int i = 0; i < state.range(1) && !session.done(); ++i) {
    const auto q = session.next_query();
    if (!q) break;
    session.answer(user.choose(*q, problem));
  }
  FeasibleSpace space = session.space();
  SelectionOptions sel;
  sel.policy = o.policy;
  sel.task_choice = o.task_choice;
  sel.sample = o.sample;
  sel.jobs = 2;
  std::mt19937_64 rng(1);
  PolicyStats stats;
  double regret = 0.0;
  std::uint64_t round = 0;
  // CPU of the whole process (both threads) over the measured selections
  auto process_cpu_s = [] {
    struct rusage usage {};
    getrusage(RUSAGE_SELF, &usage);
    return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
           1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  };
  const double cpu_before = process_cpu_s();
  for (auto _ : state) {
    // no path of an earlier round may help this one
    PlannerProblem::forget_thread_cache();
    const auto c = select_query(problem, space, session.tasks(), sel, rng, ++round);
    benchmark::DoNotOptimize(c);
    if (c) {
      stats = c->stats;
      regret = c->alternative.score.value_or(0.0);
    }
  }
  state.counters["process_cpu_ms"] = 1e3 * (process_cpu_s() - cpu_before) / static_cast<double>(state.iterations());
  state.counters["constraints"] = problem.dim();
  state.counters["rows_of_F"] = space.num_rows();
  state.counters["lp_queries"] = stats.lp_queries;
  state.counters["path_searches"] = stats.path_searches;
  state.counters["regret"] = regret;
}
BENCHMARK(BM_SelectQueryMaxRegret)
    ->ArgNames({"sample", "answers", "i_max"})
    ->Args({5, 0, 50})
    ->Args({5, 10, 50})
    ->Args({0, 0, 50})
    ->Args({0, 10, 50})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(7)
    ->ReportAggregatesOnly(true)
    ->UseRealTime();

// The default study: 31 participants x 20 iterations, every metric, two threads.
void BM_DefaultStudy(benchmark::State& state) {
  const std::filesystem::path out = std::filesystem::temp_directory_path() / "aplnav_bench_study";
  for (auto _ : state) {
    std::filesystem::remove_all(out);
    StudyOptions o;
    o.out_dir = out.string();
    o.jobs = 2;
    const StudyResult r = run_study(o);
    benchmark::DoNotOptimize(r.rows.size());
  }
  // memory and CPU of the whole process, all threads
  struct rusage usage {};
  getrusage(RUSAGE_SELF, &usage);
  state.counters["max_rss_MB"] = static_cast<double>(usage.ru_maxrss) / 1024.0;
  state.counters["process_cpu_s"] = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                                    1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  std::filesystem::remove_all(out);
}
BENCHMARK(BM_DefaultStudy)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

// The default comparison grid of `aplnav compare` (issue 12, item 9: <= 20 min): every policy x the
// learners it works with x three simulated users x 31 participants, one seed, 20 iterations, L' = 5,
// diagnostics on, no global ratio; two threads. Long: run it with --benchmark_filter=BM_DefaultCompare.
void BM_DefaultCompare(benchmark::State& state) {
  // APLNAV_BENCH_COMPARE_OUT keeps the run's folder (with plots) there, e.g. for the README's table
  const char* keep = std::getenv("APLNAV_BENCH_COMPARE_OUT");
  const std::filesystem::path out =
      keep && *keep ? std::filesystem::path(keep) : std::filesystem::temp_directory_path() / "aplnav_bench_compare";
  std::size_t sessions = 0;
  for (auto _ : state) {
    std::filesystem::remove_all(out);
    CompareOptions o = default_compare_options();
    o.out_dir = out.string();
    o.jobs = 2;
    o.plots = keep && *keep;
    const CompareResult r = run_compare(o);
    sessions = r.runs.size();
    benchmark::DoNotOptimize(sessions);
  }
  struct rusage usage {};
  getrusage(RUSAGE_SELF, &usage);
  state.counters["sessions"] = static_cast<double>(sessions);
  state.counters["max_rss_MB"] = static_cast<double>(usage.ru_maxrss) / 1024.0;
  if (!(keep && *keep)) std::filesystem::remove_all(out);
}
BENCHMARK(BM_DefaultCompare)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

// Merging the shards of a 1000-participant study (issue 13: <= 5 s): 4 shards of short sessions on the
// tiny world (2 iterations each, made before the clock starts), then `aplnav study merge` into a fresh
// folder: the manifests checked, 1000 logs and rule files copied and read back, the table, CSV and plots
// written. APLNAV_BENCH_MERGE_DIR keeps the shards between runs (they are made once).
void BM_MergeStudy1000(benchmark::State& state) {
  const char* keep = std::getenv("APLNAV_BENCH_MERGE_DIR");
  const std::filesystem::path dir =
      keep && *keep ? std::filesystem::path(keep) : std::filesystem::temp_directory_path() / "aplnav_bench_merge";
  StudyOptions o;
  o.world_path = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";
  o.participants = 1000;
  o.session.iterations = 2;
  o.session.sample = 2;
  o.jobs = 2;
  o.plots = false;
  std::vector<std::string> shards;
  for (int i = 0; i < 4; ++i) {
    const std::filesystem::path shard = dir / ("shard" + std::to_string(i));
    shards.push_back(shard.string());
    if (std::filesystem::exists(shard / "shard.json")) continue;
    StudyOptions s = o;
    s.out_dir = shard.string();
    s.shard = Shard{i, 4};
    run_study(s);
  }
  std::uintmax_t bytes = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir / "shard0")) {
    if (e.is_regular_file()) bytes += e.file_size();
  }
  std::size_t rows = 0;
  for (auto _ : state) {
    state.PauseTiming();
    std::filesystem::remove_all(dir / "merged");
    state.ResumeTiming();
    rows = merge_study((dir / "merged").string(), shards, 2, true).rows.size();
  }
  state.counters["participants"] = static_cast<double>(rows);
  state.counters["shard0_MB"] = static_cast<double>(bytes) / 1e6;
  if (!(keep && *keep)) std::filesystem::remove_all(dir);
}
BENCHMARK(BM_MergeStudy1000)->Unit(benchmark::kSecond)->Iterations(3)->UseRealTime();

}  // namespace
