// A retrieval index of l2-normalized descriptors behind one interface
// (issue 28, item 1): exact (the GEMM of retrieval.h) or FAISS (any
// index_factory string: "HNSW32", "IVF1024,SQ8", "IVF4096_HNSW32,SQfp16";
// inner product, the cosine similarity of unit rows). Top-k search, size,
// memory, and bytes that name what they index (kind, dimension, count, a
// checksum of the indexed rows), so an index of another matrix is refused.
// FAISS is included by index.cc only; a build without it has the exact kind
// alone (RetrievalIndex::HasFaiss).
// Used by the Localizer (whole-map relocalization), text queries over CLIP
// vectors and the merge's frame prefilter.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "robohop/core/fields.h"
#include "robohop/core/matrix.h"
#include "robohop/localization/retrieval.h"

namespace robohop::localization {

enum class IndexKind { kExact, kFaiss };
inline constexpr fields::EnumName<IndexKind> kIndexKindNames[] = {{IndexKind::kExact, "exact"},
                                                                  {IndexKind::kFaiss, "faiss"}};
constexpr std::span<const fields::EnumName<IndexKind>> EnumNames(IndexKind) { return kIndexKindNames; }

// Whether a front end that has the map file uses the index `robohop index`
// stored in it (localization/stored_index.h): use it when it is this map's
// and current, else build one in memory with a warning; require it (refuse
// when it is missing, stale or built otherwise); ignore it.
enum class StoredIndexUse { kUse, kRequire, kIgnore };
inline constexpr fields::EnumName<StoredIndexUse> kStoredIndexUseNames[] = {
    {StoredIndexUse::kUse, "use"}, {StoredIndexUse::kRequire, "require"}, {StoredIndexUse::kIgnore, "ignore"}};
constexpr std::span<const fields::EnumName<StoredIndexUse>> EnumNames(StoredIndexUse) { return kStoredIndexUseNames; }

// Below this many rows "auto" is exact search. Measured (bench/index_scale.cc,
// docs/SCALE.md 'Retrieval index'; synthetic maps, 64-d, one thread): the
// auto factory's 50-query search is 2.0x faster than exact at 25k rows
// (recall@1 0.995) and 4.2x at 50k (0.988); from 50k on its build (0.5 s
// at 50k, 2.1 s CPU at 200k, when no stored index is current) is paid
// back within about a hundred frames.
inline constexpr int kAutoIndexThresholdNodes = 50000;

struct IndexOptions {
  // "auto": exact below auto_threshold_nodes rows, else AutoFactory(rows);
  // "exact"; or any FAISS index_factory string.
  std::string method = "auto";
  int nprobe = 16;
  int ef_search = 128;
  int auto_threshold_nodes = kAutoIndexThresholdNodes;
  StoredIndexUse stored = StoredIndexUse::kUse;

  template <class V>
  void Describe(V& v) {
    v(method, {.name = "method",
               .doc = "auto (exact below auto_threshold_nodes, else a FAISS index chosen by size), exact, or a "
                      "FAISS index_factory string (inner product: HNSW32, IVF1024,SQ8, ...)",
               .alias = "index"});
    v(nprobe, {.name = "nprobe", .range = fields::In(1, 65536), .unit = "lists", .doc = "IVF lists searched",
               .alias = "nprobe"});
    v(ef_search, {.name = "ef_search", .range = fields::In(1, 65536), .doc = "HNSW search depth (efSearch)",
                  .alias = "ef_search"});
    v(auto_threshold_nodes, {.name = "auto_threshold_nodes", .range = fields::AtLeast(0), .unit = "nodes",
                             .doc = "auto: a FAISS index from this many indexed rows on"});
    v(stored, {.name = "stored",
               .doc = "the map file's stored index (robohop index): use (when current, else built in memory "
                      "with a warning), require (refused unless current), ignore"});
  }
  // Ranges; method not empty (whether FAISS can build a factory string is
  // known when it does: Build names it).
  bool IsValid(std::string* error) const;
};

// The FAISS factory "auto" takes for `rows` rows at or above the threshold.
std::string AutoFactory(std::size_t rows);
// What Build makes of options.method for `rows` rows: "exact" or a FAISS
// factory string.
std::string ResolvedMethod(const IndexOptions& options, std::size_t rows);

class RetrievalIndex {
 public:
  // Indexes the rows of `data` (l2-normalized: each row of norm 1 within
  // 1e-3, or all zero). "auto" is exact below options.auto_threshold_nodes
  // rows (or without FAISS), else FAISS with AutoFactory(rows). Throws robohop::Error for invalid
  // options, a row that is not unit, or a factory string FAISS refuses
  // (named). An IVF factory is trained on `data` itself.
  static RetrievalIndex Build(const Matrix& data, const IndexOptions& options);
  // An index from Serialize's bytes; options.nprobe and ef_search apply
  // (kind and factory are the bytes', options.method is not looked at). Throws robohop::Error naming `what`
  // and the rule for bytes that are not an index, of another version, cut
  // short or corrupt (the checksum of the payload).
  static RetrievalIndex Load(std::span<const std::uint8_t> bytes, const IndexOptions& options,
                             const std::string& what);
  // The same, refused unless it indexes `data` (its dimension, row count
  // and checksum).
  static RetrievalIndex Load(std::span<const std::uint8_t> bytes, const Matrix& data, const IndexOptions& options,
                             const std::string& what);
  static bool HasFaiss();

  RetrievalIndex(RetrievalIndex&&) noexcept;
  RetrievalIndex& operator=(RetrievalIndex&&) noexcept;
  ~RetrievalIndex();

  // For each row of `queries` (unit rows of Dim() columns), at most `k`
  // hits, most similar first (fewer when the index holds fewer or an
  // approximate index finds fewer). Throws robohop::Error on a dimension
  // mismatch or k == 0.
  std::vector<std::vector<RetrievalHit>> Search(const Matrix& queries, std::size_t k) const;

  std::size_t Size() const;         // indexed rows
  int Dim() const;                  // columns
  std::size_t MemoryBytes() const;  // exact: the rows; FAISS: its serialized size (its memory, roughly)
  IndexKind Kind() const;           // kExact or kFaiss
  const std::string& Factory() const;  // "" exact
  std::string MethodName() const;      // "exact" or the factory
  // nprobe / ef_search of `options` from now on (a loaded index searched
  // with the caller's depth).
  void SetSearchDepth(const IndexOptions& options);
  std::uint64_t DataChecksum() const;  // of the indexed rows (DataChecksum below)
  std::vector<std::uint8_t> Serialize() const;

 private:
  struct Impl;
  explicit RetrievalIndex(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The checksum the index's bytes name its rows by (64-bit, of the float
// bytes and the shape).
std::uint64_t DataChecksum(const Matrix& data);

}  // namespace robohop::localization
