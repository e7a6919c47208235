#include "robohop/storage/sqlite_database.h"

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <thread>

#include <sqlite3.h>

#include "robohop/core/error.h"
#include "robohop/storage/fault_vfs.h"

namespace robohop::storage_internal {
namespace {

template <class T>
const void* Encode(const T* data, std::size_t n, std::vector<T>& scratch) {
  static_assert(sizeof(T) == 4);
  if constexpr (std::endian::native == std::endian::little) {
    return data;
  } else {
    scratch.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t v;
      std::memcpy(&v, data + i, 4);
      v = ((v & 0xffu) << 24) | ((v & 0xff00u) << 8) | ((v >> 8) & 0xff00u) | (v >> 24);
      std::memcpy(scratch.data() + i, &v, 4);
    }
    return scratch.data();
  }
}

template <class T>
void Decode(const void* bytes, std::size_t n, T* out) {
  static_assert(sizeof(T) == 4);
  if (n == 0) return;
  std::memcpy(out, bytes, n * 4);
  if constexpr (std::endian::native != std::endian::little) {
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t v;
      std::memcpy(&v, out + i, 4);
      v = ((v & 0xffu) << 24) | ((v & 0xff00u) << 8) | ((v >> 8) & 0xff00u) | (v >> 24);
      std::memcpy(out + i, &v, 4);
    }
  }
}

// Process-wide settings, before SQLite's first use: no memory statistics
// (robohop reads none; with them every sqlite3_malloc and sqlite3_free takes a
// global mutex). Where SQLite was already initialized (by another library in
// the process) sqlite3_config refuses and the defaults stay: only slower.
void ConfigureSqliteOnce() {
  static std::once_flag once;
  std::call_once(once, [] { sqlite3_config(SQLITE_CONFIG_MEMSTATUS, 0); });
}

bool HasSideFile(const std::string& path) {
  std::error_code ec;
  return std::filesystem::exists(path + "-journal", ec) || std::filesystem::exists(path + "-wal", ec);
}

// Whether this process may write `path` and create files beside it (SQLite
// deletes the journal after rolling it back).
bool Writable(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  return access(path.c_str(), W_OK) == 0 &&
         access(parent.empty() ? "." : parent.c_str(), W_OK) == 0;
}

}  // namespace

bool RollBackHotJournal(const std::string& path, int busy_timeout_ms) {
  if (!HasSideFile(path)) return false;
  ConfigureSqliteOnce();
  InstallFaultVfsIfEnabled();
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) == SQLITE_OK) {
    sqlite3_busy_timeout(db, busy_timeout_ms);
    sqlite3_exec(db, "SELECT count(*) FROM sqlite_master", nullptr, nullptr, nullptr);
  }
  sqlite3_close(db);
  return true;
}

int Database::OnBusy(void* self, int count) {
  auto* db = static_cast<Database*>(self);
  const auto now = std::chrono::steady_clock::now();
  if (count == 0) {
    db->wait_start_ = now;
    db->wait_announced_ = false;
  }
  const auto waited =
      std::chrono::duration_cast<std::chrono::milliseconds>(now - db->wait_start_).count();
  if (waited >= db->busy_timeout_ms_) return 0;  // SQLITE_BUSY: Fail says what happened
  if (!db->wait_announced_ && waited >= 1000) {
    db->wait_announced_ = true;
    if (db->on_wait_)
      db->on_wait_("waiting for another connection to " + FileName(db->path_) +
                   (db->read_only_ ? " to finish committing" : " (a reader's open transaction or a writer) to let go of it") +
                   (db->activity_ ? " (while " + *db->activity_ + ")" : std::string()) +
                   "; giving up after " + std::to_string(db->busy_timeout_ms_) + " ms");
  }
  const auto left = db->busy_timeout_ms_ - waited;
  std::this_thread::sleep_for(std::chrono::milliseconds(std::min<long long>(count < 10 ? 5 : 50, left)));
  return 1;
}

Database::Database(const std::string& path, bool read_only, int busy_timeout_ms,
                   std::function<void(const std::string&)> on_wait)
    : path_(path), read_only_(read_only), busy_timeout_ms_(busy_timeout_ms),
      on_wait_(std::move(on_wait)) {
  ConfigureSqliteOnce();
  InstallFaultVfsIfEnabled();
  if (read_only && HasSideFile(path) && Writable(path))
    RollBackHotJournal(path, busy_timeout_ms);
  // NOMUTEX: a connection is used from one thread at a time (the header's
  // rule), so SQLite's per-call connection mutex only costs (a lock and an
  // unlock in every bind, step and column call: ~15% of writing a 1M-node map).
  const int flags = SQLITE_OPEN_NOMUTEX |
                    (read_only ? SQLITE_OPEN_READONLY : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE));
  const int rc = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    const std::string message = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    sqlite3_close(db_);
    db_ = nullptr;
    throw Error("cannot open " + FileName(path) + ": " + message);
  }
  sqlite3_extended_result_codes(db_, 1);
  sqlite3_busy_handler(db_, &Database::OnBusy, this);
  if (!read_only && sqlite3_db_readonly(db_, "main") == 1) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw Error(FileName(path) + " is not writable (opened for writing)");
  }
  if (!read_only) Execute("PRAGMA cache_spill = OFF", "configuring the connection");
}

Database::~Database() { sqlite3_close(db_); }

void Database::Fail(int rc, const std::string& context) const {
  const std::string detail = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
  const std::string file = FileName(path_);
  const std::string where = " (while " + context + ")";
  switch (rc & 0xff) {
    case SQLITE_NOTADB:
      throw Error(file + " is not an SQLite database, so not a robohop map" + where);
    case SQLITE_CORRUPT:
      throw Error(file + " is corrupt: " + detail + where);
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      throw Error(file + " is locked by another connection (" +
                  (read_only_ ? "a writer committing"
                              : "a reader's open transaction, or another writer") +
                  "); gave up after waiting " + std::to_string(busy_timeout_ms_) + " ms" + where +
                  (read_only_ ? "" : "; nothing was written, the map is as before"));
    case SQLITE_CANTOPEN:
      throw Error("cannot open " + file + ": " + detail + where);
    case SQLITE_READONLY:
      if (rc == SQLITE_READONLY_ROLLBACK || rc == SQLITE_READONLY_RECOVERY)
        throw Error(file + " has a hot journal ('" + path_ +
                    (rc == SQLITE_READONLY_ROLLBACK ? "-journal" : "-wal") +
                    "') left by an interrupted write, which must be rolled back before the map "
                    "can be read, but this process cannot write the file or its folder; the "
                    "last committed map is intact: make both writable and run any robohop "
                    "command on it (e.g. 'robohop info " + path_ + "') to roll it back" + where);
      throw Error(file + " cannot be written: " + detail + where);
    case SQLITE_FULL:
      throw Error(file + ": the disk is full" + where);
    default:
      throw Error(file + ": SQLite error: " + detail + where);
  }
}

void Database::Execute(const std::string& sql, const std::string& context) {
  activity_ = &context;
  const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, nullptr);
  activity_ = nullptr;
  if (rc != SQLITE_OK) Fail(rc, context);
}

std::int64_t Database::QueryInt(const std::string& sql, const std::string& context) {
  Statement stmt(*this, sql.c_str(), context);
  Require(stmt.Step(), FileName(path_) + ": no result (while " + context + ")");
  return stmt.ColumnInt(0);
}

Statement::Statement(Database& db, const char* sql, std::string context)
    : db_(db), context_(std::move(context)) {
  const int rc = sqlite3_prepare_v2(db.handle(), sql, -1, &stmt_, nullptr);
  if (rc != SQLITE_OK) db_.Fail(rc, context_);
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

void Statement::BindInt(int index, std::int64_t value) {
  const int rc = sqlite3_bind_int64(stmt_, index, value);
  if (rc != SQLITE_OK) db_.Fail(rc, context_);
}

void Statement::BindReal(int index, double value) {
  const int rc = sqlite3_bind_double(stmt_, index, value);
  if (rc != SQLITE_OK) db_.Fail(rc, context_);
}

void Statement::BindText(int index, const std::string& value) {
  const int rc = sqlite3_bind_text64(stmt_, index, value.data(), value.size(), SQLITE_TRANSIENT,
                                     SQLITE_UTF8);
  if (rc != SQLITE_OK) db_.Fail(rc, context_);
}

void Statement::BindBlob(int index, const void* data, std::size_t size) {
  // A null pointer would bind NULL; an empty blob must stay a blob.
  const int rc = size == 0 ? sqlite3_bind_zeroblob(stmt_, index, 0)
                           : sqlite3_bind_blob64(stmt_, index, data, size, SQLITE_STATIC);
  if (rc != SQLITE_OK) db_.Fail(rc, context_);
}

bool Statement::Step() {
  db_.set_activity(&context_);
  const int rc = sqlite3_step(stmt_);
  db_.set_activity(nullptr);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  db_.Fail(rc, context_);
}

void Statement::Reset(bool clear_bindings) {
  sqlite3_reset(stmt_);  // its return code repeats the last Step's, already reported
  if (clear_bindings) sqlite3_clear_bindings(stmt_);
}

std::int64_t Statement::ColumnInt(int col) const { return sqlite3_column_int64(stmt_, col); }

double Statement::ColumnReal(int col) const { return sqlite3_column_double(stmt_, col); }

std::string Statement::ColumnText(int col) const {
  const auto* text = sqlite3_column_text(stmt_, col);
  const int size = sqlite3_column_bytes(stmt_, col);
  return text ? std::string(reinterpret_cast<const char*>(text), static_cast<std::size_t>(size))
              : std::string();
}

const void* Statement::ColumnBlob(int col, std::size_t* size) const {
  const void* data = sqlite3_column_blob(stmt_, col);
  *size = static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col));
  return data;
}

Transaction::Transaction(Database& db, bool write) : db_(db) {
  db_.Execute(write ? "BEGIN IMMEDIATE" : "BEGIN", write ? "starting a write" : "starting a read");
}

Transaction::~Transaction() {
  // SQLite may already have rolled back on its own (e.g. after SQLITE_FULL).
  if (active_ && sqlite3_get_autocommit(db_.handle()) == 0)
    sqlite3_exec(db_.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
}

void Transaction::Commit() {
  db_.Execute("COMMIT", "committing");
  active_ = false;
}

const void* EncodeLittleEndian(const std::uint32_t* data, std::size_t n,
                               std::vector<std::uint32_t>& scratch) {
  return Encode(data, n, scratch);
}
const void* EncodeLittleEndian(const float* data, std::size_t n, std::vector<float>& scratch) {
  return Encode(data, n, scratch);
}
void DecodeLittleEndian(const void* bytes, std::size_t n, std::uint32_t* out) {
  Decode(bytes, n, out);
}
void DecodeLittleEndian(const void* bytes, std::size_t n, float* out) { Decode(bytes, n, out); }

}  // namespace robohop::storage_internal
