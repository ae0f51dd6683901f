// Participants' learning sessions behind the interaction phase (study/learner.h).
#include "study/learner.h"

#include <random>

#include "learning/feasible_space.h"
#include "worlds/errors.h"

namespace aplnav::study {
namespace {

using nlohmann::json;

json path_json(const learning::Problem& problem, const planner::Scenario& scenario, const learning::PathInfo& path) {
  const planner::LatticeGraph& graph = scenario.graph();
  json points = json::array();
  for (const int v : path.vertices) points.push_back({graph.position(v).x(), graph.position(v).y()});
  // how much of each broken rule, as the features count it (issue 16: the page and the image show it)
  json violations = json::array();
  for (const auto& v : scenario.constraints().rule_violations(graph, path.edges)) {
    violations.push_back({{"rule", v.rule_id}, {"edges", v.edges}, {"length_m", v.length_m}, {"time_s", v.time_s}});
  }
  return {{"time_s", path.time_s},
          {"violated", problem.violated_rules(path)},
          {"violations", violations},
          {"points", points}};
}

}  // namespace

planner::Scenario load_study_scenario(const std::string& world) {
  planner::ScenarioOptions options;
  options.world = world;
  options.rules_path = "none";
  return planner::Scenario::load(options);
}

std::string session_header_record(const LearnerSettings& settings, std::uint64_t seed, const std::string& world) {
  json h = {{"type", "session"},
              {"world", world},
              {"policy", settings.policy.name},
              {"k", settings.policy.k},
              {"i_max", settings.policy.i_max},
              {"sample", settings.sample},
              {"iterations", settings.iterations},
              {"seed", std::to_string(seed)}};
  // the learner, unless it is the paper's feasible space (records of the default do not mention it)
  if (settings.learner.bayes()) h["learner"] = learning::learner_json(settings.learner);
  return h.dump();
}

LearnerSettings settings_from_header(const std::string& record, const std::string& participant) {
  try {
    const json h = json::parse(record);
    if (h.at("type") != "session") throw std::runtime_error("the first record is not the session header");
    LearnerSettings s;
    s.policy.name = learning::checked_policy_name(h.at("policy"));
    s.policy.k = h.at("k");
    s.policy.i_max = h.at("i_max");
    s.sample = h.at("sample");
    s.iterations = h.at("iterations");
    if (h.contains("learner")) s.learner = learning::learner_from_json(h.at("learner"), "participant " + participant);
    return s;
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError("participant " + participant + ": the stored learning session header is unreadable (" +
                     e.what() + ")");
  }
}

std::string final_record(learning::Session& session, int answered) {
  const planner::Weights w = session.final_weights();
  return json{{"type", "final"},
              {"answered", answered},
              {"converged", session.converged()},
              {"accepted", session.accepted()},
              {"inconsistent", session.inconsistent()},
              {"alpha_all", session.alpha_all()},
              {"alpha_tasks", session.alpha_tasks()},
              {"w_final", std::vector<double>(w.data(), w.data() + w.size())}}
      .dump();
}

std::string alternative_label(std::uint64_t participant_seed, int iteration) {
  std::mt19937_64 rng(participant_seed ^ (0x9e3779b97f4a7c15ULL * static_cast<std::uint64_t>(iteration)));
  return (rng() & 1) ? "A" : "B";
}

learning::SessionOptions session_options(const LearnerSettings& settings, std::uint64_t seed) {
  learning::SessionOptions options;
  options.policy = settings.policy;
  options.learner = settings.learner;
  options.iterations = settings.iterations;
  options.sample = settings.sample;
  options.seed = seed;
  options.jobs = settings.jobs;
  return options;
}

std::unique_ptr<ReplayedSession> replay_session(const planner::Scenario& base,
                                                const planner::MetricsBaseline& baseline,
                                                const LearnerSettings& settings, const ParticipantRecord& p,
                                                const std::string& rules_yaml,
                                                const std::vector<QueryRecord>& queries,
                                                const std::vector<AnswerRecord>& answers) {
  auto s = std::make_unique<ReplayedSession>();
  s->rules_yaml = rules_yaml;
  s->scenario = base.with_rules(rules_yaml, "participant " + p.code + " rules");
  planner::MetricsOptions metrics;
  metrics.global = false;
  s->problem = std::make_unique<learning::PlannerProblem>(*s->scenario, baseline, metrics);
  s->session = std::make_unique<learning::Session>(*s->problem, session_options(settings, p.seed));

  // apply the stored answers in order, each to the query the learner asks again
  for (const AnswerRecord& a : answers) {
    const std::size_t k = static_cast<std::size_t>(s->answered);
    const std::string where = "participant " + p.code + ", iteration " + std::to_string(k + 1);
    if (k >= queries.size() || queries[k].iteration != a.iteration) {
      throw InputError(where + ": the answer has no stored query");
    }
    auto q = s->session->done() ? std::nullopt : s->session->next_query();
    if (!q) throw InputError(where + ": the learner has no query left where the database has one");
    if (s->problem->task_name(q->task) != queries[k].task) {
      throw InputError(where + ": the learner asks task " + s->problem->task_name(q->task) + " where the database "
                       "has " + queries[k].task + "; the server runs with other settings than the study did");
    }
    const std::string alternative = json::parse(queries[k].query_json).value("alternative", "");
    s->session->answer(a.choice == alternative ? learning::Choice::kAlternative : learning::Choice::kBest);
    ++s->answered;
  }
  return s;
}

LearnerInteraction::Worker::Worker() : thread_([this] { work(); }) {}

LearnerInteraction::Worker::~Worker() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_one();
  thread_.join();
}

void LearnerInteraction::Worker::run(const std::function<void()>& job) {
  std::packaged_task<void()> task(job);
  auto done = task.get_future();
  ++load_;
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(std::move(task));
  }
  cv_.notify_one();
  // the load counts the job until it has run, whatever it threw
  struct Unload {
    std::atomic<int>& load;
    ~Unload() { --load; }
  } unload{load_};
  done.get();  // rethrows what the job threw
}

void LearnerInteraction::Worker::work() {
  for (;;) {
    std::packaged_task<void()> task;
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) break;
      task = std::move(queue_.front());
      queue_.pop_front();
    }
    task();
  }
  learning::release_thread_lp_memory();
}

LearnerSettings condition_settings(const StudyCondition& condition, const LearnerSettings& threads) {
  LearnerSettings s = threads;
  s.policy = learning::PolicyOptions{};
  s.policy.name = learning::checked_policy_name(condition.policy);
  s.learner = learning::LearnerOptions{};
  s.learner.model = learning::parse_learner_model(condition.learner, "condition " + condition.name + " learner");
  s.sample = condition.sample;
  s.iterations = condition.iterations;
  return s;
}

LearnerInteraction::LearnerInteraction(StudyScenarios scenarios, LearnerSettings settings, QueryImageRenderer* renderer)
    : LearnerInteraction(std::move(scenarios), settings, {{"default", settings}}, renderer) {}

const LearnerSettings& LearnerInteraction::settings_for(const ParticipantRecord& p) const {
  const auto it = conditions_.find(p.condition.empty() ? "default" : p.condition);
  if (it == conditions_.end()) {
    throw InputError("participant " + p.code + " is in condition '" + p.condition +
                     "', which this server's design does not have");
  }
  return it->second;
}

LearnerInteraction::LearnerInteraction(StudyScenarios scenarios, LearnerSettings settings,
                                       std::map<std::string, LearnerSettings> conditions, QueryImageRenderer* renderer)
    : scenarios_(std::move(scenarios)),
      settings_(std::move(settings)),
      conditions_(std::move(conditions)),
      renderer_(renderer) {
  if (conditions_.empty()) throw InputError("the learner needs at least one condition");
  if (settings_.workers < 1) {
    throw InputError("the learner needs at least one worker thread, not " + std::to_string(settings_.workers));
  }
  planner::MetricsOptions metrics;
  metrics.global = false;
  for (int k = 0; k < scenarios_.size(); ++k) {
    baselines_.push_back(planner::compute_baseline(scenarios_.at(k).graph(), metrics));
  }
  for (int i = 0; i < settings_.workers; ++i) workers_.push_back(std::make_unique<Worker>());
  // the renderer's context belongs to its thread, and its start-up is not a participant's wait
  if (renderer_) {
    render_worker_ = std::make_unique<Worker>();
    render_worker_->run([this] { renderer_->prepare(); });
  }
}

LearnerInteraction::~LearnerInteraction() {
  // the sessions' GLPK problems are freed on the threads that made them
  for (auto& entry : slots_) {
    auto& slot = entry.second;  // a plain reference: clang 14 cannot capture a structured binding
    if (slot.worker >= 0 && slot.session) {
      workers_[static_cast<std::size_t>(slot.worker)]->run([&slot] { slot.session.reset(); });
    }
  }
}

LearnerInteraction::Slot& LearnerInteraction::slot_for(std::int64_t participant_id, int& worker) {
  std::lock_guard lock(slots_mutex_);
  Slot& slot = slots_[participant_id];  // std::map: the reference stays valid as others are added
  if (slot.worker < 0) {
    // the worker with the least work queued, the lowest index on a tie
    int best = 0;
    for (int i = 1; i < static_cast<int>(workers_.size()); ++i) {
      if (workers_[static_cast<std::size_t>(i)]->load() < workers_[static_cast<std::size_t>(best)]->load()) best = i;
    }
    slot.worker = best;
  }
  worker = slot.worker;
  return slot;
}

void LearnerInteraction::forget(std::int64_t participant_id) {
  int worker = -1;
  Slot* slot = nullptr;
  {
    std::lock_guard lock(slots_mutex_);
    const auto it = slots_.find(participant_id);
    if (it == slots_.end()) return;
    slot = &it->second;
    worker = slot->worker;
  }
  if (worker >= 0) workers_[static_cast<std::size_t>(worker)]->run([slot] { slot->session.reset(); });
  std::lock_guard lock(slots_mutex_);
  slots_.erase(participant_id);
}

ReplayedSession& LearnerInteraction::up_to_date(Slot& slot_ref, const ParticipantRecord& p,
                                                const std::string& rules_yaml, const std::vector<QueryRecord>& queries,
                                                const std::vector<AnswerRecord>& answers) {
  // the participant's session, rebuilt from the database when it is not in memory (a restart)
  auto& slot = slot_ref.session;
  const bool fits = slot && slot->rules_yaml == rules_yaml && !slot->pending &&
                    slot->answered == static_cast<int>(answers.size());
  bool pending_fits = false;
  if (slot && slot->pending && slot->rules_yaml == rules_yaml &&
      slot->answered + 1 == static_cast<int>(answers.size())) {
    // the usual step: the open query was answered
    const std::string alternative = json::parse(queries.at(answers.size() - 1).query_json).value("alternative", "");
    slot->session->answer(answers.back().choice == alternative ? learning::Choice::kAlternative
                                                               : learning::Choice::kBest);
    slot->pending.reset();
    ++slot->answered;
    pending_fits = true;
  }
  if (!fits && !pending_fits) {
    slot.reset();  // the old session's memory first, on this thread
    const int k = scenarios_.index_of(p.condition);
    slot = replay_session(scenarios_.at(k), baselines_[static_cast<std::size_t>(k)], settings_for(p), p, rules_yaml,
                          queries, answers);
  }
  return *slot;
}

std::vector<std::string> LearnerInteraction::finish(const ParticipantRecord& p, const std::string& rules_yaml,
                                                    const std::vector<QueryRecord>& queries,
                                                    const std::vector<AnswerRecord>& answers) {
  std::vector<std::string> out;
  int worker = -1;
  Slot& slot = slot_for(p.id, worker);
  workers_[static_cast<std::size_t>(worker)]->run([&] {
    ReplayedSession& s = up_to_date(slot, p, rules_yaml, queries, answers);
    out.push_back(final_record(*s.session, s.answered));
    // the session is over: its memory goes now
    slot.session.reset();
  });
  return out;
}

std::optional<PreparedQuery> LearnerInteraction::next_query(const ParticipantRecord& p, const std::string& rules_yaml,
                                                            const std::vector<QueryRecord>& queries,
                                                            const std::vector<AnswerRecord>& answers) {
  std::optional<PreparedQuery> out;
  std::shared_ptr<const RuleSet> rules;  // the participant's rules, for the image
  const World* world = nullptr;          // and their condition's world
  int worker = -1;
  Slot& slot_ref = slot_for(p.id, worker);
  workers_[static_cast<std::size_t>(worker)]->run([&] {
    ReplayedSession& s = up_to_date(slot_ref, p, rules_yaml, queries, answers);

    // the next query, unless the budget is spent or nothing is left to ask
    if (s.session->done()) return;
    auto q = s.session->next_query();
    if (!q) return;
    s.pending = q;
    const int iteration = s.answered + 1;
    const std::string alt = alternative_label(p.seed, iteration);
    const learning::PathInfo& path_a = alt == "A" ? q->alternative : q->best;
    const learning::PathInfo& path_b = alt == "A" ? q->best : q->alternative;
    const planner::LatticeGraph& graph = s.scenario->graph();
    world = &s.scenario->world();
    const planner::GraphTask& task = graph.tasks()[static_cast<std::size_t>(q->task)];
    PreparedQuery prepared;
    prepared.task = task.name;
    prepared.info = {{"task", task.name},
                     {"from", world->areas[static_cast<std::size_t>(task.from_area)].id},
                     {"to", world->areas[static_cast<std::size_t>(task.to_area)].id},
                     {"alternative", alt},
                     {"paths", {{"A", path_json(*s.problem, *s.scenario, path_a)}, {"B", path_json(*s.problem, *s.scenario, path_b)}}},
                     {"time_saving_s", q->time_saving_s},
                     {"image", renderer_ != nullptr}};
    if (iteration == 1) prepared.session_records.push_back(session_header_record(settings_for(p), p.seed, world->name));
    prepared.session_records.push_back(json{{"type", "query"},
                                            {"iteration", iteration},
                                            {"task", task.name},
                                            {"alternative", alt},
                                            {"best_hash", std::to_string(q->best.hash)},
                                            {"alternative_hash", std::to_string(q->alternative.hash)},
                                            {"evaluated", q->evaluated}}
                                           .dump());
    if (renderer_) rules = std::make_shared<const RuleSet>(s.scenario->rules());
    out = std::move(prepared);
  });

  // the image on the render thread, while the worker goes on with other participants
  if (out && renderer_) {
    // the participant reads the areas' display names; the query record keeps the ids
    const Task shown{world->find_area(out->info.at("from")), world->find_area(out->info.at("to"))};
    const std::string subtitle = "query " + std::to_string(answers.size() + 1) + ": " + world->task_display_name(shown);
    render_worker_->run([&] { out->image_png = renderer_->render_png(*world, *rules, out->info, subtitle); });
  }
  return out;
}

}  // namespace aplnav::study
