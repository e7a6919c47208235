// A retrieval index of l2-normalized descriptors behind one interface
// (issue 28, item 1): exact (the GEMM of retrieval.h) or FAISS (any
// index_factory string: "HNSW32", "IVF1024,SQ8", "IVF4096_HNSW32,SQfp16";
// inner product, the cosine similarity of unit rows). Top-k search, size,
// memory, and bytes that name what they index (kind, dimension, count, a
// checksum of the indexed rows), so an index of another matrix is refused.
// FAISS is included by index.cc only; a build without it has the exact kind
// alone (RetrievalIndex::HasFaiss).
// Not yet used by localize or merge.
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

enum class IndexKind { kAuto, kExact, kFaiss };
inline constexpr fields::EnumName<IndexKind> kIndexKindNames[] = {
    {IndexKind::kAuto, "auto"}, {IndexKind::kExact, "exact"}, {IndexKind::kFaiss, "faiss"}};
constexpr std::span<const fields::EnumName<IndexKind>> EnumNames(IndexKind) { return kIndexKindNames; }

struct IndexOptions {
  IndexKind kind = IndexKind::kAuto;
  std::string factory = "HNSW32";
  int nprobe = 16;
  int ef_search = 128;
  int auto_threshold_nodes = 200000;

  template <class V>
  void Describe(V& v) {
    v(kind, {.name = "kind",
             .doc = "exact (brute force), faiss (the factory string), auto (exact below auto_threshold_nodes)"});
    v(factory, {.name = "factory", .doc = "FAISS index_factory string, inner product (HNSW32, IVF1024,SQ8, ...)"});
    v(nprobe, {.name = "nprobe", .range = fields::In(1, 65536), .unit = "lists", .doc = "IVF lists searched"});
    v(ef_search, {.name = "ef_search", .range = fields::In(1, 65536), .doc = "HNSW search depth (efSearch)"});
    v(auto_threshold_nodes, {.name = "auto_threshold_nodes", .range = fields::AtLeast(0), .unit = "nodes",
                             .doc = "auto: FAISS from this many indexed rows on"});
  }
  // Ranges; a FAISS kind needs a factory string (whether FAISS can build
  // it is known when it does: Build names it).
  bool IsValid(std::string* error) const;
};

class RetrievalIndex {
 public:
  // Indexes the rows of `data` (l2-normalized: each row of norm 1 within
  // 1e-3, or all zero). kAuto is exact below options.auto_threshold_nodes
  // rows (or without FAISS), else FAISS. Throws robohop::Error for invalid
  // options, a row that is not unit, or a factory string FAISS refuses
  // (named). An IVF factory is trained on `data` itself.
  static RetrievalIndex Build(const Matrix& data, const IndexOptions& options);
  // An index from Serialize's bytes; options.nprobe and ef_search apply
  // (kind and factory are the bytes'). Throws robohop::Error naming `what`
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
