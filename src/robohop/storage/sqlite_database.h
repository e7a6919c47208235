// Private to the storage module (not a public header; nothing outside
// src/robohop/storage includes it): thin RAII wrappers over the sqlite3 C API
// whose every failure is a robohop::Error naming the database file, plus the
// little-endian blob codecs the map schema uses.
#pragma once

#include <cstddef>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace robohop::storage_internal {

// "map file '<path>'": how every storage error names the file.
inline std::string FileName(const std::string& path) { return "map file '" + path + "'"; }

// One connection. Not thread-safe: use from one thread at a time.
class Database {
 public:
  // Opens `path` read-only (never creates it) or read-write (creates it when
  // missing). Throws Error naming the file. `busy_timeout_ms` > 0: how long
  // one wait for another connection's lock may last; `on_wait` (may be
  // empty) hears once per wait that lasts over a second. A read-only open of
  // a file with a -journal or -wal beside it first calls RollBackHotJournal
  // when the file and its folder are writable. Read-write connections never
  // spill their cache into the file before COMMIT: a spill needs the
  // exclusive lock, and SQLite retries it, each time through the whole busy
  // timeout, while a reader holds its lock (an append then waited forever).
  Database(const std::string& path, bool read_only, int busy_timeout_ms,
           std::function<void(const std::string&)> on_wait = {});
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  sqlite3* handle() const { return db_; }
  const std::string& path() const { return path_; }
  bool read_only() const { return read_only_; }

  // Runs one or more statements that return no rows.
  void Execute(const std::string& sql, const std::string& context);
  // Runs a query returning one integer (e.g. "PRAGMA user_version").
  std::int64_t QueryInt(const std::string& sql, const std::string& context);

  // Throws an Error for SQLite result code `rc`, naming the file, what was
  // being done (`context`) and a plain-words reason (not a database, corrupt,
  // locked, ...).
  [[noreturn]] void Fail(int rc, const std::string& context) const;

  // What the connection is doing, for messages about waits ("committing").
  void set_activity(const std::string* context) { activity_ = context; }

 private:
  static int OnBusy(void* self, int count);

  sqlite3* db_ = nullptr;
  std::string path_;
  bool read_only_ = false;
  int busy_timeout_ms_ = 0;
  std::function<void(const std::string&)> on_wait_;
  const std::string* activity_ = nullptr;
  std::chrono::steady_clock::time_point wait_start_;
  bool wait_announced_ = false;
};

// When a -journal or -wal file lies beside the database `path`, opens it
// read-write once and reads its header, which makes SQLite roll a hot
// journal (one left by a killed writer: no live connection holds its lock)
// back into the file, restoring its last commit. A journal of a live writer
// is not hot and is left alone. Errors are ignored (the caller's own open
// reports them); waits at most `busy_timeout_ms` for another connection's
// lock. Returns whether a side file was present.
bool RollBackHotJournal(const std::string& path, int busy_timeout_ms);

// A prepared statement, reused across rows with Bind*/Step/Reset.
class Statement {
 public:
  Statement(Database& db, const char* sql, std::string context);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Parameters are 1-based, as in SQLite.
  void BindInt(int index, std::int64_t value);
  void BindReal(int index, double value);
  void BindText(int index, const std::string& value);  // copied
  // Binds `size` bytes (may be 0: an empty, non-NULL blob). The bytes must
  // stay alive until the next Reset().
  void BindBlob(int index, const void* data, std::size_t size);

  // Returns true when a row is available, false when the statement is done.
  bool Step();
  // Resets the statement for the next row, clearing its bindings unless
  // `clear_bindings` is false (a caller that binds every parameter again).
  void Reset(bool clear_bindings = true);

  // Columns are 0-based.
  std::int64_t ColumnInt(int col) const;
  double ColumnReal(int col) const;
  std::string ColumnText(int col) const;
  // Pointer and size of a blob column; valid until the next Step/Reset.
  const void* ColumnBlob(int col, std::size_t* size) const;

 private:
  Database& db_;
  sqlite3_stmt* stmt_ = nullptr;
  std::string context_;
};

// BEGIN (deferred, for reads) or BEGIN IMMEDIATE (for writes, so a lock
// conflict shows up at once). Rolls back in the destructor unless Commit()
// was called. Declare it before the statements used inside it.
class Transaction {
 public:
  Transaction(Database& db, bool write);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void Commit();

 private:
  Database& db_;
  bool active_ = true;
};

// Little-endian encodings of uint32 and float arrays, for blob columns.
// EncodeLittleEndian returns a pointer to `n` little-endian values: `data`
// itself on little-endian hosts, else a byte-swapped copy kept in `scratch`.
const void* EncodeLittleEndian(const std::uint32_t* data, std::size_t n,
                               std::vector<std::uint32_t>& scratch);
const void* EncodeLittleEndian(const float* data, std::size_t n, std::vector<float>& scratch);
// Copies `n` little-endian values from `bytes` (unaligned is fine) to `out`.
void DecodeLittleEndian(const void* bytes, std::size_t n, std::uint32_t* out);
void DecodeLittleEndian(const void* bytes, std::size_t n, float* out);

}  // namespace robohop::storage_internal
