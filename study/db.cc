// The study database on SQLite: schema, statements and the record accessors of study/db.h.
#include "study/db.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include "worlds/errors.h"

namespace aplnav::study {
namespace {

// Bump when the schema changes; an existing database of another version is refused. Tables added
// with CREATE TABLE IF NOT EXISTS that older servers need not read keep the version (the consent
// tables came so, and the condition, withdrawal and condition scenario tables: a version-1 database
// made before them opens and gains them).
constexpr int kSchemaVersion = 1;

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS meta(
  key TEXT PRIMARY KEY,
  value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS participants(
  id INTEGER PRIMARY KEY,
  code TEXT NOT NULL UNIQUE,
  token TEXT NOT NULL UNIQUE,
  world TEXT NOT NULL,
  seed INTEGER NOT NULL,
  phase TEXT NOT NULL,
  created_at TEXT NOT NULL,
  consent_at TEXT NOT NULL,
  updated_at TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS consent_texts(
  version TEXT PRIMARY KEY,
  text TEXT NOT NULL,
  first_shown_at TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS participant_consent(
  participant_id INTEGER PRIMARY KEY REFERENCES participants(id),
  version TEXT NOT NULL REFERENCES consent_texts(version),
  consented_at TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS conditions(
  name TEXT PRIMARY KEY,
  settings TEXT NOT NULL,
  defined_at TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS condition_scenarios(
  name TEXT PRIMARY KEY,
  scenario TEXT NOT NULL,
  defined_at TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS participant_condition(
  participant_id INTEGER PRIMARY KEY REFERENCES participants(id),
  condition TEXT NOT NULL REFERENCES conditions(name));
CREATE TABLE IF NOT EXISTS withdrawals(
  code TEXT PRIMARY KEY,
  condition TEXT NOT NULL,
  phase TEXT NOT NULL,
  registered_at TEXT NOT NULL,
  withdrawn_at TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS rule_sets(
  participant_id INTEGER NOT NULL REFERENCES participants(id),
  revision INTEGER NOT NULL,
  rules_yaml TEXT NOT NULL,
  rules_json TEXT NOT NULL,
  submitted INTEGER NOT NULL,
  created_at TEXT NOT NULL,
  PRIMARY KEY(participant_id, revision));
CREATE TABLE IF NOT EXISTS queries(
  participant_id INTEGER NOT NULL REFERENCES participants(id),
  iteration INTEGER NOT NULL,
  task TEXT NOT NULL,
  query_json TEXT NOT NULL,
  image_png BLOB NOT NULL,
  compute_ms REAL NOT NULL,
  created_at TEXT NOT NULL,
  PRIMARY KEY(participant_id, iteration));
CREATE TABLE IF NOT EXISTS answers(
  participant_id INTEGER NOT NULL REFERENCES participants(id),
  iteration INTEGER NOT NULL,
  choice TEXT NOT NULL CHECK(choice IN ('A', 'B')),
  rating_a INTEGER NOT NULL CHECK(rating_a BETWEEN 1 AND 5),
  rating_b INTEGER NOT NULL CHECK(rating_b BETWEEN 1 AND 5),
  reason TEXT NOT NULL,
  answered_at TEXT NOT NULL,
  PRIMARY KEY(participant_id, iteration),
  FOREIGN KEY(participant_id, iteration) REFERENCES queries(participant_id, iteration));
CREATE TABLE IF NOT EXISTS questionnaire_answers(
  participant_id INTEGER NOT NULL REFERENCES participants(id),
  questionnaire TEXT NOT NULL,
  item TEXT NOT NULL,
  value INTEGER NOT NULL,
  answered_at TEXT NOT NULL,
  seq INTEGER NOT NULL,
  PRIMARY KEY(participant_id, questionnaire, item));
CREATE TABLE IF NOT EXISTS session_records(
  participant_id INTEGER NOT NULL REFERENCES participants(id),
  seq INTEGER NOT NULL,
  record TEXT NOT NULL,
  PRIMARY KEY(participant_id, seq));
)sql";

}  // namespace

std::string utc_now() {
  const auto now = std::chrono::system_clock::now();
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count();
  const std::time_t secs = static_cast<std::time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1,
                tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms % 1000));
  return buf;
}

std::optional<double> utc_seconds(const std::string& iso) {
  std::tm tm{};
  int ms = 0;
  char z = 0;
  if (std::sscanf(iso.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d.%3d%c", &tm.tm_year, &tm.tm_mon, &tm.tm_mday, &tm.tm_hour,
                  &tm.tm_min, &tm.tm_sec, &ms, &z) != 8 || z != 'Z') {
    return std::nullopt;
  }
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  return static_cast<double>(timegm(&tm)) + ms / 1000.0;
}

// A prepared statement with positional binding and column reading; finalised on destruction.
class StudyDb::Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) {
      APLNAV_FAIL(std::string("study database: cannot prepare statement: ") + sqlite3_errmsg(db));
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, std::int64_t v) {
    check(sqlite3_bind_int64(stmt_, i, v));
    return *this;
  }
  Statement& bind(int i, int v) { return bind(i, static_cast<std::int64_t>(v)); }
  Statement& bind(int i, double v) {
    check(sqlite3_bind_double(stmt_, i, v));
    return *this;
  }
  Statement& bind(int i, const std::string& v) {
    check(sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
    return *this;
  }
  Statement& bind_blob(int i, const std::vector<std::uint8_t>& v) {
    // an empty blob is a zero-length blob, not NULL
    check(v.empty() ? sqlite3_bind_zeroblob(stmt_, i, 0)
                    : sqlite3_bind_blob(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
    return *this;
  }

  // Steps once: true if a row is available.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    last_error_ = rc;
    // the file or the disk (locked, full, corrupt): for the researcher to fix
    throw InputError(where() + sqlite3_errmsg(db_));
  }
  // Steps a write; false (instead of throwing) on a uniqueness or primary-key conflict.
  bool step_insert() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_DONE) return true;
    if (sqlite3_extended_errcode(db_) == SQLITE_CONSTRAINT_UNIQUE ||
        sqlite3_extended_errcode(db_) == SQLITE_CONSTRAINT_PRIMARYKEY) {
      return false;
    }
    throw InputError(where() + sqlite3_errmsg(db_));
  }

  std::int64_t int64(int col) const { return sqlite3_column_int64(stmt_, col); }
  int integer(int col) const { return sqlite3_column_int(stmt_, col); }
  double real(int col) const { return sqlite3_column_double(stmt_, col); }
  std::string text(int col) const {
    const auto* p = sqlite3_column_text(stmt_, col);
    return p ? std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col)))
             : std::string();
  }
  std::vector<std::uint8_t> blob(int col) const {
    const auto* p = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt_, col));
    return p ? std::vector<std::uint8_t>(p, p + sqlite3_column_bytes(stmt_, col)) : std::vector<std::uint8_t>();
  }

 private:
  // "study database FILE: " for messages
  std::string where() const {
    const char* file = sqlite3_db_filename(db_, "main");
    return std::string("study database ") + (file ? file : "") + ": ";
  }
  void check(int rc) {
    if (rc != SQLITE_OK) APLNAV_FAIL(std::string("study database: bind: ") + sqlite3_errmsg(db_));
  }
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  int last_error_ = 0;
};

ServeLock::ServeLock(const std::string& db_path) : path_(db_path + ".serve-lock") {
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw InputError(db_path + ": cannot make the lock file '" + path_ + "' (" + std::strerror(errno) +
                     "); give --db a file in a writable folder");
  }
  // an open-file-description lock (Linux): like flock(2) it belongs to this descriptor, so a second
  // lock in the same process conflicts too, and closing another descriptor of the file keeps it
  struct flock whole {};
  whole.l_type = F_WRLCK;
  whole.l_whence = SEEK_SET;
  if (::fcntl(fd_, F_OFD_SETLK, &whole) != 0) {
    const int err = errno;
    // what the holder wrote: "pid P since TIME"
    char buf[128] = {0};
    const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
    std::string holder = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
    while (!holder.empty() && (holder.back() == '\n' || holder.back() == '\r')) holder.pop_back();
    ::close(fd_);
    fd_ = -1;
    if (err == EAGAIN || err == EACCES) {
      throw InputError(db_path + ": the study database is already served by another aplnav serve" +
                       (holder.empty() ? std::string() : " (" + holder + ")") +
                       "; stop that server first, or give --db another file");
    }
    throw InputError(db_path + ": cannot lock '" + path_ + "' (" + std::strerror(err) + ")");
  }
  // who holds it now, for the next one's message
  char text[128];
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char when[32];
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &tm);
  const int len = std::snprintf(text, sizeof text, "pid %ld since %s\n", static_cast<long>(::getpid()), when);
  if (::ftruncate(fd_, 0) == 0 && len > 0) {
    // the text is a courtesy for the next message: the lock holds without it
    [[maybe_unused]] const ssize_t written = ::pwrite(fd_, text, static_cast<std::size_t>(len), 0);
  }
}

ServeLock::~ServeLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

StudyDb::StudyDb(const std::string& path) : path_(path) {
  // open the file and refuse anything that is not our database
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                      nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw InputError(path + ": cannot open the study database (" + msg +
                     "); give --db a writable file path");
  }
  sqlite3_busy_timeout(db_, 5000);
  try {
    exec("PRAGMA foreign_keys = ON");
    exec("PRAGMA journal_mode = WAL");
    exec("PRAGMA synchronous = FULL");
    // a withdrawn participant's rows are overwritten where they lay, not only unlinked
    exec("PRAGMA secure_delete = ON");
    exec("BEGIN IMMEDIATE");
    exec(kSchema);
    Statement get(db_, "SELECT value FROM meta WHERE key = 'schema_version'");
    if (get.step()) {
      const std::string version = get.text(0);
      if (version != std::to_string(kSchemaVersion)) {
        exec("ROLLBACK");
        throw InputError(path + ": study database has schema version " + version + ", this aplnav reads version " +
                         std::to_string(kSchemaVersion) + "; use a new --db file");
      }
    } else {
      Statement put(db_, "INSERT INTO meta(key, value) VALUES('schema_version', ?)");
      put.bind(1, std::to_string(kSchemaVersion)).step();
    }
    exec("COMMIT");
  } catch (const std::exception& e) {
    const int code = sqlite3_errcode(db_);
    sqlite3_close(db_);
    db_ = nullptr;
    if (code == SQLITE_BUSY || code == SQLITE_LOCKED) {
      throw InputError(path + ": the study database is locked by another process (a write transaction held for "
                       "more than 5 s: another aplnav serve, a study export or an SQLite tool on the same file); "
                       "stop that process and try again");
    }
    if (dynamic_cast<const InputError*>(&e)) throw;
    throw InputError(path + ": not a usable study database (" + e.what() + "); give --db a new file or one "
                     "written by aplnav serve");
  }
}

StudyDb::~StudyDb() { sqlite3_close(db_); }

void StudyDb::exec(const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : sqlite3_errmsg(db_);
    sqlite3_free(err);
    throw InputError(path_ + ": study database: " + msg);
  }
}

// savepoints, so that transactions nest (a questionnaire saved inside a phase change)
StudyDb::Transaction::Transaction(StudyDb& db) : db_(db), lock_(db.mutex_) { db_.exec("SAVEPOINT tx"); }

StudyDb::Transaction::~Transaction() {
  if (!done_) {
    try {
      db_.exec("ROLLBACK TO tx");
      db_.exec("RELEASE tx");
    } catch (...) {
      // nothing to do: the transaction is gone either way
    }
  }
}

void StudyDb::Transaction::commit() {
  db_.exec("RELEASE tx");
  done_ = true;
}

namespace {
constexpr const char* kParticipantColumns =
    "id, code, token, world, seed, phase, created_at, consent_at, updated_at, "
    "(SELECT version FROM participant_consent WHERE participant_id = participants.id), "
    "(SELECT condition FROM participant_condition WHERE participant_id = participants.id)";
}

std::string consent_version(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[24];
  std::snprintf(buf, sizeof buf, "c%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string StudyDb::store_consent_text(const std::string& text) {
  std::lock_guard lock(mutex_);
  const std::string version = consent_version(text);
  Statement s(db_, "INSERT OR IGNORE INTO consent_texts(version, text, first_shown_at) VALUES(?, ?, ?)");
  s.bind(1, version).bind(2, text).bind(3, utc_now()).step();
  return version;
}

std::vector<ConsentText> StudyDb::consent_texts() {
  std::lock_guard lock(mutex_);
  Statement s(db_, "SELECT version, text, first_shown_at FROM consent_texts ORDER BY rowid");
  std::vector<ConsentText> out;
  while (s.step()) out.push_back({s.text(0), s.text(1), s.text(2)});
  return out;
}

#define APLNAV_READ_PARTICIPANT(s)                                                                        \
  ParticipantRecord {                                                                                     \
    (s).int64(0), (s).text(1), (s).text(2), (s).text(3), static_cast<std::uint64_t>((s).int64(4)), (s).text(5), \
        (s).text(6), (s).text(7), (s).text(8), (s).text(9), (s).text(10)                                  \
  }

std::optional<ParticipantRecord> StudyDb::create_participant(const std::string& code, const std::string& token,
                                                             const std::string& world, std::uint64_t seed,
                                                             const std::string& phase,
                                                             const std::string& consent_version,
                                                             const std::string& condition) {
  Transaction tx(*this);
  const std::string now = utc_now();
  Statement s(db_,
              "INSERT INTO participants(code, token, world, seed, phase, created_at, consent_at, updated_at) "
              "VALUES(?, ?, ?, ?, ?, ?, ?, ?)");
  s.bind(1, code).bind(2, token).bind(3, world).bind(4, static_cast<std::int64_t>(seed)).bind(5, phase);
  s.bind(6, now).bind(7, now).bind(8, now);
  if (!s.step_insert()) return std::nullopt;
  const std::int64_t id = sqlite3_last_insert_rowid(db_);
  if (!consent_version.empty()) {
    Statement c(db_, "INSERT INTO participant_consent(participant_id, version, consented_at) VALUES(?, ?, ?)");
    c.bind(1, id).bind(2, consent_version).bind(3, now).step();
  }
  if (!condition.empty()) {
    Statement c(db_, "INSERT INTO participant_condition(participant_id, condition) VALUES(?, ?)");
    c.bind(1, id).bind(2, condition).step();
  }
  tx.commit();
  return participant(id);
}

std::optional<ParticipantRecord> StudyDb::participant_by_token(const std::string& token) {
  std::lock_guard lock(mutex_);
  Statement s(db_, (std::string("SELECT ") + kParticipantColumns + " FROM participants WHERE token = ?").c_str());
  s.bind(1, token);
  if (!s.step()) return std::nullopt;
  return APLNAV_READ_PARTICIPANT(s);
}

std::optional<ParticipantRecord> StudyDb::participant_by_code(const std::string& code) {
  std::lock_guard lock(mutex_);
  Statement s(db_, (std::string("SELECT ") + kParticipantColumns + " FROM participants WHERE code = ?").c_str());
  s.bind(1, code);
  if (!s.step()) return std::nullopt;
  return APLNAV_READ_PARTICIPANT(s);
}

std::optional<ParticipantRecord> StudyDb::participant(std::int64_t id) {
  std::lock_guard lock(mutex_);
  Statement s(db_, (std::string("SELECT ") + kParticipantColumns + " FROM participants WHERE id = ?").c_str());
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return APLNAV_READ_PARTICIPANT(s);
}

std::vector<ParticipantRecord> StudyDb::participants() {
  std::lock_guard lock(mutex_);
  Statement s(db_, (std::string("SELECT ") + kParticipantColumns + " FROM participants ORDER BY id").c_str());
  std::vector<ParticipantRecord> out;
  while (s.step()) out.push_back(APLNAV_READ_PARTICIPANT(s));
  return out;
}

#undef APLNAV_READ_PARTICIPANT

void StudyDb::set_phase(std::int64_t participant_id, const std::string& phase) {
  std::lock_guard lock(mutex_);
  Statement s(db_, "UPDATE participants SET phase = ?, updated_at = ? WHERE id = ?");
  s.bind(1, phase).bind(2, utc_now()).bind(3, participant_id).step();
}

int StudyDb::save_rules(std::int64_t participant_id, const std::string& rules_yaml, const std::string& rules_json,
                        bool submitted) {
  std::lock_guard lock(mutex_);
  Statement next(db_, "SELECT COALESCE(MAX(revision), 0) + 1 FROM rule_sets WHERE participant_id = ?");
  next.bind(1, participant_id).step();
  const int revision = next.integer(0);
  Statement s(db_,
              "INSERT INTO rule_sets(participant_id, revision, rules_yaml, rules_json, submitted, created_at) "
              "VALUES(?, ?, ?, ?, ?, ?)");
  s.bind(1, participant_id).bind(2, revision).bind(3, rules_yaml).bind(4, rules_json).bind(5, submitted ? 1 : 0);
  s.bind(6, utc_now()).step();
  return revision;
}

namespace {
constexpr const char* kRuleColumns = "participant_id, revision, rules_yaml, rules_json, submitted, created_at";
}

std::optional<RuleSetRecord> StudyDb::latest_rules(std::int64_t participant_id) {
  std::lock_guard lock(mutex_);
  Statement s(db_, (std::string("SELECT ") + kRuleColumns +
                    " FROM rule_sets WHERE participant_id = ? ORDER BY revision DESC LIMIT 1")
                       .c_str());
  s.bind(1, participant_id);
  if (!s.step()) return std::nullopt;
  return RuleSetRecord{s.int64(0), s.integer(1), s.text(2), s.text(3), s.integer(4) != 0, s.text(5)};
}

std::optional<RuleSetRecord> StudyDb::submitted_rules(std::int64_t participant_id) {
  std::lock_guard lock(mutex_);
  Statement s(db_, (std::string("SELECT ") + kRuleColumns +
                    " FROM rule_sets WHERE participant_id = ? AND submitted = 1 ORDER BY revision DESC LIMIT 1")
                       .c_str());
  s.bind(1, participant_id);
  if (!s.step()) return std::nullopt;
  return RuleSetRecord{s.int64(0), s.integer(1), s.text(2), s.text(3), s.integer(4) != 0, s.text(5)};
}

bool StudyDb::save_query(const QueryRecord& q) {
  std::lock_guard lock(mutex_);
  Statement s(db_,
              "INSERT INTO queries(participant_id, iteration, task, query_json, image_png, compute_ms, created_at) "
              "VALUES(?, ?, ?, ?, ?, ?, ?)");
  s.bind(1, q.participant_id).bind(2, q.iteration).bind(3, q.task).bind(4, q.query_json).bind_blob(5, q.image_png);
  s.bind(6, q.compute_ms).bind(7, q.created_at.empty() ? utc_now() : q.created_at);
  return s.step_insert();
}

std::optional<QueryRecord> StudyDb::query(std::int64_t participant_id, int iteration, bool with_image) {
  std::lock_guard lock(mutex_);
  Statement s(db_, with_image ? "SELECT task, query_json, compute_ms, created_at, image_png FROM queries "
                                "WHERE participant_id = ? AND iteration = ?"
                              : "SELECT task, query_json, compute_ms, created_at FROM queries "
                                "WHERE participant_id = ? AND iteration = ?");
  s.bind(1, participant_id).bind(2, iteration);
  if (!s.step()) return std::nullopt;
  QueryRecord q{participant_id, iteration, s.text(0), s.text(1), {}, s.real(2), s.text(3)};
  if (with_image) q.image_png = s.blob(4);
  return q;
}

std::vector<QueryRecord> StudyDb::queries(std::int64_t participant_id) {
  std::lock_guard lock(mutex_);
  Statement s(db_, "SELECT iteration, task, query_json, compute_ms, created_at FROM queries "
                   "WHERE participant_id = ? ORDER BY iteration");
  s.bind(1, participant_id);
  std::vector<QueryRecord> out;
  while (s.step()) out.push_back({participant_id, s.integer(0), s.text(1), s.text(2), {}, s.real(3), s.text(4)});
  return out;
}

bool StudyDb::save_answer(const AnswerRecord& a) {
  std::lock_guard lock(mutex_);
  Statement s(db_,
              "INSERT INTO answers(participant_id, iteration, choice, rating_a, rating_b, reason, answered_at) "
              "VALUES(?, ?, ?, ?, ?, ?, ?)");
  s.bind(1, a.participant_id).bind(2, a.iteration).bind(3, a.choice).bind(4, a.rating_a).bind(5, a.rating_b);
  s.bind(6, a.reason).bind(7, a.answered_at.empty() ? utc_now() : a.answered_at);
  return s.step_insert();
}

std::vector<AnswerRecord> StudyDb::answers(std::int64_t participant_id) {
  std::lock_guard lock(mutex_);
  Statement s(db_, "SELECT iteration, choice, rating_a, rating_b, reason, answered_at FROM answers "
                   "WHERE participant_id = ? ORDER BY iteration");
  s.bind(1, participant_id);
  std::vector<AnswerRecord> out;
  while (s.step()) {
    out.push_back({participant_id, s.integer(0), s.text(1), s.integer(2), s.integer(3), s.text(4), s.text(5)});
  }
  return out;
}

bool StudyDb::save_questionnaire(std::int64_t participant_id, const std::string& questionnaire,
                                 const std::vector<std::pair<std::string, int>>& items) {
  Transaction tx(*this);
  const std::string now = utc_now();
  Statement seq(db_, "SELECT COALESCE(MAX(seq), 0) FROM questionnaire_answers WHERE participant_id = ?");
  seq.bind(1, participant_id).step();
  std::int64_t n = seq.int64(0);
  for (const auto& [item, value] : items) {
    Statement s(db_,
                "INSERT INTO questionnaire_answers(participant_id, questionnaire, item, value, answered_at, seq) "
                "VALUES(?, ?, ?, ?, ?, ?)");
    s.bind(1, participant_id).bind(2, questionnaire).bind(3, item).bind(4, value).bind(5, now).bind(6, ++n);
    if (!s.step_insert()) return false;  // rolled back by tx
  }
  tx.commit();
  return true;
}

std::vector<QuestionnaireItem> StudyDb::questionnaire(std::int64_t participant_id) {
  std::lock_guard lock(mutex_);
  Statement s(db_, "SELECT questionnaire, item, value, answered_at FROM questionnaire_answers "
                   "WHERE participant_id = ? ORDER BY seq");
  s.bind(1, participant_id);
  std::vector<QuestionnaireItem> out;
  while (s.step()) out.push_back({s.text(0), s.text(1), s.integer(2), s.text(3)});
  return out;
}

void StudyDb::append_session_record(std::int64_t participant_id, const std::string& record) {
  std::lock_guard lock(mutex_);
  Statement s(db_, "INSERT INTO session_records(participant_id, seq, record) VALUES(?, "
                   "(SELECT COALESCE(MAX(seq), 0) + 1 FROM session_records WHERE participant_id = ?), ?)");
  s.bind(1, participant_id).bind(2, participant_id).bind(3, record).step();
}

std::vector<std::string> StudyDb::session_records(std::int64_t participant_id) {
  std::lock_guard lock(mutex_);
  Statement s(db_, "SELECT record FROM session_records WHERE participant_id = ? ORDER BY seq");
  s.bind(1, participant_id);
  std::vector<std::string> out;
  while (s.step()) out.push_back(s.text(0));
  return out;
}

// --- conditions, withdrawals and the experimenter's view

void StudyDb::define_condition(const std::string& name, const std::string& settings) {
  Transaction tx(*this);
  Statement get(db_, "SELECT settings, (SELECT COUNT(*) FROM participant_condition WHERE condition = ?1) "
                     "FROM conditions WHERE name = ?1");
  get.bind(1, name);
  if (get.step()) {
    const std::string stored = get.text(0);
    const std::int64_t in_it = get.int64(1);
    if (stored == settings) return;
    if (in_it > 0) {
      throw InputError(path_ + ": condition '" + name + "' has " + std::to_string(in_it) +
                       " participant(s) who ran with " + stored + ", not " + settings +
                       "; a condition's settings cannot change during a study (give the new settings a new name)");
    }
    Statement put(db_, "UPDATE conditions SET settings = ?, defined_at = ? WHERE name = ?");
    put.bind(1, settings).bind(2, utc_now()).bind(3, name).step();
  } else {
    Statement put(db_, "INSERT INTO conditions(name, settings, defined_at) VALUES(?, ?, ?)");
    put.bind(1, name).bind(2, settings).bind(3, utc_now()).step();
  }
  tx.commit();
}

void StudyDb::store_condition_scenario(const std::string& name, const std::string& scenario) {
  std::lock_guard lock(mutex_);
  Statement get(db_, "SELECT scenario FROM condition_scenarios WHERE name = ?");
  get.bind(1, name);
  if (get.step() && get.text(0) == scenario) return;
  Statement put(db_, "INSERT OR REPLACE INTO condition_scenarios(name, scenario, defined_at) VALUES(?, ?, ?)");
  put.bind(1, name).bind(2, scenario).bind(3, utc_now()).step();
}

std::optional<std::string> StudyDb::condition_scenario(const std::string& name) {
  std::lock_guard lock(mutex_);
  Statement s(db_, "SELECT scenario FROM condition_scenarios WHERE name = ?");
  s.bind(1, name);
  if (!s.step()) return std::nullopt;
  return s.text(0);
}

std::vector<ConditionRecord> StudyDb::conditions() {
  std::lock_guard lock(mutex_);
  Statement s(db_, "SELECT name, settings, defined_at, "
                   "(SELECT COUNT(*) FROM participant_condition WHERE condition = conditions.name) "
                   "FROM conditions ORDER BY rowid");
  std::vector<ConditionRecord> out;
  while (s.step()) out.push_back({s.text(0), s.text(1), s.text(2), static_cast<int>(s.int64(3))});
  return out;
}

std::int64_t StudyDb::arrivals() {
  std::lock_guard lock(mutex_);
  Statement s(db_, "SELECT (SELECT COUNT(*) FROM participants) + (SELECT COUNT(*) FROM withdrawals)");
  APLNAV_DEMAND(s.step());
  return s.int64(0);
}

std::optional<WithdrawalRecord> StudyDb::withdrawal(const std::string& code) {
  std::lock_guard lock(mutex_);
  Statement s(db_, "SELECT code, condition, phase, registered_at, withdrawn_at FROM withdrawals WHERE code = ?");
  s.bind(1, code);
  if (!s.step()) return std::nullopt;
  return WithdrawalRecord{s.text(0), s.text(1), s.text(2), s.text(3), s.text(4)};
}

std::vector<WithdrawalRecord> StudyDb::withdrawals() {
  std::lock_guard lock(mutex_);
  Statement s(db_, "SELECT code, condition, phase, registered_at, withdrawn_at FROM withdrawals ORDER BY rowid");
  std::vector<WithdrawalRecord> out;
  while (s.step()) out.push_back({s.text(0), s.text(1), s.text(2), s.text(3), s.text(4)});
  return out;
}

bool StudyDb::replace_token(std::int64_t participant_id, const std::string& token) {
  std::lock_guard lock(mutex_);
  Statement s(db_, "UPDATE participants SET token = ? WHERE id = ?");
  s.bind(1, token).bind(2, participant_id);
  if (!s.step_insert()) return false;
  return sqlite3_changes(db_) == 1;
}

bool StudyDb::withdraw(std::int64_t participant_id) {
  {
    Transaction tx(*this);
    const auto p = participant(participant_id);
    if (!p) return false;
    Statement w(db_, "INSERT OR REPLACE INTO withdrawals(code, condition, phase, registered_at, withdrawn_at) "
                     "VALUES(?, ?, ?, ?, ?)");
    w.bind(1, p->code).bind(2, p->condition).bind(3, p->phase).bind(4, p->created_at).bind(5, utc_now()).step();
    // children before the participant (foreign keys)
    for (const char* sql : {"DELETE FROM answers WHERE participant_id = ?", "DELETE FROM queries WHERE participant_id = ?",
                            "DELETE FROM rule_sets WHERE participant_id = ?",
                            "DELETE FROM questionnaire_answers WHERE participant_id = ?",
                            "DELETE FROM session_records WHERE participant_id = ?",
                            "DELETE FROM participant_consent WHERE participant_id = ?",
                            "DELETE FROM participant_condition WHERE participant_id = ?",
                            "DELETE FROM participants WHERE id = ?"}) {
      Statement d(db_, sql);
      d.bind(1, participant_id).step();
    }
    tx.commit();
  }
  // the deleted pages out of the write-ahead log too (secure_delete overwrote them in the file)
  std::lock_guard lock(mutex_);
  sqlite3_wal_checkpoint_v2(db_, nullptr, SQLITE_CHECKPOINT_TRUNCATE, nullptr, nullptr);
  return true;
}

std::vector<ParticipantActivity> StudyDb::activity() {
  std::lock_guard lock(mutex_);
  Statement s(db_, (std::string("SELECT ") + kParticipantColumns +
                    ", (SELECT COUNT(*) FROM answers WHERE participant_id = participants.id), "
                    "MAX(updated_at, "
                    "  IFNULL((SELECT MAX(answered_at) FROM answers WHERE participant_id = participants.id), ''), "
                    "  IFNULL((SELECT MAX(created_at) FROM rule_sets WHERE participant_id = participants.id), ''), "
                    "  IFNULL((SELECT MAX(answered_at) FROM questionnaire_answers "
                    "          WHERE participant_id = participants.id), '')) "
                    "FROM participants ORDER BY id")
                       .c_str());
  std::vector<ParticipantActivity> out;
  while (s.step()) {
    ParticipantActivity a;
    a.participant = ParticipantRecord{s.int64(0), s.text(1), s.text(2), s.text(3),
                                      static_cast<std::uint64_t>(s.int64(4)), s.text(5), s.text(6), s.text(7),
                                      s.text(8), s.text(9), s.text(10)};
    a.answers = static_cast<int>(s.int64(11));
    a.last_activity_at = s.text(12);
    out.push_back(std::move(a));
  }
  return out;
}

}  // namespace aplnav::study
