#include "robohop/storage/index_table.h"

#include <filesystem>
#include <system_error>

#include "robohop/core/error.h"
#include "robohop/storage/map_tables.h"

namespace robohop::storage_internal {

namespace {
constexpr const char* kCreate =
    "CREATE TABLE IF NOT EXISTS retrieval_indexes(name TEXT NOT NULL, chunk INTEGER NOT NULL, "
    "fingerprint TEXT NOT NULL, bytes BLOB NOT NULL, PRIMARY KEY(name, chunk))";
}  // namespace

bool HasIndexTable(Database& db) {
  return db.QueryInt("SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'retrieval_indexes'",
                     "reading the schema") > 0;
}

std::optional<StoredIndexBlob> ReadIndexBlob(Database& db, const std::string& name) {
  if (!HasIndexTable(db)) return std::nullopt;
  std::error_code ec;
  const auto file_size = std::filesystem::file_size(db.path(), ec);
  Statement st(db, "SELECT chunk, fingerprint, bytes FROM retrieval_indexes WHERE name = ? ORDER BY chunk",
               "reading the stored retrieval index");
  st.BindText(1, name);
  std::optional<StoredIndexBlob> out;
  std::int64_t next = 0;
  while (st.Step()) {
    const std::int64_t chunk = st.ColumnInt(0);
    const std::string fingerprint = st.ColumnText(1);
    if (chunk != next)
      ThrowCorrupt(db, "retrieval index '" + name + "' has chunk " + std::to_string(chunk) + " where chunk " +
                           std::to_string(next) + " belongs");
    if (!out) {
      out = StoredIndexBlob{name, fingerprint, {}};
    } else if (fingerprint != out->fingerprint) {
      ThrowCorrupt(db, "retrieval index '" + name + "': its chunks disagree on what it indexes");
    }
    std::size_t size = 0;
    const auto* p = static_cast<const std::uint8_t*>(st.ColumnBlob(2, &size));
    if (!ec && out->bytes.size() + size > file_size)
      ThrowCorrupt(db, "retrieval index '" + name + "' claims more bytes than the file holds");
    out->bytes.insert(out->bytes.end(), p, p + size);
    ++next;
  }
  return out;
}

std::vector<std::string> ReadIndexBlobNames(Database& db) {
  std::vector<std::string> names;
  if (!HasIndexTable(db)) return names;
  Statement st(db, "SELECT DISTINCT name FROM retrieval_indexes ORDER BY name", "reading the stored indexes");
  while (st.Step()) names.push_back(st.ColumnText(0));
  return names;
}

void WriteIndexBlob(Database& db, const StoredIndexBlob& blob) {
  Require(!blob.name.empty(), "a stored retrieval index needs a name");
  db.Execute(kCreate, "creating the retrieval index table");
  {
    Statement del(db, "DELETE FROM retrieval_indexes WHERE name = ?", "replacing the stored retrieval index");
    del.BindText(1, blob.name);
    del.Step();
  }
  Statement ins(db, "INSERT INTO retrieval_indexes(name, chunk, fingerprint, bytes) VALUES (?, ?, ?, ?)",
                "writing the stored retrieval index");
  std::size_t at = 0;
  std::int64_t chunk = 0;
  do {
    const std::size_t n = std::min(kIndexChunkBytes, blob.bytes.size() - at);
    ins.BindText(1, blob.name);
    ins.BindInt(2, chunk++);
    ins.BindText(3, blob.fingerprint);
    ins.BindBlob(4, blob.bytes.data() + at, n);
    ins.Step();
    ins.Reset();
    at += n;
  } while (at < blob.bytes.size());
}

void DropIndexBlobs(Database& db) {
  if (HasIndexTable(db)) db.Execute("DELETE FROM retrieval_indexes", "dropping the stored retrieval indexes");
}

}  // namespace robohop::storage_internal
