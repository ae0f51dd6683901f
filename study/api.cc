// The study interface's routes without a transport: authentication, phases, limits and the
// engines (study/api.h).
#include "study/api.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <regex>

#include "render/map_drawing.h"
#include "study/flow.h"
#include "worlds/errors.h"
#include "worlds/image_io.h"
#include "worlds/rules.h"

namespace aplnav::study {
namespace {

using nlohmann::json;

// An error with its status, thrown inside a route and answered as {"error": message}.
struct ApiError {
  int status;
  std::string message;
};

// A JSON reply that no cache keeps. Text that is not UTF-8 (an error message quoting a malformed
// body) is written with U+FFFD in its place rather than failing the reply.
ApiReply json_reply(int status, const json& body) {
  ApiReply r;
  r.status = status;
  r.body = body.dump(-1, ' ', false, json::error_handler_t::replace);
  r.cache_control = "no-store";
  return r;
}

// Runs a route, answering its errors as JSON: ApiError with its status, bad input 400, anything else
// 500.
template <class F>
ApiReply guarded(F&& route) {
  try {
    return route();
  } catch (const ApiError& e) {
    return json_reply(e.status, {{"error", e.message}});
  } catch (const InputError& e) {
    return json_reply(400, {{"error", e.what()}});
  } catch (const std::exception& e) {
    return json_reply(500, {{"error", std::string("internal error: ") + e.what()}});
  }
}

// 128 random bits as hex: a participant's bearer token (unpredictable on purpose, unlike study seeds).
std::string new_token() {
  std::random_device rd;
  std::string out;
  char buf[9];
  for (int i = 0; i < 4; ++i) {
    std::snprintf(buf, sizeof(buf), "%08x", static_cast<unsigned>(rd()));
    out += buf;
  }
  return out;
}

// The occupancy grid as a grey PNG, top row first: free white, obstacles dark, unknown grey.
std::string map_png(const World& world) {
  const OccupancyGrid& g = world.grid;
  std::vector<std::uint8_t> pixels(static_cast<std::size_t>(g.width()) * g.height());
  for (int iy = 0; iy < g.height(); ++iy) {
    for (int ix = 0; ix < g.width(); ++ix) {
      const int v = g.at(ix, iy);
      const std::uint8_t grey = v == 0 ? 255 : v < 0 ? 160 : 40;
      pixels[static_cast<std::size_t>(g.height() - 1 - iy) * g.width() + ix] = grey;
    }
  }
  // libpng writes to files: go through a private temporary one
  char path[] = "/tmp/aplnav-map-XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) throw InputError("cannot create a temporary file for the map image in /tmp (is it writable?)");
  close(fd);
  write_png(path, g.width(), g.height(), 1, pixels);
  std::ifstream in(path, std::ios::binary);
  std::string png((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::filesystem::remove(path);
  APLNAV_DEMAND(!png.empty());
  return png;
}

// A colour of the pictures as CSS writes it, "#rrggbb".
std::string css_colour(const render::Rgba& c) {
  const auto byte = [](float v) { return static_cast<unsigned>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); };
  char buf[8];
  std::snprintf(buf, sizeof(buf), "#%02x%02x%02x", byte(c.r), byte(c.g), byte(c.b));
  return buf;
}

json point_json(const Vec2& p) { return json::array({p.x(), p.y()}); }

json world_json(const World& world, const std::string& condition, const std::string& map_url,
                const ApiOptions& options, PreviewEngine* preview) {
  // the areas and tasks
  json areas = json::array();
  for (const Area& a : world.areas) {
    json poly = json::array();
    for (const Vec2& p : a.polygon.points) poly.push_back(point_json(p));
    areas.push_back({{"id", a.id}, {"name", a.display_name()}, {"kind", to_string(a.kind)}, {"polygon", poly}, {"poi", point_json(a.poi)},
                     {"endpoint", a.endpoint}, {"impassable", a.impassable}});
  }
  // tasks by id ("from->to", as logs and exports name them) and what a participant reads for each
  json tasks = json::array();
  json task_names = json::object();
  for (const Task& t : world.tasks) {
    tasks.push_back(world.task_name(t));
    task_names[world.task_name(t)] = world.task_display_name(t);
  }
  json preview_tasks = json::array();
  if (preview) {
    for (const std::string& t : preview->preview_tasks(condition)) preview_tasks.push_back(t);
  }

  // the map's extent, the rule kinds, the scales, limits and questionnaires
  const OccupancyGrid& g = world.grid;
  return {{"name", world.name},
          {"map_url", map_url},
          {"origin", point_json(g.origin())},
          {"yaw_rad", g.yaw()},
          {"width_m", g.width_m()},
          {"height_m", g.height_m()},
          {"resolution_m", g.resolution()},
          {"areas", areas},
          {"tasks", tasks},
          {"task_names", task_names},
          {"preview_tasks", preview_tasks},
          {"preview_available", preview != nullptr},
          {"rule_kinds", rule_kinds_json()},
          {"iterations", options.iterations},
          {"rating", {{"min", kRatingMin}, {"max", kRatingMax}}},
          {"limits", {{"max_rules", kMaxRules}, {"max_polygon_points", kMaxPolygonPoints},
                      {"max_reason_chars", kReasonMaxChars}, {"max_body_bytes", options.max_body_bytes}}},
          {"questionnaires", questionnaires_json()},
          {"consent", {{"version", consent_version(options.consent_text)}, {"text", options.consent_text}}}};
}

// At most `n` bytes of a name a client sent, for an error message.
std::string quoted_name(const std::string& name, std::size_t n = 40) {
  return "'" + (name.size() > n ? name.substr(0, n) + "..." : name) + "'";
}

// The integer `body[key]` within [min, max].
// @throws ApiError 400 naming the field and its range when it is missing, not an integer or outside.
long long read_integer(const json& body, const char* key, long long min, long long max, const std::string& what) {
  if (!body.contains(key) || !integer_within(body[key], min, max)) {
    throw ApiError{400, std::string(key) + " " + what + " must be an integer from " + std::to_string(min) + " to " +
                            std::to_string(max)};
  }
  return body[key].get<long long>();
}

// What the page is shown of a stored query: the task, both paths as drawn, timed and with the rules
// they break, whether there is an image, the iteration. Never which path is the learner's alternative,
// nor anything else of the learner (time saving), which the stored query keeps for the server
// alone: the page shows both paths alike, so the client must not know more than the page.
json client_query(const json& info) {
  json out = json::object();
  for (const char* key : {"iteration", "task", "from", "to", "image"}) {
    if (info.contains(key)) out[key] = info[key];
  }
  if (info.contains("paths") && info["paths"].is_object()) {
    json paths = json::object();
    for (const char* label : {"A", "B"}) {
      if (!info["paths"].contains(label)) continue;
      const json& path = info["paths"][label];
      json shown = json::object();
      for (const char* key : {"time_s", "violated", "violations", "points"}) {
        if (path.contains(key)) shown[key] = path[key];
      }
      paths[label] = std::move(shown);
    }
    out["paths"] = std::move(paths);
  }
  return out;
}

// The participant's phase must be `phase`.
// @throws ApiError 409 naming both phases.
void require_phase(const ParticipantRecord& p, Phase phase) {
  if (phase_from_string(p.phase) != phase) {
    throw ApiError{409, std::string("this step belongs to the ") + to_string(phase) + " phase; participant " + p.code +
                            " is in the " + p.phase + " phase"};
  }
}

// The answer in `body` to the open query `current` of participant `p`.
// @throws ApiError 409 for another query, 400 for a bad choice, rating or reason.
AnswerRecord read_answer(const json& body, const ParticipantRecord& p, const QueryRecord& current, int iterations) {
  // the query answered: a number of the budget's range, then the open one
  const long long iteration = read_integer(body, "iteration", 1, iterations, "(the number of the query answered)");
  if (iteration != current.iteration) {
    throw ApiError{409, "query " + std::to_string(iteration) + " is not the open one; the open query is " +
                            std::to_string(current.iteration)};
  }

  // the choice and both ratings
  if (!body.contains("choice") || (body["choice"] != "A" && body["choice"] != "B")) {
    throw ApiError{400, "choice must be \"A\" or \"B\""};
  }
  AnswerRecord a;
  a.participant_id = p.id;
  a.iteration = current.iteration;
  a.choice = body["choice"];
  a.rating_a = static_cast<int>(read_integer(body, "rating_a", kRatingMin, kRatingMax, "(acceptability)"));
  a.rating_b = static_cast<int>(read_integer(body, "rating_b", kRatingMin, kRatingMax, "(acceptability)"));

  // the reason, in the iterations that ask for one only
  if (body.contains("reason")) {
    if (!body["reason"].is_string()) throw ApiError{400, "reason must be text"};
    a.reason = body["reason"];
  }
  if (const auto bad = control_character(a.reason)) {
    throw ApiError{400, "reason holds a control character (byte " + std::to_string(*bad) +
                            "); only text, tabs and line breaks are kept"};
  }
  if (a.reason.size() > kReasonMaxChars) {
    throw ApiError{400, "reason is " + std::to_string(a.reason.size()) + " characters; at most " +
                            std::to_string(kReasonMaxChars)};
  }
  const bool asked = reason_asked(a.iteration);
  if (asked && a.reason.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw ApiError{400, "please give a reason for your choice in this iteration"};
  }
  if (!asked && !a.reason.empty()) {
    throw ApiError{400, "no reason is asked in iteration " + std::to_string(a.iteration)};
  }
  return a;
}

}  // namespace

json ApiReply::json() const {
  if (content_type != "application/json") return nullptr;
  return nlohmann::json::parse(body, nullptr, false);
}

std::string load_consent_text(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw InputError(path + ": consent text not found");
  if (!std::filesystem::is_regular_file(status)) {
    throw InputError(path + ": the consent text is not a regular file (a folder, a device or a pipe)");
  }
  if (std::filesystem::file_size(path, ec) > 64u * 1024) throw InputError(path + ": a consent text of more than 64 KiB");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the consent text (unreadable)");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    (void)json(text).dump();  // nlohmann's strict UTF-8 check, as the page's JSON will need it
  } catch (const json::exception&) {
    throw InputError(path + ": the consent text is not UTF-8");
  }
  // without trailing white space (an editor's last newline does not make a new version)
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  if (text.empty()) throw InputError(path + ": the consent text is empty");
  return text;
}

std::set<std::string> load_participant_list(const std::string& path) {
  // a regular file of a sane size (not a device or a pipe read until memory runs out)
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw InputError(path + ": participant list not found");
  if (!std::filesystem::is_regular_file(status)) {
    throw InputError(path + ": the participant list is not a regular file (a folder, a device or a pipe)");
  }
  if (std::filesystem::file_size(path, ec) > (16u << 20)) {
    throw InputError(path + ": a participant list of more than 16 MiB; give one id a line");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the participant list (unreadable)");
  static const std::regex code_pattern("[A-Z0-9_-]{1,32}");
  std::set<std::string> ids;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::size_t hash = line.find('#');
    const std::string id = normalised_participant_id(hash == std::string::npos ? line : line.substr(0, hash));
    if (id.empty()) continue;
    const std::string at = path + ":" + std::to_string(number) + ": ";
    if (!std::regex_match(id, code_pattern)) {
      throw InputError(at + "participant id '" + id + "' must be 1 to 32 letters, digits, '_' or '-' (one id a line)");
    }
    if (!ids.insert(id).second) throw InputError(at + "participant id " + id + " is listed twice");
  }
  if (ids.empty()) throw InputError(path + ": the participant list holds no id (one id a line, '#' starts a comment)");
  return ids;
}

std::string random_token() { return new_token(); }

std::string normalised_participant_id(const std::string& id) {
  // without the spaces, tabs and line breaks around it, letters in upper case
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  std::size_t b = 0, e = id.size();
  while (b < e && space(id[b])) ++b;
  while (e > b && space(id[e - 1])) --e;
  std::string out = id.substr(b, e - b);
  for (char& c : out) {
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  }
  return out;
}

json rule_kinds_json() {
  json out = json::array();
  for (const RuleKind& k : rule_kinds()) {
    json factor = nullptr;
    if (k.speed_factor) {
      factor = {{"default", kDefaultSpeedFactor},
                {"min", kSpeedFactorMin},
                {"min_exclusive", kSpeedFactorMinExclusive},
                {"max_exclusive", kSpeedFactorMaxExclusive}};
    }
    out.push_back({{"type", k.name},
                   {"label", k.label},
                   {"direction", k.road},
                   {"both_ways", k.both_ways},
                   {"factor", factor},
                   {"colour", css_colour(render::rule_color(k.type))}});
  }
  return out;
}

ConditionWorlds::ConditionWorlds(const World& world) : worlds_{&world} {}

ConditionWorlds::ConditionWorlds(std::vector<const World*> worlds, std::map<std::string, int> index)
    : worlds_(std::move(worlds)), index_(std::move(index)) {
  APLNAV_DEMAND(!worlds_.empty());
  for (const auto& [condition, i] : index_) APLNAV_DEMAND(i >= 0 && i < static_cast<int>(worlds_.size()));
}

int ConditionWorlds::index_of(const std::string& condition) const {
  const auto it = index_.find(condition.empty() ? "default" : condition);
  return it == index_.end() ? 0 : it->second;
}

StudyApi::StudyApi(ConditionWorlds worlds, StudyDb& db, InteractionEngine* interaction, PreviewEngine* preview,
                   ApiOptions options)
    : worlds_(std::move(worlds)), db_(db), interaction_(interaction), preview_(preview), options_(options) {
  // the options
  if (options_.iterations < 1 || options_.iterations > 20) {
    throw InputError("--iterations is " + std::to_string(options_.iterations) + "; the study allows 1 to 20");
  }
  if (options_.max_body_bytes < 1024) throw InputError("the request size limit must be at least 1024 bytes");

  if (options_.consent_text.empty()) throw InputError("the consent text is empty");

  // the design: one condition from the options unless there are conditions; each kept in the
  // database, and every participant's condition one of them
  if (options_.design.conditions.empty()) {
    StudyCondition c;
    c.iterations = options_.iterations;
    const bool show_sus_score = options_.design.show_sus_score;
    options_.design = single_condition_design(c);
    options_.design.show_sus_score = show_sus_score;
  } else {
    options_.iterations = 1;
    for (const StudyCondition& c : options_.design.conditions) options_.iterations = std::max(options_.iterations, c.iterations);
  }
  const std::string design_name = options_.design.source.empty() ? "the server's flags" : options_.design.source;
  for (const StudyCondition& c : options_.design.conditions) {
    if (c.iterations < 1 || c.iterations > 20) {
      throw InputError(design_name + ": condition '" + c.name + "' has " + std::to_string(c.iterations) +
                       " iterations; the study allows 1 to 20");
    }
    db_.define_condition(c.name, c.settings_json());
  }
  for (const ParticipantRecord& p : db_.participants()) {
    const std::string name = p.condition.empty() ? "default" : p.condition;
    if (!options_.design.find(name)) {
      throw InputError(db_.path() + ": participant " + p.code + " is in condition '" + name + "', which " +
                       design_name + " does not name; serve this database with the design its study began with, "
                       "or give --db a new file");
    }
  }

  // what every participant gets alike, made once; the consent text kept under its version
  consent_version_ = db_.store_consent_text(options_.consent_text);
  for (const World* w : worlds_.all()) map_png_.push_back(map_png(*w));
  // the page's view of each condition's world; before registration the default (first) condition's
  for (const StudyCondition& c : options_.design.conditions) {
    const int k = worlds_.index_of(c.name);
    const std::string map_url = "/api/world/" + std::to_string(k) + "/map.png";
    const World& world = *worlds_.all()[static_cast<std::size_t>(k)];
    world_json_[c.name] = world_json(world, c.name, map_url, options_, preview_).dump();
  }
  default_condition_ = options_.design.conditions.front().name;
}

// --- helpers

void StudyApi::authenticate_admin(const ApiRequest& request) const {
  if (options_.admin_token.empty()) throw ApiError{404, "this server has no experimenter view"};
  // compared in constant time: the token is the experimenter's secret
  const std::string& want = options_.admin_token;
  unsigned diff = request.token.size() == want.size() ? 0u : 1u;
  for (std::size_t i = 0; i < want.size(); ++i) {
    diff |= static_cast<unsigned char>(want[i]) ^ static_cast<unsigned char>(i < request.token.size() ? request.token[i] : 0);
  }
  if (request.token.empty()) {
    throw ApiError{401, "missing experimenter token: send 'Authorization: Bearer <token>' (aplnav serve prints it)"};
  }
  if (diff != 0) throw ApiError{401, "wrong experimenter token"};
}

const StudyCondition& StudyApi::condition_of(const ParticipantRecord& p) const {
  const StudyCondition* c = options_.design.find(p.condition.empty() ? "default" : p.condition);
  if (!c) throw ApiError{500, "participant " + p.code + " is in condition '" + p.condition + "', which the design does not name"};
  return *c;
}

ParticipantRecord StudyApi::authenticate(const ApiRequest& request) {
  static const std::regex token_pattern("[0-9a-f]{32}");
  if (!std::regex_match(request.token, token_pattern)) {
    throw ApiError{401, "missing participant token: send 'Authorization: Bearer <token>'"};
  }
  auto p = db_.participant_by_token(request.token);
  if (!p) throw ApiError{401, "unknown participant token"};
  return *p;
}

json StudyApi::parse_body(const ApiRequest& request, std::initializer_list<const char*> fields) const {
  if (request.body.size() > options_.max_body_bytes) {
    throw ApiError{413, "request body of " + std::to_string(request.body.size()) + " bytes; at most " +
                            std::to_string(options_.max_body_bytes)};
  }
  // the body as JSON, remembering the last field name read so that an error can name the field
  std::string last_key;
  const json::parser_callback_t track = [&last_key](int, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::key && parsed.is_string()) last_key = parsed.get<std::string>();
    return true;
  };
  json body;
  try {
    body = json::parse(request.body, track);
  } catch (const json::out_of_range&) {
    // a number beyond double's range (1e400)
    throw ApiError{400, "a number out of range" + (last_key.empty() ? "" : " in field " + quoted_name(last_key)) +
                            "; numbers must be finite doubles"};
  } catch (const json::exception& e) {
    throw ApiError{400, std::string("malformed JSON") +
                            (last_key.empty() ? "" : " (after field " + quoted_name(last_key) + ")") + ": " + e.what()};
  }
  if (!body.is_object()) throw ApiError{400, "malformed JSON: the body must be a JSON object"};

  // only the route's fields
  for (const auto& [key, value] : body.items()) {
    bool known = false;
    std::string list;
    for (const char* f : fields) {
      known = known || key == f;
      list += (list.empty() ? "" : ", ") + std::string(f);
    }
    if (!known) {
      throw ApiError{400, "unknown field " + quoted_name(key) + (list.empty() ? " (this request takes no fields)"
                                                                             : " (fields: " + list + ")")};
    }
  }
  return body;
}

StudyApi::LockedParticipant StudyApi::lock(const ApiRequest& request) {
  const ParticipantRecord first = authenticate(request);
  LockedParticipant out;
  out.mutex = lock_for(first.id);
  out.guard = std::unique_lock<std::mutex>(*out.mutex);
  // read again under the lock: another request of the participant may have changed the phase
  auto now = db_.participant(first.id);
  // withdrawn while this request waited for the lock
  if (!now) throw ApiError{401, "unknown participant token"};
  out.p = std::move(*now);
  return out;
}

std::shared_ptr<std::mutex> StudyApi::lock_for(std::int64_t participant) {
  std::lock_guard guard(locks_mutex_);
  auto& m = locks_[participant];
  if (!m) m = std::make_shared<std::mutex>();
  return m;
}

// The current (unanswered) query of a participant in the interaction phase, creating it through the
// engine when the previous one is answered; ends the phase at the budget or when the learner has
// nothing left to ask. Call with the participant's lock held.
std::optional<QueryRecord> StudyApi::current_query(ParticipantRecord& p) {
  // the open query, if there is one
  if (phase_from_string(p.phase) != Phase::kInteraction) return std::nullopt;
  const auto queries = db_.queries(p.id);
  const auto answers = db_.answers(p.id);
  if (queries.size() > answers.size()) return queries.back();

  // the end of the phase at the budget, with the engine's last records (its final state)
  const auto rules = db_.submitted_rules(p.id);
  APLNAV_DEMAND(rules.has_value());
  const auto end_phase = [&] {
    std::vector<std::string> records;
    if (interaction_) records = interaction_->finish(p, rules->rules_yaml, queries, answers);
    StudyDb::Transaction tx(db_);
    for (const std::string& r : records) db_.append_session_record(p.id, r);
    p.phase = to_string(Phase::kInteractionAssessment);
    db_.set_phase(p.id, p.phase);
    tx.commit();
    if (options_.on_interaction_end) options_.on_interaction_end(p.id);
  };
  if (static_cast<int>(answers.size()) >= condition_of(p).iterations) {
    end_phase();
    return std::nullopt;
  }

  // the next query from the engine, or the end of the phase when it has none
  if (!interaction_) {
    throw ApiError{503, "this aplnav has no learning session and query renderer wired in, so the interaction "
                        "phase cannot run"};
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto next = interaction_->next_query(p, rules->rules_yaml, queries, answers);
  if (!next) {
    end_phase();
    return std::nullopt;
  }
  QueryRecord q;
  q.participant_id = p.id;
  q.iteration = static_cast<int>(answers.size()) + 1;
  q.task = next->task;
  json info = next->info;
  info["iteration"] = q.iteration;
  q.query_json = info.dump();
  q.image_png = std::move(next->image_png);
  q.compute_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  q.created_at = utc_now();

  // the query and the session's records land together
  StudyDb::Transaction tx(db_);
  for (const std::string& r : next->session_records) db_.append_session_record(p.id, r);
  if (!db_.save_query(q)) APLNAV_FAIL("query " + std::to_string(q.iteration) + " stored twice");
  tx.commit();
  q.image_png.clear();
  return q;
}

// Where the participant is, as the page shows it. Call with the participant's lock held.
json StudyApi::state_json(ParticipantRecord& p) {
  // the phase and the latest rules
  json s = {{"participant_id", p.code}, {"phase", p.phase}, {"iterations", condition_of(p).iterations}};
  if (const auto rules = db_.latest_rules(p.id)) {
    s["rules"] = json::parse(rules->rules_json)["rules"];
    s["revision"] = rules->revision;
  } else {
    s["rules"] = json::array();
    s["revision"] = 0;
  }

  // the open query, or why the phase cannot go on in this build
  s["answered"] = db_.answers(p.id).size();
  try {
    if (const auto q = current_query(p)) {
      json shown = client_query(json::parse(q->query_json));
      shown["reason_asked"] = reason_asked(q->iteration);
      s["query"] = std::move(shown);
    }
  } catch (const ApiError& e) {
    if (e.status != 503) throw;
    s["unavailable"] = e.message;
  }
  s["phase"] = p.phase;  // current_query may have ended the interaction phase

  // the SUS score once all ten items are answered, for the participant's eyes only if the design says so
  if (!options_.design.show_sus_score) return s;
  std::vector<int> sus;
  for (const QuestionnaireItem& it : db_.questionnaire(p.id)) {
    if (it.questionnaire == "sus") sus.push_back(it.value);
  }
  if (sus.size() == 10) s["sus_score"] = sus_score(sus);
  return s;
}

// --- routes

ApiReply StudyApi::world(const ApiRequest& request) {
  // a participant's condition's world; without a (known) token the default condition's
  std::string condition = default_condition_;
  static const std::regex token_pattern("[0-9a-f]{32}");
  if (std::regex_match(request.token, token_pattern)) {
    if (const auto p = db_.participant_by_token(request.token)) {
      if (const auto it = world_json_.find(p->condition.empty() ? "default" : p->condition); it != world_json_.end()) {
        condition = it->first;
      }
    }
  }
  ApiReply r;
  r.body = world_json_.at(condition);
  r.cache_control = "no-store";  // it depends on the token
  return r;
}

ApiReply StudyApi::map_image(int world) const {
  if (world < 0 || world >= static_cast<int>(map_png_.size())) {
    return json_reply(404, {{"error", "no world " + std::to_string(world) + " in this study (it has " +
                                          std::to_string(map_png_.size()) + ")"}});
  }
  ApiReply r;
  r.body = map_png_[static_cast<std::size_t>(world)];
  r.content_type = "image/png";
  return r;
}

ApiReply StudyApi::join(const ApiRequest& request) {
  return guarded([&] {
    // a valid id and consent
    const json body = parse_body(request, {"participant_id", "consent", "consent_version"});
    static const std::regex code_pattern("[A-Za-z0-9_-]{1,32}");
    if (!body.contains("participant_id") || !body["participant_id"].is_string() ||
        !std::regex_match(normalised_participant_id(body["participant_id"].get<std::string>()), code_pattern)) {
      throw ApiError{400, "participant_id must be 1 to 32 letters, digits, '_' or '-'"};
    }
    if (!body.contains("consent") || body["consent"] != true) {
      throw ApiError{400, "consent is required to take part: send \"consent\": true"};
    }
    // the text agreed to is the one the server offers now (the page sends the version it showed)
    if (body.contains("consent_version")) {
      if (!body["consent_version"].is_string()) throw ApiError{400, "consent_version must be a string"};
      if (body["consent_version"] != consent_version_) {
        throw ApiError{409, "the consent text has changed since this page was loaded; reload the page and read it again"};
      }
    }

    // the participant, once per id, and only a listed one when there is a list
    const std::string code = normalised_participant_id(body["participant_id"]);
    if (!options_.allowed_participants.empty() && !options_.allowed_participants.count(code)) {
      throw ApiError{403, "participant id " + code + " is not on this study's list of participants; check the id "
                          "with the researcher"};
    }
    if (const auto w = db_.withdrawal(code)) {
      throw ApiError{409, "participant id " + code + " withdrew from the study (" + w->withdrawn_at +
                              ") and their data was deleted; ask the researcher for a new id"};
    }
    // the condition by the order of arrival (or the design's table), one registration at a time
    std::lock_guard join_guard(join_mutex_);
    const StudyCondition* condition = options_.design.assign(db_.arrivals(), code, options_.seed);
    if (!condition) {
      throw ApiError{403, "participant id " + code + " is not in the study design's table of participants; check the "
                          "id with the researcher"};
    }
    auto p = db_.create_participant(code, new_token(), worlds_.of(condition->name).name,
                                    session_seed(*condition, options_.seed, code),
                                    to_string(Phase::kTrust), consent_version_, condition->name);
    if (!p) {
      throw ApiError{409, "participant id " + code + " is registered already; continue in the browser that "
                          "registered it, or ask the researcher for a new id"};
    }
    const auto mutex = lock_for(p->id);
    std::lock_guard guard(*mutex);
    return json_reply(201, {{"token", p->token}, {"state", state_json(*p)}});
  });
}

ApiReply StudyApi::state(const ApiRequest& request) {
  return guarded([&] {
    LockedParticipant l = lock(request);
    return json_reply(200, state_json(l.p));
  });
}

ApiReply StudyApi::questionnaire(const ApiRequest& request, const std::string& name) {
  return guarded([&] {
    // the questionnaire of the participant's phase, checked under their lock
    authenticate(request);
    const json body = parse_body(request, {"answers"});
    LockedParticipant l = lock(request);
    ParticipantRecord& p = l.p;
    const Phase phase = phase_from_string(p.phase);
    const auto q = questionnaire_for(phase);
    if (!q || q->name != name) {
      throw ApiError{409, "questionnaire '" + name + "' is not asked now; participant " + p.code + " is in the " +
                              p.phase + " phase"};
    }

    // its answers and the next phase, together
    const auto items = read_questionnaire_answers(*q, body);
    StudyDb::Transaction tx(db_);
    if (!db_.save_questionnaire(p.id, name, items)) throw ApiError{409, "questionnaire " + name + " answered already"};
    p.phase = to_string(next_phase(phase));
    db_.set_phase(p.id, p.phase);
    tx.commit();
    return json_reply(200, state_json(p));
  });
}

ApiReply StudyApi::save_rules(const ApiRequest& request) {
  return guarded([&] {
    // the phase checked under the participant's lock: a submit racing this save either comes first
    // (this save gets 409) or after (it submits this revision)
    authenticate(request);
    const json body = parse_body(request, {"rules"});
    LockedParticipant l = lock(request);
    require_phase(l.p, Phase::kSpecification);
    const CheckedRules checked = check_rules(body, world_of(l.p));
    const int revision = db_.save_rules(l.p.id, checked.yaml, checked.json.dump(), false);
    return json_reply(200, {{"revision", revision}, {"rules", checked.json["rules"]}});
  });
}

ApiReply StudyApi::preview(const ApiRequest& request) {
  return guarded([&] {
    // the rules being drawn, checked as when they are saved (nothing is stored, so no lock)
    ParticipantRecord p = authenticate(request);
    const json body = parse_body(request, {"rules", "tasks"});
    require_phase(p, Phase::kSpecification);
    if (!preview_) throw ApiError{503, "this aplnav has no planner wired in, so no preview paths can be computed"};
    const CheckedRules checked = check_rules(body, world_of(p));

    // the tasks asked for, or the default ones
    std::vector<std::string> tasks;
    if (body.contains("tasks")) {
      if (!body["tasks"].is_array() || body["tasks"].size() > 5) {
        throw ApiError{400, "tasks must be a list of at most 5 task names"};
      }
      for (const json& t : body["tasks"]) {
        if (!t.is_string()) throw ApiError{400, "tasks must be task names such as \"dock_a->storage_1\""};
        tasks.push_back(t);
      }
    } else {
      tasks = preview_->preview_tasks(condition_of(p).name);
    }
    return json_reply(200, preview_->preview(condition_of(p).name, checked.yaml, tasks));
  });
}

ApiReply StudyApi::submit_specification(const ApiRequest& request) {
  return guarded([&] {
    // no fields (an empty body or {}); the last draft, which must have a rule
    authenticate(request);
    if (!request.body.empty()) parse_body(request, {});
    LockedParticipant l = lock(request);
    ParticipantRecord& p = l.p;
    require_phase(p, Phase::kSpecification);
    const auto draft = db_.latest_rules(p.id);
    if (!draft || json::parse(draft->rules_json)["rules"].empty()) {
      throw ApiError{400, "draw at least one rule before finishing the specification"};
    }

    // stored as submitted, with the next phase
    StudyDb::Transaction tx(db_);
    db_.save_rules(p.id, draft->rules_yaml, draft->rules_json, true);
    p.phase = to_string(Phase::kSpecificationAssessment);
    db_.set_phase(p.id, p.phase);
    tx.commit();
    return json_reply(200, state_json(p));
  });
}

ApiReply StudyApi::query(const ApiRequest& request) {
  return guarded([&] {
    LockedParticipant l = lock(request);
    require_phase(l.p, Phase::kInteraction);
    return json_reply(200, state_json(l.p));
  });
}

ApiReply StudyApi::query_image(const ApiRequest& request, int iteration) {
  return guarded([&] {
    // only the participant's own queries are looked up: the id comes from the token
    ParticipantRecord p = authenticate(request);
    const auto q = db_.query(p.id, iteration, true);
    if (!q) throw ApiError{404, "no query " + std::to_string(iteration) + " for participant " + p.code};
    if (q->image_png.empty()) throw ApiError{404, "query " + std::to_string(iteration) + " has no rendered image"};
    ApiReply r;
    r.body.assign(q->image_png.begin(), q->image_png.end());
    r.content_type = "image/png";
    r.cache_control = "private, max-age=3600";
    return r;
  });
}

ApiReply StudyApi::answer(const ApiRequest& request) {
  return guarded([&] {
    // the open query of a participant in the interaction phase, checked under their lock
    authenticate(request);
    const json body = parse_body(request, {"iteration", "choice", "rating_a", "rating_b", "reason"});
    LockedParticipant l = lock(request);
    ParticipantRecord& p = l.p;
    require_phase(p, Phase::kInteraction);
    const auto current = current_query(p);
    if (!current) throw ApiError{409, "no query is open: the interaction phase is over"};

    // the answer committed, then the next query made by state_json
    AnswerRecord a = read_answer(body, p, *current, condition_of(p).iterations);
    a.answered_at = utc_now();
    if (!db_.save_answer(a)) throw ApiError{409, "query " + std::to_string(a.iteration) + " was answered already"};
    return json_reply(200, state_json(p));
  });
}

// --- the experimenter's routes

ApiReply StudyApi::admin_participants(const ApiRequest& request) {
  return guarded([&] {
    authenticate_admin(request);
    const std::string now = utc_now();
    const auto seconds_since = [&now](const std::string& then) -> json {
      const auto a = utc_seconds(then), b = utc_seconds(now);
      if (!a || !b) return nullptr;
      return std::max(0.0, *b - *a);
    };
    json participants = json::array();
    for (const ParticipantActivity& a : db_.activity()) {
      const ParticipantRecord& p = a.participant;
      participants.push_back({{"participant_id", p.code},
                              {"phase", p.phase},
                              {"condition", p.condition.empty() ? "default" : p.condition},
                              {"answered", a.answers},
                              {"iterations", condition_of(p).iterations},
                              {"registered_at", p.created_at},
                              {"phase_since", p.updated_at},
                              {"time_in_phase_s", seconds_since(p.updated_at)},
                              {"last_activity_at", a.last_activity_at},
                              {"idle_s", seconds_since(a.last_activity_at)}});
    }
    json withdrawn = json::array();
    for (const WithdrawalRecord& w : db_.withdrawals()) {
      withdrawn.push_back({{"participant_id", w.code},
                           {"condition", w.condition},
                           {"phase", w.phase},
                           {"registered_at", w.registered_at},
                           {"withdrawn_at", w.withdrawn_at}});
    }
    json conditions = json::array();
    for (const ConditionRecord& c : db_.conditions()) {
      if (!options_.design.find(c.name)) continue;  // kept from an earlier design, with no participant
      json condition = {{"name", c.name}, {"settings", json::parse(c.settings)}, {"participants", c.participants},
                        {"world", worlds_.of(c.name).name}};
      if (const auto scenario = db_.condition_scenario(c.name)) condition["scenario"] = json::parse(*scenario);
      conditions.push_back(std::move(condition));
    }
    return json_reply(200, {{"now", now},
                            {"world", worlds_.default_world().name},
                            {"design", {{"assignment", to_string(options_.design.assignment)},
                                        {"source", options_.design.source},
                                        {"conditions", conditions}}},
                            {"participants", participants},
                            {"withdrawn", withdrawn},
                            {"export", options_.exporter ? options_.exporter->status() : json{{"state", "unavailable"}}}});
  });
}

ApiReply StudyApi::admin_reissue(const ApiRequest& request, const std::string& participant_id) {
  return guarded([&] {
    authenticate_admin(request);
    if (!request.body.empty()) parse_body(request, {});
    const std::string code = normalised_participant_id(participant_id);
    const auto p = db_.participant_by_code(code);
    if (!p) throw ApiError{404, "no participant " + code};
    // under the participant's lock, so that no step of theirs is half done with the old token
    const auto mutex = lock_for(p->id);
    std::lock_guard guard(*mutex);
    std::string token = new_token();
    while (!db_.replace_token(p->id, token)) {
      if (!db_.participant(p->id)) throw ApiError{404, "no participant " + code};
      token = new_token();  // taken (2^-128): draw again
    }
    return json_reply(200, {{"participant_id", code}, {"token", token}, {"link", "/#token=" + token}});
  });
}

ApiReply StudyApi::admin_withdraw(const ApiRequest& request, const std::string& participant_id) {
  return guarded([&] {
    authenticate_admin(request);
    const json body = parse_body(request, {"confirm"});
    const std::string code = normalised_participant_id(participant_id);
    if (!body.contains("confirm") || !body["confirm"].is_string() ||
        normalised_participant_id(body["confirm"].get<std::string>()) != code) {
      throw ApiError{400, "a withdrawal deletes the participant's data: send {\"confirm\": \"" + code +
                              "\"} to confirm it"};
    }
    const auto p = db_.participant_by_code(code);
    if (!p) {
      if (db_.withdrawal(code)) throw ApiError{409, "participant " + code + " has withdrawn already"};
      throw ApiError{404, "no participant " + code};
    }
    // under the participant's lock: an answer in flight is stored before, or refused after
    {
      const auto mutex = lock_for(p->id);
      std::lock_guard guard(*mutex);
      if (!db_.withdraw(p->id)) throw ApiError{404, "no participant " + code};
    }
    {
      std::lock_guard guard(locks_mutex_);
      locks_.erase(p->id);
    }
    if (options_.on_withdraw) options_.on_withdraw(p->id);
    const auto w = db_.withdrawal(code);
    APLNAV_DEMAND(w.has_value());
    return json_reply(200, {{"participant_id", code}, {"withdrawn_at", w->withdrawn_at}});
  });
}

ApiReply StudyApi::admin_export(const ApiRequest& request) {
  return guarded([&] {
    authenticate_admin(request);
    if (!request.body.empty()) parse_body(request, {});
    if (!options_.exporter) throw ApiError{503, "this server has no export folder wired in"};
    return json_reply(202, options_.exporter->start());
  });
}

ApiReply StudyApi::admin_export_status(const ApiRequest& request) {
  return guarded([&] {
    authenticate_admin(request);
    return json_reply(200, options_.exporter ? options_.exporter->status() : json{{"state", "unavailable"}});
  });
}

}  // namespace aplnav::study
