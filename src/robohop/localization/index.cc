// The one translation unit that includes FAISS (ROBOHOP_HAVE_FAISS).
#include "robohop/localization/index.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <fmt/format.h>

#include "robohop/core/error.h"

#if ROBOHOP_HAVE_FAISS
#include <faiss/IVFlib.h>
#include <faiss/Index.h>
#include <faiss/IndexHNSW.h>
#include <faiss/IndexIVF.h>
#include <faiss/IndexPreTransform.h>
#include <faiss/impl/FaissException.h>
#include <faiss/impl/io.h>
#include <faiss/index_factory.h>
#include <faiss/index_io.h>
#endif

namespace robohop::localization {

bool IndexOptions::IsValid(std::string* error) const {
  if (!fields::CheckRanges(*this, error)) return false;
  if (method.empty()) {
    if (error) *error = "method must be auto, exact or a FAISS factory string (e.g. HNSW32), got ''";
    return false;
  }
  return true;
}

std::string ResolvedMethod(const IndexOptions& options, std::size_t rows) {
  if (options.method != "auto") return options.method;
  return RetrievalIndex::HasFaiss() && rows > 0 && rows >= static_cast<std::size_t>(options.auto_threshold_nodes)
             ? AutoFactory(rows)
             : "exact";
}

std::string AutoFactory(std::size_t rows) {
  // IVF lists of Flat (exact inner product) codes: about 2 sqrt(rows)
  // lists, a power of two, 64 to 65536 (measured on synthetic maps at 50k
  // to 1M nodes, docs/SCALE.md 'Retrieval index': at nprobe 16, recall@1
  // 0.95-0.97 against exact, a frame's search 5-30x faster; HNSW32 had
  // 0.999 but built 20x slower).
  std::size_t lists = 64;
  while (lists < 65536 && lists * lists < 2 * rows) lists *= 2;  // the first power of two >= sqrt(2 rows)
  return "IVF" + std::to_string(lists) + ",Flat";
}

namespace {

constexpr char kMagic[8] = {'R', 'H', 'I', 'N', 'D', 'E', 'X', '\0'};
constexpr std::uint32_t kVersion = 1;
constexpr std::uint32_t kExactCode = 1, kFaissCode = 2;
constexpr std::uint64_t kMaxDim = 1 << 20;
constexpr Eigen::Index kTrainPerList = 64;

// 64-bit words, FNV-1a style, then a final mix.
std::uint64_t Hash(const std::uint8_t* p, std::size_t n, std::uint64_t h = 1469598103934665603ull) {
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, p + i, 8);
    h = (h ^ w) * 1099511628211ull;
    h ^= h >> 29;
  }
  for (; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdull;
  h ^= h >> 33;
  return h;
}

void PutU32(std::vector<std::uint8_t>& out, std::uint32_t x) {
  for (int b = 0; b < 4; ++b) out.push_back(static_cast<std::uint8_t>(x >> (8 * b)));
}
void PutU64(std::vector<std::uint8_t>& out, std::uint64_t x) {
  for (int b = 0; b < 8; ++b) out.push_back(static_cast<std::uint8_t>(x >> (8 * b)));
}

struct Reader {
  std::span<const std::uint8_t> bytes;
  std::size_t at = 0;
  const std::string& what;
  void Need(std::size_t n, const char* field) const {
    Require(bytes.size() - at >= n, fmt::format("{}: not a robohop retrieval index: cut short in its {} ({} bytes)",
                                                what, field, bytes.size()));
  }
  std::uint64_t U(int size, const char* field) {
    Need(size, field);
    std::uint64_t x = 0;
    for (int b = 0; b < size; ++b) x |= std::uint64_t{bytes[at + b]} << (8 * b);
    at += size;
    return x;
  }
};

}  // namespace

std::uint64_t DataChecksum(const Matrix& data) {
  const std::uint64_t shape[2] = {static_cast<std::uint64_t>(data.rows()), static_cast<std::uint64_t>(data.cols())};
  const std::uint64_t h = Hash(reinterpret_cast<const std::uint8_t*>(shape), sizeof shape);
  return Hash(reinterpret_cast<const std::uint8_t*>(data.data()), static_cast<std::size_t>(data.size()) * sizeof(float),
              h);
}

struct RetrievalIndex::Impl {
  IndexKind kind = IndexKind::kExact;
  std::string factory;
  std::size_t count = 0;
  int dim = 0;
  std::uint64_t checksum = 0;
  Matrix rows;  // exact
#if ROBOHOP_HAVE_FAISS
  std::unique_ptr<faiss::Index> faiss;
  std::size_t faiss_bytes = 0;
  std::vector<std::uint8_t> FaissBytes() const {
    faiss::VectorIOWriter w;
    faiss::write_index(faiss.get(), &w);
    return std::move(w.data);
  }
  // The search depth of the options, wherever the factory put it.
  void SetSearchDepth(const IndexOptions& o) {
    faiss::Index* index = faiss.get();
    while (auto* pre = dynamic_cast<faiss::IndexPreTransform*>(index)) index = pre->index;
    if (auto* hnsw = dynamic_cast<faiss::IndexHNSW*>(index)) hnsw->hnsw.efSearch = o.ef_search;
    if (faiss::IndexIVF* ivf = faiss::ivflib::try_extract_index_ivf(index)) {
      ivf->nprobe = std::min<std::size_t>(static_cast<std::size_t>(o.nprobe), ivf->nlist);
      if (auto* q = dynamic_cast<faiss::IndexHNSW*>(ivf->quantizer)) q->hnsw.efSearch = o.ef_search;
    }
  }
#endif
};

RetrievalIndex::RetrievalIndex(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RetrievalIndex::RetrievalIndex(RetrievalIndex&&) noexcept = default;
RetrievalIndex& RetrievalIndex::operator=(RetrievalIndex&&) noexcept = default;
RetrievalIndex::~RetrievalIndex() = default;

bool RetrievalIndex::HasFaiss() { return ROBOHOP_HAVE_FAISS != 0; }

RetrievalIndex RetrievalIndex::Build(const Matrix& data, const IndexOptions& options) {
  RequireValid(options, "retrieval index options");
  Require(data.cols() >= 1 && static_cast<std::uint64_t>(data.cols()) <= kMaxDim,
          fmt::format("retrieval index: {} columns (1 to {} expected)", data.cols(), kMaxDim));
  for (Eigen::Index r = 0; r < data.rows(); ++r) {
    const float norm = data.row(r).norm();
    Require(norm == 0.f || std::abs(norm - 1.f) <= 1e-3f,
            fmt::format("retrieval index: row {} has norm {} (rows must be l2-normalized)", r, norm));
  }
  auto impl = std::make_unique<Impl>();
  impl->count = static_cast<std::size_t>(data.rows());
  impl->dim = static_cast<int>(data.cols());
  impl->checksum = localization::DataChecksum(data);
  const std::string factory = ResolvedMethod(options, static_cast<std::size_t>(data.rows()));
  const IndexKind kind = factory == "exact" ? IndexKind::kExact : IndexKind::kFaiss;
  impl->kind = kind;
  if (kind == IndexKind::kExact) {
    impl->rows = data;
    return RetrievalIndex(std::move(impl));
  }
#if ROBOHOP_HAVE_FAISS
  Require(data.rows() >= 1, "retrieval index: a FAISS index of no rows (kind exact takes an empty matrix)");
  impl->factory = factory;
  try {
    impl->faiss.reset(faiss::index_factory(impl->dim, factory.c_str(), faiss::METRIC_INNER_PRODUCT));
    if (!impl->faiss->is_trained) {
      // IVF's k-means on at most kTrainPerList rows a list (evenly spaced
      // rows: a map's rows run along its frames), not on every row: k-means
      // costs rows x lists x dim an iteration (1M rows, 4096 lists: minutes).
      Eigen::Index train = data.rows();
      if (faiss::IndexIVF* ivf = faiss::ivflib::try_extract_index_ivf(impl->faiss.get()))
        train = std::min<Eigen::Index>(train, static_cast<Eigen::Index>(ivf->nlist) * kTrainPerList);
      if (train == data.rows()) {
        impl->faiss->train(data.rows(), data.data());
      } else {
        Matrix sample(train, data.cols());
        for (Eigen::Index i = 0; i < train; ++i)
          sample.row(i) = data.row(static_cast<Eigen::Index>(static_cast<double>(i) * data.rows() / train));
        impl->faiss->train(train, sample.data());
      }
    }
    impl->faiss->add(data.rows(), data.data());
  } catch (const faiss::FaissException& e) {
    throw Error(fmt::format("retrieval index options: method '{}': FAISS cannot build it for {} rows of {} "
                            "columns: {}",
                            factory, data.rows(), data.cols(), e.msg));
  }
  impl->SetSearchDepth(options);
  impl->faiss_bytes = impl->FaissBytes().size();
  return RetrievalIndex(std::move(impl));
#else
  throw Error("retrieval index options: method '" + factory +
              "': a FAISS index, and this robohop was built without FAISS (libfaiss-dev): use exact");
#endif
}

std::vector<std::vector<RetrievalHit>> RetrievalIndex::Search(const Matrix& queries, std::size_t k) const {
  Require(k >= 1, "retrieval index: k must be >= 1");
  Require(queries.cols() == impl_->dim, fmt::format("retrieval index: queries of {} columns for an index of {}",
                                                     queries.cols(), impl_->dim));
  std::vector<std::vector<RetrievalHit>> out(static_cast<std::size_t>(queries.rows()));
  if (impl_->count == 0 || queries.rows() == 0) return out;
  k = std::min(k, impl_->count);
  if (impl_->kind == IndexKind::kExact) {
    std::vector<std::vector<float>> sims;
    const auto rows = RetrieveTopK(queries, impl_->rows, 0, impl_->rows.rows(), k, &sims);
    for (std::size_t q = 0; q < out.size(); ++q)
      for (std::size_t i = 0; i < rows[q].size(); ++i) out[q].push_back({rows[q][i], sims[q][i]});
    return out;
  }
#if ROBOHOP_HAVE_FAISS
  const std::size_t n = out.size();
  std::vector<float> distances(n * k);
  std::vector<faiss::Index::idx_t> labels(n * k);
  impl_->faiss->search(queries.rows(), queries.data(), static_cast<faiss::Index::idx_t>(k), distances.data(),
                       labels.data());
  for (std::size_t q = 0; q < n; ++q)
    for (std::size_t i = 0; i < k; ++i)
      if (labels[q * k + i] >= 0) out[q].push_back({static_cast<int>(labels[q * k + i]), distances[q * k + i]});
#endif
  return out;
}

std::size_t RetrievalIndex::Size() const { return impl_->count; }
int RetrievalIndex::Dim() const { return impl_->dim; }
IndexKind RetrievalIndex::Kind() const { return impl_->kind; }
const std::string& RetrievalIndex::Factory() const { return impl_->factory; }
std::uint64_t RetrievalIndex::DataChecksum() const { return impl_->checksum; }
std::string RetrievalIndex::MethodName() const { return impl_->kind == IndexKind::kExact ? "exact" : impl_->factory; }

void RetrievalIndex::SetSearchDepth(const IndexOptions& options) {
  RequireValid(options, "retrieval index options");
#if ROBOHOP_HAVE_FAISS
  if (impl_->faiss) impl_->SetSearchDepth(options);
#endif
}

std::size_t RetrievalIndex::MemoryBytes() const {
#if ROBOHOP_HAVE_FAISS
  if (impl_->kind == IndexKind::kFaiss) return impl_->faiss_bytes;
#endif
  return static_cast<std::size_t>(impl_->rows.size()) * sizeof(float);
}

// Layout (little-endian): "RHINDEX\0", version u32, kind u32 (1 exact, 2
// FAISS), dim u64, count u64, checksum of the indexed rows u64, factory
// (u32 length, bytes), payload (u64 length, u64 checksum, bytes: the rows
// as floats, or faiss::write_index's).
std::vector<std::uint8_t> RetrievalIndex::Serialize() const {
  std::vector<std::uint8_t> payload;
  if (impl_->kind == IndexKind::kExact) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(impl_->rows.data());
    payload.assign(p, p + static_cast<std::size_t>(impl_->rows.size()) * sizeof(float));
  }
#if ROBOHOP_HAVE_FAISS
  else {
    payload = impl_->FaissBytes();
  }
#endif
  std::vector<std::uint8_t> out(kMagic, kMagic + sizeof kMagic);
  PutU32(out, kVersion);
  PutU32(out, impl_->kind == IndexKind::kExact ? kExactCode : kFaissCode);
  PutU64(out, static_cast<std::uint64_t>(impl_->dim));
  PutU64(out, impl_->count);
  PutU64(out, impl_->checksum);
  PutU32(out, static_cast<std::uint32_t>(impl_->factory.size()));
  out.insert(out.end(), impl_->factory.begin(), impl_->factory.end());
  PutU64(out, payload.size());
  PutU64(out, Hash(payload.data(), payload.size()));
  out.insert(out.end(), payload.begin(), payload.end());
  return out;
}

RetrievalIndex RetrievalIndex::Load(std::span<const std::uint8_t> bytes, const IndexOptions& options,
                                    const std::string& what) {
  RequireValid(options, "retrieval index options");
  Reader r{bytes, 0, what};
  r.Need(sizeof kMagic, "magic");
  Require(std::memcmp(bytes.data(), kMagic, sizeof kMagic) == 0,
          what + ": not a robohop retrieval index (no \"RHINDEX\" magic)");
  r.at = sizeof kMagic;
  const std::uint64_t version = r.U(4, "version");
  Require(version == kVersion,
          fmt::format("{}: retrieval index version {} (this robohop reads {})", what, version, kVersion));
  const std::uint64_t code = r.U(4, "kind");
  Require(code == kExactCode || code == kFaissCode,
          fmt::format("{}: retrieval index of kind {} (1 exact, 2 faiss expected)", what, code));
  auto impl = std::make_unique<Impl>();
  impl->kind = code == kExactCode ? IndexKind::kExact : IndexKind::kFaiss;
  const std::uint64_t dim = r.U(8, "dimension"), count = r.U(8, "count");
  Require(dim >= 1 && dim <= kMaxDim, fmt::format("{}: retrieval index of dimension {} (1 to {})", what, dim, kMaxDim));
  Require(count <= std::numeric_limits<std::uint32_t>::max() / 2,
          fmt::format("{}: retrieval index of {} rows (at most 2^31 - 1)", what, count));
  impl->dim = static_cast<int>(dim);
  impl->count = static_cast<std::size_t>(count);
  impl->checksum = r.U(8, "checksum");
  const std::uint64_t factory_size = r.U(4, "factory");
  r.Need(factory_size, "factory");
  impl->factory.assign(reinterpret_cast<const char*>(bytes.data() + r.at), factory_size);
  r.at += factory_size;
  const std::uint64_t payload_size = r.U(8, "payload size");
  const std::uint64_t payload_hash = r.U(8, "payload checksum");
  Require(payload_size == bytes.size() - r.at,
          fmt::format("{}: retrieval index cut short or overlong: a payload of {} bytes, {} follow", what,
                      payload_size, bytes.size() - r.at));
  const std::uint8_t* payload = bytes.data() + r.at;
  Require(Hash(payload, payload_size) == payload_hash,
          what + ": retrieval index corrupt: its payload does not match its checksum");
  if (impl->kind == IndexKind::kExact) {
    Require(payload_size == count * dim * sizeof(float),
            fmt::format("{}: exact retrieval index of {} x {} floats holds {} bytes", what, count, dim, payload_size));
    impl->rows.resize(static_cast<Eigen::Index>(count), static_cast<Eigen::Index>(dim));
    if (payload_size) std::memcpy(impl->rows.data(), payload, payload_size);
    Require(localization::DataChecksum(impl->rows) == impl->checksum,
            what + ": retrieval index corrupt: its rows do not match the checksum its header names");
    return RetrievalIndex(std::move(impl));
  }
#if ROBOHOP_HAVE_FAISS
  faiss::VectorIOReader reader;
  reader.data.assign(payload, payload + payload_size);
  try {
    impl->faiss.reset(faiss::read_index(&reader));
  } catch (const faiss::FaissException& e) {
    throw Error(what + ": retrieval index: FAISS cannot read its payload: " + e.msg);
  }
  Require(impl->faiss->d == impl->dim && static_cast<std::uint64_t>(impl->faiss->ntotal) == count &&
              impl->faiss->metric_type == faiss::METRIC_INNER_PRODUCT,
          fmt::format("{}: retrieval index: its FAISS index ({} rows of dimension {}) is not the {} x {} inner "
                      "product index its header names",
                      what, impl->faiss->ntotal, impl->faiss->d, count, dim));
  impl->faiss_bytes = payload_size;
  impl->SetSearchDepth(options);
  return RetrievalIndex(std::move(impl));
#else
  throw Error(what + ": a FAISS retrieval index, and this robohop was built without FAISS (libfaiss-dev)");
#endif
}

RetrievalIndex RetrievalIndex::Load(std::span<const std::uint8_t> bytes, const Matrix& data,
                                    const IndexOptions& options, const std::string& what) {
  RetrievalIndex index = Load(bytes, options, what);
  Require(index.Size() == static_cast<std::size_t>(data.rows()) && index.Dim() == data.cols(),
          fmt::format("{}: an index of another matrix: it indexes {} rows of dimension {}, the matrix has {} of {}",
                      what, index.Size(), index.Dim(), data.rows(), data.cols()));
  Require(index.DataChecksum() == localization::DataChecksum(data),
          fmt::format("{}: an index of another matrix: {} rows of dimension {} as the matrix, but other values "
                      "(checksum {:016x}, the matrix's {:016x})",
                      what, index.Size(), index.Dim(), index.DataChecksum(), localization::DataChecksum(data)));
  return index;
}

}  // namespace robohop::localization
