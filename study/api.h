// The study interface's API without a transport: each route of the participant page is one method
// that takes a plain request (the bearer token and the body text) and returns a plain reply (status,
// JSON or bytes with their MIME type). It authenticates by token, keeps the phase order of
// study/flow.h, stores everything in the study database and asks an InteractionEngine for each query
// and a PreviewEngine for the preview paths; without one, those requests get 503 saying what is
// missing. The HTTP binding is study/server.h; the tests call it directly.
//
// Routes (JSON bodies; every route but GET /api/world* and POST /api/participants needs the token):
//   GET  /api/world                world(): world, areas, tasks, rule kinds, questionnaires, limits: the
//                                  default condition's world, or with a participant's token their
//                                  condition's; "map_url" is its map image
//   GET  /api/world/map.png        map_image(): the default condition's occupancy map as an image
//   GET  /api/world/N/map.png      map_image(N): the map of the N-th world of the study (0-based)
//   POST /api/participants         join(): {"participant_id", "consent": true} -> 201 {"token", "state"}
//   GET  /api/state                state(): where the participant is: phase, rules, current query
//   POST /api/questionnaire/NAME   questionnaire(): {"answers": {...}} for the phase's questionnaire
//   PUT  /api/rules                save_rules(): {"rules": [...]} stores a draft revision (specification)
//   POST /api/preview              preview(): {"rules": [...], "tasks": [...]} initial-specification paths
//   POST /api/specification/submit submit_specification(): ends the specification phase with the last draft
//   GET  /api/query                query(): the current query (interaction phase)
//   GET  /api/query/N/image        query_image(): its rendered image (PNG)
//   POST /api/answer               answer(): {"iteration", "choice": "A"|"B", "rating_a", "rating_b", "reason"}
// The experimenter's routes take the experimenter token (ApiOptions::admin_token) instead:
//   GET  /api/admin/participants            admin_participants(): every participant's phase, iteration,
//                                           condition, time in phase and last activity; the withdrawn;
//                                           the design; the latest export
//   POST /api/admin/participants/ID/token   admin_reissue(): a new token for the participant (the old one
//                                           stops working), e.g. when their registration's reply was lost
//   POST /api/admin/participants/ID/withdraw admin_withdraw(): {"confirm": ID} deletes the participant's
//                                           data and records the withdrawal
//   POST /api/admin/export                  admin_export(): starts an export in the background
//   GET  /api/admin/export                  admin_export_status(): the latest export's state
// Errors: {"error": message} with 400 (bad input: malformed JSON, an unknown field, a value out of
// range, each named), 401 (no or unknown token), 404, 409 (wrong phase or already answered), 413
// (body too large), 500 (a bug), 503 (engine missing). Each step that depends on the phase checks it
// with the participant's lock held and their record read under it.
// The query the page is given (state()["query"]) holds what the page shows and nothing else: the task,
// both paths (time, violated rules, points), whether there is an image, the iteration; which path is
// the learner's alternative stays in the database.
//
// "rule_kinds" in world() lists every kind of worlds/rules.h, which is all the page knows of them:
//   {"type": "one_way_road", "label": "one-way road", "direction": true, "both_ways": false,
//    "factor": null, "colour": "#1a9e33"}, ...,
//   {"type": "speed_limit", ..., "factor": {"default": 0.5, "min": 0.05, "min_exclusive": 0, "max_exclusive": 1}}
// (direction: drawn with a direction of travel; both_ways: travelled both ways along it; factor: has a
// speed factor, "min" the study's least one (study/flow.h); colour: as in the rendered pictures,
// render/map_drawing.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "study/db.h"
#include "study/design.h"
#include "study/engine.h"
#include "worlds/world.h"

namespace aplnav::study {

// The welcome page's information and consent text unless the researcher gives their own.
inline constexpr const char* kDefaultConsentText =
    "In this study you tell a mobile transport robot how to move through an industrial facility by drawing "
    "traffic rules on its map. Afterwards the robot shows you pairs of paths, and you choose the one you "
    "prefer. A few short questionnaires ask how it went.\n\n"
    "Your answers are stored under the participant id the researcher gave you, without your name. You may "
    "stop at any time.";

// The consent text of a file (`aplnav serve --consent FILE`): UTF-8 plain text, at most 64 KiB.
// @throws InputError naming the file if it is missing, not a regular file, larger, empty or not UTF-8.
std::string load_consent_text(const std::string& path);

// The experimenter's exports, run in the background (study/export.h BackgroundExport).
class ExportService {
 public:
  virtual ~ExportService() = default;
  // Starts an export unless one is running; its status() after.
  virtual nlohmann::json start() = 0;
  // The latest export: {"state": "none"|"running"|"done"|"failed", "folder", "started_at",
  // "finished_at", "files", "left_out", "error"}.
  virtual nlohmann::json status() = 0;
};

// The world of each condition of the study: what the page draws on and the drawn rules are checked
// on. Holds pointers: the worlds must outlive it.
class ConditionWorlds {
 public:
  // Every condition on `world`.
  ConditionWorlds(const World& world);  // NOLINT: implicit, as every one-world caller has one
  // `worlds` each once (the default condition's first), `index` condition name -> its world's place in
  // `worlds`; a condition it does not list is on the first.
  ConditionWorlds(std::vector<const World*> worlds, std::map<std::string, int> index);

  // The place in all() of the condition's world ("" = "default").
  int index_of(const std::string& condition) const;
  const World& of(const std::string& condition) const { return *worlds_[static_cast<std::size_t>(index_of(condition))]; }
  // The default condition's world (what the page shows before registration).
  const World& default_world() const { return *worlds_.front(); }
  const std::vector<const World*>& all() const { return worlds_; }

 private:
  std::vector<const World*> worlds_;
  std::map<std::string, int> index_;
};

struct ApiOptions {
  int iterations = 20;                      // iteration budget of the interaction phase (1..20)
  std::uint64_t seed = 1;                   // study seed: participant k's session seed derives from it
  // the conditions and their assignment (`aplnav serve --design`); without conditions, one condition
  // "default" with `iterations` and the participant seed rule
  StudyDesign design;
  // the experimenter's bearer token for the /api/admin routes ("": no experimenter view, 404)
  std::string admin_token;
  // the experimenter's exports (may be null: POST /api/admin/export then answers 503)
  ExportService* exporter = nullptr;
  // called (with the participant's row id) after a withdrawal was committed, e.g.
  // LearnerInteraction::forget; must not block for long
  std::function<void(std::int64_t)> on_withdraw;
  std::size_t max_body_bytes = 256 * 1024;  // larger requests get 400 (at least 1024)
  // when not empty, the only participant ids that may register (normalised as
  // normalised_participant_id; `aplnav serve --participants FILE`); others get 403
  std::set<std::string> allowed_participants;
  // what the welcome page says before a participant agrees (paragraphs separated by blank lines, plain
  // text); `aplnav serve --consent FILE`. Kept in the database under its version, which each
  // participant's consent is stored with and exported with.
  std::string consent_text = kDefaultConsentText;
  // called (with the participant's row id) after a participant's interaction phase has ended and
  // been committed, e.g. BackgroundMeasurer::add (study/results.h); must not block
  std::function<void(std::int64_t)> on_interaction_end;
};

// What a route is given: the participant's bearer token ("" when none was sent) and the request
// body as sent ("" when none).
struct ApiRequest {
  std::string token;
  std::string body;
};

// What a route answers: a status and a body of the given MIME type, and the Cache-Control header
// to send with it ("" for none).
struct ApiReply {
  int status = 200;
  std::string body;
  std::string content_type = "application/json";
  std::string cache_control;

  // The body as JSON, or null when it is not JSON.
  nlohmann::json json() const;
};

class StudyApi {
 public:
  // The worlds and database must outlive the API; the engines may be null (their phase then answers
  // 503).
  // @throws InputError if an option is out of range.
  StudyApi(ConditionWorlds worlds, StudyDb& db, InteractionEngine* interaction, PreviewEngine* preview,
           ApiOptions options);
  StudyApi(const StudyApi&) = delete;
  StudyApi& operator=(const StudyApi&) = delete;

  // The routes, in the order of the table above. None throws: every error is a reply.
  ApiReply world(const ApiRequest& request = {});
  ApiReply map_image(int world = 0) const;
  ApiReply join(const ApiRequest& request);
  ApiReply state(const ApiRequest& request);
  ApiReply questionnaire(const ApiRequest& request, const std::string& name);
  ApiReply save_rules(const ApiRequest& request);
  ApiReply preview(const ApiRequest& request);
  ApiReply submit_specification(const ApiRequest& request);
  ApiReply query(const ApiRequest& request);
  ApiReply query_image(const ApiRequest& request, int iteration);
  ApiReply answer(const ApiRequest& request);
  // The experimenter's routes (the token is the experimenter's).
  ApiReply admin_participants(const ApiRequest& request);
  ApiReply admin_reissue(const ApiRequest& request, const std::string& participant_id);
  ApiReply admin_withdraw(const ApiRequest& request, const std::string& participant_id);
  ApiReply admin_export(const ApiRequest& request);
  ApiReply admin_export_status(const ApiRequest& request);

  const ApiOptions& options() const { return options_; }

 private:
  // A participant with their lock held and their record read under it, so that a phase checked on
  // it holds until the step is stored.
  struct LockedParticipant {
    std::shared_ptr<std::mutex> mutex;
    std::unique_lock<std::mutex> guard;
    ParticipantRecord p;
  };

  // @throws ApiError 401 for a missing or unknown token.
  ParticipantRecord authenticate(const ApiRequest& request);
  // Authenticates and takes the participant's lock.
  // @throws ApiError 401 as authenticate().
  LockedParticipant lock(const ApiRequest& request);
  // The body as a JSON object with no fields but `fields`.
  // @throws ApiError 413 over the size limit, 400 for malformed JSON (naming the field it broke in
  //   where it can), a number beyond double's range, or an unknown field (named).
  nlohmann::json parse_body(const ApiRequest& request, std::initializer_list<const char*> fields) const;
  std::shared_ptr<std::mutex> lock_for(std::int64_t participant);
  // @throws ApiError 401 unless the request carries the experimenter token, 404 without one.
  void authenticate_admin(const ApiRequest& request) const;
  // The participant's condition of the design.
  // @throws ApiError 500 for a condition the design does not name (the server checks this at start).
  const StudyCondition& condition_of(const ParticipantRecord& p) const;
  std::optional<QueryRecord> current_query(ParticipantRecord& p);
  nlohmann::json state_json(ParticipantRecord& p);

  // The world of the participant's condition.
  const World& world_of(const ParticipantRecord& p) const { return worlds_.of(p.condition); }

  ConditionWorlds worlds_;
  StudyDb& db_;
  InteractionEngine* interaction_;
  PreviewEngine* preview_;
  ApiOptions options_;
  std::map<std::string, std::string> world_json_;  // per condition ("default" for the default world)
  std::string default_condition_;  // the design's first condition
  std::string consent_version_;  // of options_.consent_text, as stored
  std::vector<std::string> map_png_;  // per world of worlds_

  // one lock per participant: their answer and the next query are computed one at a time
  std::mutex locks_mutex_;
  std::map<std::int64_t, std::shared_ptr<std::mutex>> locks_;
  // registrations one at a time: a participant's place in the order of arrival picks their condition
  std::mutex join_mutex_;
};

// A participant id as registered: without the white space around it, ASCII letters in upper case
// (" p001 " and "P001" are one participant).
std::string normalised_participant_id(const std::string& id);

// The participant ids of an allow-list file: one id a line, blank lines and text from '#' on ignored,
// each normalised (normalised_participant_id).
// @throws InputError naming file:line for an id that is not 1 to 32 letters, digits, '_' or '-', a
//   repeated id, or a file that cannot be read or holds no id.
std::set<std::string> load_participant_list(const std::string& path);

// 128 random bits as 32 hex digits (std::random_device): a participant's or the experimenter's token.
std::string random_token();

// The rule kinds of worlds/rules.h as the page reads them ("rule_kinds" of world(), above).
nlohmann::json rule_kinds_json();

}  // namespace aplnav::study
