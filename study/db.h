// The study database: everything a real participant of the study interface produces, in one SQLite
// file (Debian libsqlite3-dev). Participants with their phase, every revision of their drawn rule set
// (in the planner's rules.yaml format), the queries shown with their rendered images, the answers with
// both acceptability ratings and the reasons, questionnaire answers, the learning session's records,
// and timestamps for all of it. Every write is its own committed transaction (synchronous=FULL) unless
// grouped in a StudyDb::Transaction, so an answer is on disk before the server replies to it.
//
// No HTTP here: the server (study/server.h) and `aplnav study export` both use this store.
// Thread-safe: one connection, every call serialised by a mutex.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

struct sqlite3;

namespace aplnav::study {

// The current time as ISO 8601 UTC with milliseconds, e.g. "2026-12-12T07:40:01.123Z".
std::string utc_now();
// Seconds since 1970 of a time utc_now() wrote, or nullopt for other text.
std::optional<double> utc_seconds(const std::string& iso);

struct ParticipantRecord {
  std::int64_t id = 0;       // row id
  std::string code;          // the participant id the researcher hands out, e.g. "P07"
  std::string token;         // secret bearer token of this participant's browser
  std::string world;         // world folder the participant works on
  std::uint64_t seed = 0;    // seed of the participant's learning session
  std::string phase;         // see study/flow.h
  std::string created_at;
  std::string consent_at;
  std::string updated_at;
  std::string consent_version;  // the consent text agreed to (store_consent_text); "" before versions were kept
  std::string condition;        // the study design's condition (study/design.h); "" before conditions were kept
};

// A condition of the study design as the database keeps it.
struct ConditionRecord {
  std::string name;
  std::string settings;    // StudyCondition::settings_json()
  std::string defined_at;
  int participants = 0;    // registered in it (withdrawn ones not counted)
};

// A participant who withdrew: their data is deleted, this stays (so that the id is not given again and
// the study's report can count them).
struct WithdrawalRecord {
  std::string code;
  std::string condition;
  std::string phase;          // where they were when they withdrew
  std::string registered_at;
  std::string withdrawn_at;
};

// A participant as the experimenter's view lists them.
struct ParticipantActivity {
  ParticipantRecord participant;  // updated_at: when the phase began
  int answers = 0;                // queries answered
  std::string last_activity_at;   // the latest of the phase's start, answers, rule drafts, questionnaire items
};

// A consent text as participants were shown it.
struct ConsentText {
  std::string version;        // consent_version() of the text
  std::string text;
  std::string first_shown_at; // when a server first offered it
};

// The version of a consent text: "c" and the FNV-1a 64-bit hash of its bytes in hex (an identity for
// the exact text, not a secret), e.g. "c3f1a0b2c4d5e6f708".
std::string consent_version(const std::string& text);

struct RuleSetRecord {
  std::int64_t participant_id = 0;
  int revision = 0;          // 1, 2, ... per participant; the last one is the current draft
  std::string rules_yaml;    // planner rules.yaml text
  std::string rules_json;    // the same rules as the page sends them
  bool submitted = false;    // true for the revision the participant submitted as their specification
  std::string created_at;
};

struct QueryRecord {
  std::int64_t participant_id = 0;
  int iteration = 0;         // 1-based
  std::string task;          // "from->to"
  std::string query_json;    // both paths, durations, violated rules (what the page shows)
  std::vector<std::uint8_t> image_png;  // the rendered query image; empty when not loaded
  double compute_ms = 0.0;   // time to select and render this query after the previous answer [ms]
  std::string created_at;
};

struct AnswerRecord {
  std::int64_t participant_id = 0;
  int iteration = 0;
  std::string choice;        // "A" or "B"
  int rating_a = 0;          // acceptability of path A, 1..5
  int rating_b = 0;          // acceptability of path B, 1..5
  std::string reason;        // free text (asked every third iteration), may be empty
  std::string answered_at;
};

struct QuestionnaireItem {
  std::string questionnaire;  // "trust", "specification_assessment", "interaction_assessment", "sus"
  std::string item;           // item key, e.g. "trust", "how_well", "sus_3"
  int value = 0;
  std::string answered_at;
};

// One study server per database: `aplnav serve` holds this while it runs, an exclusive
// open-file-description lock (fcntl F_OFD_SETLK) on `<db>.serve-lock` beside the database (a file of
// its own, since closing any other descriptor of the database file would drop SQLite's own POSIX locks). The kernel releases it when the process ends,
// kill -9 included, so a crashed server never leaves a stale lock; the file stays and says which
// process held it last. `aplnav study export` and other readers do not take it.
class ServeLock {
 public:
  // @throws InputError naming the database if another process (or another ServeLock) serves it,
  //   with that process' id and start time as it wrote them, or if the lock file cannot be made.
  explicit ServeLock(const std::string& db_path);
  ~ServeLock();
  ServeLock(const ServeLock&) = delete;
  ServeLock& operator=(const ServeLock&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

class StudyDb {
 public:
  // Opens (creating if needed) the database at `path` and its schema.
  // @throws InputError naming the file if it cannot be opened, is not a SQLite database, holds
  //   a schema of another version, or stays locked by another process for 5 s (named as such).
  explicit StudyDb(const std::string& path);
  ~StudyDb();
  StudyDb(const StudyDb&) = delete;
  StudyDb& operator=(const StudyDb&) = delete;

  const std::string& path() const { return path_; }

  // Groups writes into one transaction, committed by commit() or rolled back on destruction. The
  // database is locked for other threads while it lives.
  class Transaction {
   public:
    explicit Transaction(StudyDb& db);
    ~Transaction();
    Transaction(const Transaction&) = delete;
    Transaction& operator=(const Transaction&) = delete;
    void commit();

   private:
    StudyDb& db_;
    std::unique_lock<std::recursive_mutex> lock_;
    bool done_ = false;
  };

  // Adds a participant; nullopt if the code or token is taken. With a `consent_version` (of a text
  // stored by store_consent_text), the consent to that text is stored with it, and with a `condition`
  // (one define_condition() stored) the participant's condition, in one transaction.
  std::optional<ParticipantRecord> create_participant(const std::string& code, const std::string& token,
                                                      const std::string& world, std::uint64_t seed,
                                                      const std::string& phase,
                                                      const std::string& consent_version = "",
                                                      const std::string& condition = "");

  // Keeps a consent text under its version (consent_version(text)), once; returns the version.
  std::string store_consent_text(const std::string& text);
  // Every consent text kept, oldest first.
  std::vector<ConsentText> consent_texts();
  std::optional<ParticipantRecord> participant_by_token(const std::string& token);
  std::optional<ParticipantRecord> participant_by_code(const std::string& code);
  std::optional<ParticipantRecord> participant(std::int64_t id);
  std::vector<ParticipantRecord> participants();  // by id
  void set_phase(std::int64_t participant_id, const std::string& phase);

  // Stores a new revision of the participant's rule set and returns its number.
  int save_rules(std::int64_t participant_id, const std::string& rules_yaml, const std::string& rules_json,
                 bool submitted);
  std::optional<RuleSetRecord> latest_rules(std::int64_t participant_id);
  std::optional<RuleSetRecord> submitted_rules(std::int64_t participant_id);

  // Stores a query; false if this participant already has one with that iteration.
  bool save_query(const QueryRecord& query);
  std::optional<QueryRecord> query(std::int64_t participant_id, int iteration, bool with_image);
  std::vector<QueryRecord> queries(std::int64_t participant_id);  // without images, by iteration

  // Stores an answer; false if that iteration was answered already.
  bool save_answer(const AnswerRecord& answer);
  std::vector<AnswerRecord> answers(std::int64_t participant_id);  // by iteration

  // Stores the items of one questionnaire (all or nothing); false if it was answered already.
  bool save_questionnaire(std::int64_t participant_id, const std::string& questionnaire,
                          const std::vector<std::pair<std::string, int>>& items);
  std::vector<QuestionnaireItem> questionnaire(std::int64_t participant_id);  // all, in answer order

  // Keeps a condition of the study design under its name.
  // @throws InputError if the name is kept with other settings and participants are in it.
  void define_condition(const std::string& name, const std::string& settings);
  std::vector<ConditionRecord> conditions();  // in order of definition
  // Keeps the scenario a condition's participants run on (study/scenarios.h scenario_record()), replacing
  // the one kept; the check that it may change is the caller's (keep_condition_scenarios).
  void store_condition_scenario(const std::string& name, const std::string& scenario);
  // The scenario kept for the condition; nullopt for none (a database of a server from before
  // scenarios were kept, or a condition never served).
  std::optional<std::string> condition_scenario(const std::string& name);
  // Participants registered so far, withdrawn ones included: the next one's place in the order of
  // arrival (0-based).
  std::int64_t arrivals();
  // Gives the participant a new token (the old one stops working); false if there is no such
  // participant or the token is taken.
  bool replace_token(std::int64_t participant_id, const std::string& token);
  // Deletes every row of the participant (rules, queries, answers, questionnaires, session records,
  // consent, condition and the participant) and records the withdrawal, in one transaction, with the
  // deleted content overwritten in the file (secure_delete) and the write-ahead log truncated;
  // false if there is no such participant.
  bool withdraw(std::int64_t participant_id);
  std::optional<WithdrawalRecord> withdrawal(const std::string& code);
  std::vector<WithdrawalRecord> withdrawals();  // in order of withdrawal
  // Every participant with their progress, by id.
  std::vector<ParticipantActivity> activity();

  // The learning session's records (e.g. its log lines), appended in order.
  void append_session_record(std::int64_t participant_id, const std::string& record);
  std::vector<std::string> session_records(std::int64_t participant_id);

 private:
  friend class Transaction;
  class Statement;
  void exec(const char* sql);

  std::string path_;
  sqlite3* db_ = nullptr;
  std::recursive_mutex mutex_;
};

}  // namespace aplnav::study
