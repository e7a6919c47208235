#include "robohop/storage/sqlite_database.h"

#include <bit>
#include <cstring>

#include <sqlite3.h>

#include "robohop/core/error.h"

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

}  // namespace

Database::Database(const std::string& path, bool read_only, int busy_timeout_ms)
    : path_(path), read_only_(read_only), busy_timeout_ms_(busy_timeout_ms) {
  const int flags = read_only ? SQLITE_OPEN_READONLY : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  const int rc = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    const std::string message = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    sqlite3_close(db_);
    db_ = nullptr;
    throw Error("cannot open " + FileName(path) + ": " + message);
  }
  sqlite3_extended_result_codes(db_, 1);
  sqlite3_busy_timeout(db_, busy_timeout_ms);
  if (!read_only && sqlite3_db_readonly(db_, "main") == 1) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw Error(FileName(path) + " is not writable (opened for writing)");
  }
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
      throw Error(file + " is locked by another connection; gave up after " +
                  std::to_string(busy_timeout_ms_) + " ms" + where);
    case SQLITE_CANTOPEN:
      throw Error("cannot open " + file + ": " + detail + where);
    case SQLITE_READONLY:
      throw Error(file + " cannot be written: " + detail + where);
    case SQLITE_FULL:
      throw Error(file + ": the disk is full" + where);
    default:
      throw Error(file + ": SQLite error: " + detail + where);
  }
}

void Database::Execute(const std::string& sql, const std::string& context) {
  const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, nullptr);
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
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  db_.Fail(rc, context_);
}

void Statement::Reset() {
  sqlite3_reset(stmt_);  // its return code repeats the last Step's, already reported
  sqlite3_clear_bindings(stmt_);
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
