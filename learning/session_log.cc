// The JSON Lines session log and the session runner (see session_log.h).
#include "learning/session_log.h"

#include <unistd.h>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>

#include "learning/diagnostics.h"
#include "learning/random.h"
#include "worlds/errors.h"
#include "worlds/input_file.h"

namespace aplnav::learning {
namespace {

using nlohmann::json;

json vector_json(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

std::string hex(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, h);
  return buf;
}

json path_json(const Problem& problem, const PathInfo& p) {
  json roads = json::array();
  for (int k = 0; k < problem.dim() && k < static_cast<int>(p.phi.size()); ++k) {
    const ConstraintInfo& c = problem.constraints()[static_cast<std::size_t>(k)];
    if (c.penalty || p.phi[static_cast<std::size_t>(k)] <= 0) continue;
    if (std::find(roads.begin(), roads.end(), c.rule_id) == roads.end()) roads.push_back(c.rule_id);
  }
  return {{"time_s", p.time_s},
          {"phi", p.phi},
          {"violated", problem.violated_rules(p)},
          {"violated_constraints", problem.violated_constraints(p)},
          {"roads", roads},
          {"edges", p.edges},
          {"vertices", p.vertices},
          {"hash", hex(p.hash)}};
}

json prediction_json(const QueryPrediction& p) {
  return {{"p_alternative", p.p_alternative},
          {"volume", p.volume},
          {"info_gain_bits", p.info_gain_bits},
          {"near_tie", p.near_tie},
          {"exact_tie", p.exact_tie}};
}

json query_record(const Problem& problem, const Query& q) {
  json alt = path_json(problem, q.alternative);
  alt["weight"] = vector_json(q.alternative_weight.w);
  json stats = {{"lp_queries", q.stats.lp_queries}, {"path_searches", q.stats.path_searches},
                {"vertices_expanded", q.stats.vertices_expanded}};
  // the scoring policies' counters (logs of the other policies do not mention them)
  if (q.stats.scored > 0 || q.stats.exact_ties > 0) {
    stats["scored"] = q.stats.scored;
    stats["near_ties"] = q.stats.near_ties;
    stats["exact_ties"] = q.stats.exact_ties;
  }
  json record = {{"type", "query"},
          {"iteration", q.iteration},
          {"task", problem.task_name(q.task)},
          {"task_index", q.task},
          {"evaluated", q.evaluated},
          {"widened", q.widened},
          {"time_saving_s", q.time_saving_s},
          {"best", path_json(problem, q.best)},
          {"alternative", alt},
          {"stats", stats}};
  if (q.prediction) record["prediction"] = prediction_json(*q.prediction);
  return record;
}

json update_json(const PosteriorUpdate& u, const Posterior& posterior) {
  return {{"ess", u.ess},
          {"ess_min", u.ess_min},
          {"stages", u.stages},
          {"unique", u.unique},
          {"steps", u.sampler.steps},
          {"evaluations", u.sampler.evaluations},
          {"stuck", u.sampler.stuck},
          {"spread", posterior.spread()}};
}

json answer_record(const Problem& problem, const Query& q, Choice c, const AnswerOutcome& o, const Session& session) {
  json record = {{"type", "answer"},
                 {"iteration", q.iteration},
                 {"task", problem.task_name(q.task)},
                 {"choice", to_string(c)},
                 {"accepted", o.accepted},
                 {"inconsistent", o.inconsistent},
                 {"halfspace", {{"a", vector_json(o.halfspace.a)}, {"b", o.halfspace.b}}}};
  if (o.posterior && session.posterior()) record["posterior"] = update_json(*o.posterior, *session.posterior());
  return record;
}

// The first top-level key in which two records differ, for messages.
std::string first_difference(const json& logged, const json& now) {
  for (auto it = now.begin(); it != now.end(); ++it) {
    if (!logged.contains(it.key())) return "'" + it.key() + "' is missing in the log";
    if (logged[it.key()] != it.value()) return "'" + it.key() + "' differs";
  }
  for (auto it = logged.begin(); it != logged.end(); ++it) {
    if (!now.contains(it.key())) return "the log has an extra '" + it.key() + "'";
  }
  return "they differ";
}

std::string line_of(const std::string& path, std::size_t index) { return path + ":" + std::to_string(index + 1); }

}  // namespace

Choice StudyParticipantUser::choose(const Query& query, const Problem& problem) {
  throw InputError((log_path_.empty() ? std::string() : "session log " + log_path_ + ": ") + "iteration " +
                   std::to_string(query.iteration + 1) + " (task " + problem.task_name(query.task) +
                   "): the log holds no further answer of this study participant; a participant's session goes on "
                   "only in the study interface (aplnav serve), and `aplnav study export` writes it once it is over");
}

LogWriter::LogWriter(const std::string& path, bool sync) : path_(path), sync_(sync) {
  file_ = std::fopen(path.c_str(), "ab");
  if (!file_) throw InputError("session log " + path + ": cannot open for appending (does its folder exist?)");
}

LogWriter::~LogWriter() {
  if (file_) std::fclose(file_);
}

void LogWriter::write(const json& record) {
  const std::string line = record.dump() + "\n";
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fflush(file_) != 0)
    throw InputError("session log " + path_ + ": write failed (disk full?)");
  if (sync_) ::fsync(::fileno(file_));
}

namespace {

// The complete records of a log's text; *cut is where a last line without its newline starts (the text's
// size when there is none).
std::vector<json> parse_log_records(const std::string& text, const std::string& path, std::size_t* cut) {
  *cut = text.size();
  std::vector<json> records;
  std::size_t pos = 0;
  std::size_t line = 0;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) {
      // a record cut off by a crash
      *cut = pos;
      break;
    }
    const std::string_view content(text.data() + pos, end - pos);
    json record = json::parse(content, nullptr, false);
    if (record.is_discarded() || !record.is_object() || !record.contains("type") || !record["type"].is_string())
      throw InputError("session log " + line_of(path, line) + ": not a JSON object with a \"type\"; is this an aplnav session log?");
    records.push_back(std::move(record));
    pos = end + 1;
    ++line;
  }
  return records;
}

std::string read_text(const std::string& path) {
  reject_non_regular_file(path, "session log");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("session log " + path + ": cannot be read (missing file?)");
  std::stringstream buf;
  buf << in.rdbuf();
  return buf.str();
}

// The first record of a log, checked to be a session header of this format.
json log_header(const std::vector<json>& records, const std::string& path) {
  if (records.empty()) throw InputError("session log " + path + ": empty; it holds no session header");
  const json& h = records.front();
  if (h["type"] != "session" || h.value("format", "") != kLogFormat)
    throw InputError("session log " + line_of(path, 0) + ": not a session header of format " + kLogFormat);
  return h;
}

}  // namespace

std::vector<json> read_log(const std::string& path, bool repair) {
  const std::string text = read_text(path);
  std::size_t cut = 0;
  std::vector<json> records = parse_log_records(text, path, &cut);
  if (repair && cut < text.size()) std::filesystem::resize_file(path, cut);
  return records;
}

json read_log_header(const std::string& path) { return log_header(read_log(path, false), path); }

json metrics_json(const SpecMetrics& m) {
  // undefined values (the global ratio when not computed) as null, which reads back as it was written
  auto number = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  return {{"time_ratio_task", number(m.time_ratio_task)},
          {"time_ratio_global", number(m.time_ratio_global)},
          {"entropy_ratio", number(m.entropy_ratio)}};
}

json session_header(const Problem& problem, const SessionOptions& options, const User& user, const json& context) {
  json constraints = json::array();
  for (const ConstraintInfo& c : problem.constraints()) {
    constraints.push_back({{"id", c.id}, {"rule", c.rule_id}, {"kind", c.penalty ? "penalty" : "reward"},
                           {"lower", c.lower}, {"upper", c.upper}});
  }
  json tasks = json::array();
  for (int t = 0; t < problem.num_tasks(); ++t) tasks.push_back(problem.task_name(t));
  json header = {{"type", "session"},
                 {"format", kLogFormat},
                 {"policy", options.policy.name},
                 {"k", options.policy.k},
                 {"i_max", options.policy.i_max},
                 {"iterations", options.iterations},
                 {"sample", options.sample},
                 {"seed", options.seed},
                 {"constraints", constraints},
                 {"tasks", tasks},
                 {"user", user.describe()},
                 {"context", context}};
  // a choice between tasks other than the paper's rule, by name (logs of the default do not mention it;
  // a scoring policy's own maxscore is named too)
  const std::shared_ptr<const TaskChoice> choice = effective_task_choice(options);
  if (choice && choice->name() != MaxTimeSaving::kName) header["task_choice"] = choice->name();
  // the learner, unless it is the paper's feasible space, and the posterior policies' candidate count
  // when not the default
  if (options.learner.model != LearnerOptions().model) header["learner"] = learner_json(options.learner);
  if (options.policy.candidates != PolicyOptions().candidates) header["candidates"] = options.policy.candidates;
  // per-iteration diagnostics, when on (logs without them do not mention them)
  if (options.diagnostics > 0) header["diagnostics"] = {{"samples", options.diagnostics}};
  return header;
}

SessionOptions options_from_header(const json& header) {
  auto need = [&](const char* key) -> const json& {
    if (!header.contains(key)) throw InputError(std::string("session header: missing \"") + key + "\"");
    return header[key];
  };
  auto integer = [&](const char* key) {
    const json& v = need(key);
    if (!v.is_number_integer()) throw InputError(std::string("session header: \"") + key + "\" is not an integer");
    return v.get<int>();
  };
  SessionOptions o;
  const json& policy = need("policy");
  if (!policy.is_string()) throw InputError("session header: \"policy\" is not a string");
  o.policy.name = checked_policy_name(policy.get<std::string>());
  o.policy.k = integer("k");
  o.policy.i_max = integer("i_max");
  o.iterations = integer("iterations");
  o.sample = integer("sample");
  const json& seed = need("seed");
  if (!seed.is_number_unsigned()) throw InputError("session header: \"seed\" is not a non-negative integer");
  o.seed = seed.get<std::uint64_t>();
  if (header.contains("task_choice")) {
    if (!header["task_choice"].is_string()) throw InputError("session header: \"task_choice\" is not a string");
    o.task_choice = make_task_choice(header["task_choice"].get<std::string>());
  }
  if (header.contains("diagnostics")) {
    const json& d = header["diagnostics"];
    if (!d.is_object() || !d.contains("samples") || !d["samples"].is_number_integer() || d["samples"].get<int>() < 1) {
      throw InputError("session header: \"diagnostics\" must be {\"samples\": N} with N >= 1");
    }
    o.diagnostics = d["samples"].get<int>();
  }
  if (header.contains("learner")) o.learner = learner_from_json(header["learner"], "session header");
  if (header.contains("candidates")) o.policy.candidates = integer("candidates");
  return o;
}

SessionReport run_session(const Problem& problem, const SessionOptions& options, User& user, const json& context,
                          const RunOptions& run) {
  Session session(problem, options);
  const json header = session_header(problem, options, user, context);

  // the log: started, or read back to be replayed
  std::vector<json> replay;
  std::unique_ptr<LogWriter> log;
  if (run.resume) {
    replay = read_log(run.log_path, true);
    if (replay.empty()) throw InputError("session log " + run.log_path + ": empty; nothing to resume");
    if (replay.front() != header)
      throw InputError("session log " + line_of(run.log_path, 0) + ": the header does not fit this session (" +
                       first_difference(replay.front(), header) + ")");
    log = std::make_unique<LogWriter>(run.log_path, run.sync);
  } else if (!run.log_path.empty()) {
    std::error_code ec;
    if (std::filesystem::exists(run.log_path, ec) && std::filesystem::file_size(run.log_path, ec) > 0)
      throw InputError("session log " + run.log_path + ": exists already; resume it with --resume or choose another file");
    log = std::make_unique<LogWriter>(run.log_path, run.sync);
    log->write(header);
  }
  std::size_t next = 1;  // the next logged record to replay

  auto check = [&](const json& now, const char* what) {
    const json& logged = replay[next];
    if (logged != now)
      throw InputError("session log " + line_of(run.log_path, next) + ": the recomputed " + what +
                       " differs from the logged one (" + first_difference(logged, now) +
                       "); the log was written with other inputs or another version");
    ++next;
  };

  // The user's own best paths per task, the reference of regret (per iteration and in the final
  // record); computed once, only for simulated users with hidden weights that fit.
  const planner::Weights* w_star = user.hidden_weights();
  const bool known = w_star && w_star->size() == problem.dim();
  bool reference_exact = false;
  std::shared_ptr<const std::vector<PathInfo>> best;
  if (user.simulated() && known)
    best = std::make_shared<const std::vector<PathInfo>>(user_best_paths(user, problem, options.jobs, &reference_exact));

  // the per-iteration diagnostics, with the regret under the user's own cost when known
  std::optional<DiagnosticsProbe> probe;
  if (options.diagnostics > 0) {
    DiagnosticsProbe::RegretFn regret;
    if (best) {
      regret = [best, &user, &problem](const std::vector<PathInfo>& paths) {
        return user_cost_excess(user, problem, paths, *best);
      };
    }
    probe.emplace(problem, regret, options.diagnostics, options.jobs);
  }
  auto diagnose = [&](const Query& q) {
    const Diagnostics d = probe->measure(session, q.evaluated, derive_seed(options.seed, 0x5ead0000ULL + q.iteration));
    json record = diagnostics_json(d);
    record["type"] = "diagnostics";
    return std::make_pair(d, record);
  };
  std::vector<Diagnostics> diagnostics;

  // the iterations
  std::vector<int> inconsistent_iterations;
  while (!session.done()) {
    std::optional<Query> q = session.next_query();
    if (!q) break;
    const json qrec = query_record(problem, *q);
    const bool replayed_query = next < replay.size();
    if (replayed_query) check(qrec, "query");
    else if (log) log->write(qrec);

    Choice choice = Choice::kBest;
    if (next < replay.size()) {
      // a logged answer
      const json& logged = replay[next];
      if (logged["type"] != "answer" || !logged.contains("choice") || !logged["choice"].is_string())
        throw InputError("session log " + line_of(run.log_path, next) + ": expected the answer to iteration " +
                         std::to_string(q->iteration + 1));
      const Choice was = logged["choice"] == "alternative" ? Choice::kAlternative : Choice::kBest;
      choice = user.simulated() ? user.choose(*q, problem) : was;
      if (choice != was)
        throw InputError("session log " + line_of(run.log_path, next) + ": the simulated user answers '" +
                         to_string(choice) + "' where the log says '" + to_string(was) + "'");
      const AnswerOutcome outcome = session.answer(choice);
      if (outcome.inconsistent) inconsistent_iterations.push_back(q->iteration);
      check(answer_record(problem, *q, choice, outcome, session), "answer");
      if (probe) {
        auto [d, record] = diagnose(*q);
        diagnostics.push_back(d);
        if (next < replay.size()) check(record, "diagnostics");
        else if (log) log->write(record);
      }
    } else {
      // ask
      if (run.on_query) run.on_query(*q);
      choice = user.choose(*q, problem);
      const AnswerOutcome outcome = session.answer(choice);
      if (outcome.inconsistent) inconsistent_iterations.push_back(q->iteration);
      if (log) log->write(answer_record(problem, *q, choice, outcome, session));
      if (probe) {
        auto [d, record] = diagnose(*q);
        diagnostics.push_back(d);
        if (log) log->write(record);
      }
    }
  }

  // the final specification and its evaluation
  SessionReport report;
  report.diagnostics = std::move(diagnostics);
  report.iterations = session.iteration();
  report.converged = session.converged();
  report.accepted = session.accepted();
  report.inconsistent = session.inconsistent();
  report.inconsistent_iterations = inconsistent_iterations;
  report.alpha_all = session.alpha_all();
  report.alpha_tasks = session.alpha_tasks();
  for (const TaskState& t : session.tasks()) report.tasks_asked += t.times_asked > 0;
  report.w_final = session.final_weights();
  json final_record = {{"type", "final"},
                       {"iterations", report.iterations},
                       {"converged", report.converged},
                       {"accepted", report.accepted},
                       {"inconsistent_answers", report.inconsistent},
                       {"inconsistent_iterations", inconsistent_iterations},
                       {"alpha_all", report.alpha_all},
                       {"alpha_tasks", report.alpha_tasks},
                       {"tasks_asked", report.tasks_asked},
                       {"w_final", vector_json(report.w_final)}};
  // the bayes learner's posterior as it ended
  if (const Posterior* post = session.posterior()) {
    const BayesFinal fin = session.bayes_final();
    json p = {{"final_rule", to_string(options.learner.final_rule)},
              {"mean", vector_json(post->mean())},
              {"sd", vector_json(post->sd())},
              {"spread", post->spread()},
              {"answers", static_cast<int>(post->answers().size())}};
    if (fin.best_sample >= 0) {
      p["best_sample"] = vector_json(post->sample(fin.best_sample));
      p["answers_kept"] = fin.answers_kept;
    }
    final_record["posterior"] = p;
  }
  // the no-learning baseline: the final rule of the same session with zero answers
  report.w_no_learning = run.metrics && run.known_metrics && run.known_metrics->w_no_learning
                             ? *run.known_metrics->w_no_learning
                             : Session(problem, options).final_weights();
  final_record["w_no_learning"] = vector_json(report.w_no_learning);
  // the w*-optimal specification is a specification only where w* is in the learner's units (sim,
  // noisy); a rule-level user's w* prices violations, not edges
  const bool w_star_spec = known && user.linear_cost();
  if (run.metrics) {
    if (run.known_metrics) {
      report.initial = run.known_metrics->initial;
      report.no_learning = run.known_metrics->no_learning;
      report.final_spec = run.known_metrics->final_spec;
    } else {
      report.initial = problem.metrics(session.initial_weights());
      report.no_learning = problem.metrics(report.w_no_learning);
      report.final_spec = problem.metrics(report.w_final);
    }
    final_record["metrics"] = {{"initial", metrics_json(report.initial)},
                               {"no_learning", metrics_json(report.no_learning)},
                               {"final", metrics_json(report.final_spec)}};
    if (w_star_spec) {
      report.has_w_star_metrics = true;
      report.w_star = problem.metrics(*w_star);
      final_record["metrics"]["w_star"] = metrics_json(report.w_star);
    }
  }
  if (best) {
    // against the user's own best paths, under the user's own cost
    const bool exact = reference_exact;
    const std::vector<PathInfo> final_paths = all_optimal_paths(problem, report.w_final, options.jobs);
    const std::vector<PathInfo> none_paths = all_optimal_paths(problem, report.w_no_learning, options.jobs);
    std::vector<PathInfo> initial_paths;
    for (const TaskState& t : session.tasks()) initial_paths.push_back(t.shown.front());
    report.has_hidden = true;
    report.hidden_excess_initial = user_cost_excess(user, problem, initial_paths, *best);
    report.hidden_excess_no_learning = user_cost_excess(user, problem, none_paths, *best);
    report.hidden_excess_final = user_cost_excess(user, problem, final_paths, *best);
    report.hidden_reference_exact = exact;
    report.hidden_outside_bounds = outside_bounds(*w_star, problem).total();
    json hidden = {{"cost_excess_initial", report.hidden_excess_initial},
                   {"cost_excess_no_learning", report.hidden_excess_no_learning},
                   {"cost_excess_final", report.hidden_excess_final}};
    // w* in F means something only where w* is in the learner's units (sim, noisy)
    if (user.linear_cost()) {
      report.hidden_in_final_space = session.space().contains(*w_star);
      hidden["w_star_in_final_space"] = report.hidden_in_final_space;
    }
    // written only where they are not the linear users' (exact reference, w* inside the bounds), so
    // that those logs stay as they were
    if (!exact) hidden["reference"] = "best of candidates (an upper bound on the optimum)";
    if (report.hidden_outside_bounds > 0 || !user.linear_cost()) {
      const OutsideBounds out = outside_bounds(*w_star, problem);
      hidden["w_star_outside_bounds"] = {{"below_lower", out.below_lower}, {"above_upper", out.above_upper},
                                         {"of", problem.dim()}};
    }
    final_record["hidden"] = hidden;
  }
  if (next < replay.size()) check(final_record, "final record");
  else if (log) log->write(final_record);
  if (next < replay.size())
    throw InputError("session log " + line_of(run.log_path, next) + ": records after the end of the session");
  report.final_record = std::move(final_record);
  return report;
}

const nlohmann::json* SessionLog::final_record() const {
  const json* out = nullptr;
  for (const json& r : records) {
    if (r.value("type", std::string()) == "final") out = &r;
  }
  return out;
}

int SessionLog::queries() const {
  int n = 0;
  for (const json& r : records) n += r.value("type", std::string()) == "query";
  return n;
}

std::pair<const json*, std::size_t> SessionLog::query(int iteration) const {
  // logged 0-based
  for (std::size_t i = 0; i < records.size(); ++i) {
    const json& r = records[i];
    if (r.value("type", std::string()) == "query" && r.contains("iteration") && r["iteration"].is_number_integer() &&
        r["iteration"].get<long long>() == iteration - 1) {
      return {&r, i + 1};
    }
  }
  const int n = queries();
  throw InputError("--iteration " + std::to_string(iteration) + ": session log " + path + " has " +
                   (n == 0 ? std::string("no queries") : "queries 1.." + std::to_string(n)));
}

SessionLog read_session_log(const std::string& path) { return parse_session_log(read_text(path), path); }

SessionLog parse_session_log(const std::string& text, const std::string& path) {
  SessionLog log;
  log.path = path;
  std::size_t cut = 0;
  log.records = parse_log_records(text, path, &cut);
  const json header = log_header(log.records, path);
  const std::string where = "session log " + line_of(path, 0);
  // one session a log, ending with its final record: a second header or records after the final one are
  // logs joined or appended to by mistake, which would otherwise be read as one session
  std::optional<std::size_t> final_at;
  for (std::size_t k = 1; k < log.records.size(); ++k) {
    const std::string type = log.records[k].value("type", std::string());
    if (type == "session") {
      throw InputError("session log " + line_of(path, k) + ": a second session header; a log holds one session "
                       "(were two logs joined?)");
    }
    if (final_at) {
      throw InputError("session log " + line_of(path, k) + ": a \"" + type + "\" record after the final record of line " +
                       std::to_string(*final_at + 1) + "; the session ended there");
    }
    if (type == "final") final_at = k;
  }
  log.options = options_from_header(header);
  log.user = header.value("user", json::object());

  // the constraints and tasks the session had
  const auto constraints = header.find("constraints");
  if (constraints == header.end() || !constraints->is_array()) throw InputError(where + ": the header lists no constraints");
  for (const json& c : *constraints) {
    if (!c.is_object() || !c.contains("id") || !c["id"].is_string()) {
      throw InputError(where + ": a constraint of the header has no id");
    }
    log.constraint_ids.push_back(c["id"].get<std::string>());
  }
  if (header.contains("tasks") && header["tasks"].is_array()) {
    for (const json& t : header["tasks"]) {
      if (!t.is_string()) throw InputError(where + ": a task of the header is not a name");
      log.tasks.push_back(t.get<std::string>());
    }
  }
  log.context = SessionContext::from_json(header.value("context", json::object()), where);
  return log;
}

planner::Scenario session_scenario(const SessionLog& log, const planner::ScenarioOptions& options) {
  // what the header names (a world moved away since, a map changed) is reported as the log's
  std::optional<planner::Scenario> loaded;
  try {
    loaded.emplace(planner::Scenario::load(options));
  } catch (const InputError& e) {
    throw InputError("session log " + line_of(log.path, 0) + ": rebuilding the session's world and rules: " + e.what());
  }
  planner::Scenario scenario = std::move(*loaded);
  const planner::ConstraintSet& c = scenario.constraints();
  bool same = static_cast<int>(log.constraint_ids.size()) == c.size();
  for (int k = 0; same && k < c.size(); ++k) same = log.constraint_ids[static_cast<std::size_t>(k)] == c[k].id;
  if (!same) {
    throw InputError("session log " + line_of(log.path, 0) + ": the world, rules and lattice of the header's context "
                     "give other constraints than the header lists (was the world changed since the session, or "
                     "the lattice given another way?)");
  }
  return scenario;
}

planner::ScenarioOptions session_scenario_options(const SessionLog& log) {
  planner::ScenarioOptions o = log.context.scenario_options();
  o.rules_path = log.path + " (rules of the session)";
  return o;
}

planner::Scenario session_scenario(const SessionLog& log) { return session_scenario(log, session_scenario_options(log)); }

namespace {

double number_or_nan(const json& j) { return j.is_number() ? j.get<double>() : std::numeric_limits<double>::quiet_NaN(); }

SpecMetrics metrics_from_json(const json& j) {
  SpecMetrics m;
  m.time_ratio_task = number_or_nan(j.value("time_ratio_task", json()));
  m.time_ratio_global = number_or_nan(j.value("time_ratio_global", json()));
  m.entropy_ratio = number_or_nan(j.value("entropy_ratio", json()));
  return m;
}

planner::Weights weights_from_json(const json& j) {
  planner::Weights w(static_cast<Eigen::Index>(j.size()));
  for (std::size_t k = 0; k < j.size(); ++k) w[static_cast<Eigen::Index>(k)] = j[k].get<double>();
  return w;
}

}  // namespace

SessionReport report_from_log(const SessionLog& log) {
  const json* f = log.final_record();
  if (!f) throw InputError("session log " + log.path + ": has no final record: the session did not finish");
  SessionReport r;
  try {
    r.iterations = f->at("iterations").get<int>();
    r.converged = f->at("converged").get<bool>();
    r.accepted = f->at("accepted").get<int>();
    r.inconsistent = f->at("inconsistent_answers").get<int>();
    r.inconsistent_iterations = f->at("inconsistent_iterations").get<std::vector<int>>();
    r.alpha_all = f->at("alpha_all").get<double>();
    r.alpha_tasks = f->at("alpha_tasks").get<double>();
    r.tasks_asked = f->at("tasks_asked").get<int>();
    r.w_final = weights_from_json(f->at("w_final"));
    if (f->contains("w_no_learning")) r.w_no_learning = weights_from_json(f->at("w_no_learning"));
    if (f->contains("metrics")) {
      const json& m = f->at("metrics");
      r.initial = metrics_from_json(m.value("initial", json::object()));
      r.no_learning = metrics_from_json(m.value("no_learning", json::object()));
      r.final_spec = metrics_from_json(m.value("final", json::object()));
      if (m.contains("w_star")) {
        r.has_w_star_metrics = true;
        r.w_star = metrics_from_json(m.at("w_star"));
      }
    }
    if (f->contains("hidden")) {
      const json& h = f->at("hidden");
      r.has_hidden = true;
      r.hidden_excess_initial = h.at("cost_excess_initial").get<double>();
      r.hidden_excess_no_learning = number_or_nan(h.value("cost_excess_no_learning", json()));
      r.hidden_excess_final = h.at("cost_excess_final").get<double>();
      // w* in F only for the linear users; how the reference was found and w* outside the bounds only
      // where they are not the linear users' defaults (see run_session)
      r.hidden_in_final_space = h.value("w_star_in_final_space", false);
      r.hidden_reference_exact = !h.contains("reference");
      if (h.contains("w_star_outside_bounds")) {
        const json& o = h.at("w_star_outside_bounds");
        r.hidden_outside_bounds = o.at("below_lower").get<int>() + o.at("above_upper").get<int>();
      }
    }
    for (const json& rec : log.records) {
      if (rec.value("type", std::string()) != "diagnostics") continue;
      Diagnostics d;
      d.iteration = rec.at("iteration").get<int>();
      d.regret = number_or_nan(rec.at("regret"));
      d.time_ratio_task = rec.at("time_ratio_task").get<double>();
      d.alpha_all = rec.at("alpha_all").get<double>();
      d.width = rec.at("width").get<double>();
      d.distinct_paths = rec.at("distinct_paths").get<double>();
      r.diagnostics.push_back(d);
    }
  } catch (const json::exception& e) {
    throw InputError("session log " + log.path + ": the final or a diagnostics record lacks a field (" + e.what() + ")");
  }
  r.final_record = *f;
  return r;
}

planner::Weights final_weights(const SessionLog& log, const planner::Scenario& scenario) {
  // the last final record's w_final
  const json* final_record = log.final_record();
  if (!final_record) {
    throw InputError("session log " + log.path + ": has no final record: the session did not finish; finish it with "
                     "`aplnav learn --resume " + log.path + "` first");
  }
  const auto w = final_record->find("w_final");
  if (w == final_record->end() || !w->is_array() || w->size() != log.constraint_ids.size()) {
    throw InputError("session log " + log.path + ": the final record's w_final does not hold one weight per constraint (" +
                     std::to_string(log.constraint_ids.size()) + ")");
  }

  // matched by constraint id, within the bounds of this scenario's graph
  const planner::ConstraintSet& c = scenario.constraints();
  if (static_cast<int>(log.constraint_ids.size()) != c.size()) {
    throw InputError("session log " + log.path + " was learned on " + std::to_string(log.constraint_ids.size()) +
                     " constraints, these rules give " + std::to_string(c.size()) +
                     "; use the rules and lattice of that session");
  }
  planner::Weights out(c.size());
  for (int k = 0; k < c.size(); ++k) {
    const auto at = std::find(log.constraint_ids.begin(), log.constraint_ids.end(), c[k].id);
    if (at == log.constraint_ids.end()) {
      throw InputError("session log " + log.path + " has no weight for constraint '" + c[k].id +
                       "'; use the rules of that session");
    }
    const json& v = (*w)[static_cast<std::size_t>(at - log.constraint_ids.begin())];
    if (!v.is_number()) throw InputError("session log " + log.path + ": w_final of '" + c[k].id + "' is not a number");
    const double x = v.get<double>();
    const double slack = 1e-9 * std::max(1.0, std::abs(c[k].upper - c[k].lower));
    if (!std::isfinite(x) || x < c[k].lower - slack || x > c[k].upper + slack) {
      throw InputError("session log " + log.path + ": w_final of '" + c[k].id + "' (" + std::to_string(x) +
                       ") lies outside its bounds [" + std::to_string(c[k].lower) + ", " + std::to_string(c[k].upper) +
                       "] on this graph; use the lattice of that session");
    }
    out[k] = x;
  }
  return out;
}

}  // namespace aplnav::learning
