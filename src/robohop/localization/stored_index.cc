#include "robohop/localization/stored_index.h"

#include <chrono>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "robohop/core/error.h"
#include "robohop/graph/aggregation.h"
#include "robohop/localization/retrieval.h"
#include "robohop/storage/map_store.h"

namespace robohop::localization {

namespace {

std::string SessionsText(const std::vector<std::string>& s) {
  return s.size() == 1 ? "1 session" : fmt::format("{} sessions", s.size());
}

std::string StateText(const IndexFingerprint& f) {
  return fmt::format("{} nodes in {} frames, {}", f.nodes, f.frames, SessionsText(f.sessions));
}

}  // namespace

std::string IndexFingerprint::ToJson() const {
  nlohmann::json j = {{"rows", rows},         {"layers", layers}, {"nodes", nodes},         {"frames", frames},
                      {"descriptor", descriptor}, {"dim", dim},   {"sessions", sessions}, {"method", method}};
  return j.dump();
}

IndexFingerprint IndexFingerprint::FromJson(const std::string& text, const std::string& what) {
  IndexFingerprint f;
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    f.rows = j.at("rows").get<std::string>();
    f.layers = j.at("layers").get<int>();
    f.nodes = j.at("nodes").get<std::size_t>();
    f.frames = j.at("frames").get<std::size_t>();
    f.descriptor = j.at("descriptor").get<std::string>();
    f.dim = j.at("dim").get<int>();
    f.sessions = j.at("sessions").get<std::vector<std::string>>();
    f.method = j.at("method").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(what + ": corrupt: its fingerprint is not the JSON robohop writes (" + e.what() + ")");
  }
  return f;
}

IndexFingerprint FingerprintOf(const TopologicalMap& map, const std::string& rows, int layers, int dim) {
  IndexFingerprint f;
  f.rows = rows;
  f.layers = layers;
  f.nodes = map.NumNodes();
  f.frames = map.NumFrames();
  f.descriptor = map.descriptor_name;
  f.dim = dim;
  for (std::uint32_t s = 0; s < map.NumSessions(); ++s) f.sessions.push_back(map.SessionId(s));
  return f;
}

Matrix NodeIndexRows(const TopologicalMap& map, int layers) {
  Matrix h = layers == 0 ? map.descriptors : std::move(AggregateLayers(map.descriptors, map.edges, layers).back());
  NormalizeRows(h);
  return h;
}

Matrix ClipIndexRows(const TopologicalMap& map) {
  Require(map.clip.has_value(), "the map has no CLIP vectors (build it with a CLIP describer)");
  Matrix c = *map.clip;
  NormalizeRows(c);
  return c;
}

StoredIndexReport StoreIndex(const std::string& map_path, const TopologicalMap& map, const std::string& name,
                             int layers, const Matrix& rows, const IndexOptions& options) {
  RequireValid(options, "retrieval index options");
  const auto start = std::chrono::steady_clock::now();
  const RetrievalIndex index = RetrievalIndex::Build(rows, options);
  StoredIndexReport report;
  report.build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  IndexFingerprint f = FingerprintOf(map, name, layers, static_cast<int>(rows.cols()));
  f.method = index.MethodName();
  StoredIndexBlob blob{name, f.ToJson(), index.Serialize()};
  const auto store = OpenMapStore(map_path, OpenMode::kReadWrite);
  // The file may have changed since `map` was loaded (another writer
  // appended): the index would be stale the moment it is stored.
  const TopologicalMap now = store->Load(MapParts{.masks = false, .vectors = false});
  const IndexFingerprint there = FingerprintOf(now, name, layers, f.dim);
  Require(there.nodes == f.nodes && there.frames == f.frames && there.sessions == f.sessions,
          fmt::format("{}: the map changed while its index was built ({} then, {} now); run robohop index again",
                      map_path, StateText(f), StateText(there)));
  store->SaveIndexBlob(blob);
  report.map = map_path;
  report.name = name;
  report.method = f.method;
  report.rows = index.Size();
  report.dim = index.Dim();
  report.layers = layers;
  report.bytes = blob.bytes.size();
  return report;
}

namespace {

// OpenIndex's decision; `build` makes the index searched when no stored one
// is used (OpenApproximateIndex's returns none for the exact kind: exact
// search needs no copy of the rows).
std::unique_ptr<RetrievalIndex> OpenOrBuild(const std::string& map_path, const TopologicalMap& map,
                                            const std::string& name, int layers, const Matrix& rows,
                                            const IndexOptions& options,
                                            const std::function<void(const std::string&)>& warn, bool* from_store,
                                            const std::function<std::unique_ptr<RetrievalIndex>()>& build) {
  RequireValid(options, "retrieval index options");
  if (from_store) *from_store = false;
  if (map_path.empty() || options.stored == StoredIndexUse::kIgnore) return build();
  const bool require = options.stored == StoredIndexUse::kRequire;
  const std::string what = fmt::format("{}: its stored retrieval index '{}'", map_path, name);
  const std::string rerun = fmt::format("run robohop index {}{} to store a current one", map_path,
                                        name == std::string(kClipIndexName) ? " --rows clip" : "");
  std::optional<StoredIndexBlob> blob = OpenMapStore(map_path, OpenMode::kReadOnly)->LoadIndexBlob(name);
  if (!blob) {
    Require(!require, fmt::format("{}: no stored retrieval index '{}' (index stored require): {}", map_path, name,
                                  rerun));
    return build();
  }
  const IndexFingerprint stored = IndexFingerprint::FromJson(blob->fingerprint, what);
  const IndexFingerprint here = FingerprintOf(map, name, layers, static_cast<int>(rows.cols()));
  // Another map's: never used.
  Require(stored.rows == here.rows && stored.descriptor == here.descriptor && stored.dim == here.dim &&
              !stored.sessions.empty() && !here.sessions.empty() && stored.sessions[0] == here.sessions[0],
          fmt::format("{} is an index of another map (of its {} rows, descriptor '{}' of dimension {}, first "
                      "session {}; this map's {} rows: '{}' of dimension {}, first session {}): refused; {}",
                      what, stored.rows, stored.descriptor, stored.dim,
                      stored.sessions.empty() ? "none" : stored.sessions[0], here.rows, here.descriptor, here.dim,
                      here.sessions.empty() ? "none" : here.sessions[0], rerun));
  auto not_used = [&](const std::string& why) {
    Require(!require, fmt::format("{} {} (index stored require): {}", what, why, rerun));
    if (warn) warn(fmt::format("{} {}: searching an index built in memory instead; {}", what, why, rerun));
    return build();
  };
  if (stored.nodes != here.nodes || stored.frames != here.frames || stored.sessions != here.sessions)
    return not_used(fmt::format("is stale: built for {}, the map now has {} (appended or merged since)",
                                StateText(stored), StateText(here)));
  if (stored.layers != here.layers)
    return not_used(fmt::format("was built for {} layers, this localization uses {}", stored.layers, here.layers));
  if (options.method != "auto" && options.method != stored.method)
    return not_used(fmt::format("is {}, and {} was asked for", stored.method, options.method));
  auto index = std::make_unique<RetrievalIndex>(RetrievalIndex::Load(blob->bytes, rows, options, what));
  if (from_store) *from_store = true;
  return index;
}

}  // namespace

RetrievalIndex OpenIndex(const std::string& map_path, const TopologicalMap& map, const std::string& name, int layers,
                         const Matrix& rows, const IndexOptions& options,
                         const std::function<void(const std::string&)>& warn, bool* from_store) {
  return std::move(*OpenOrBuild(map_path, map, name, layers, rows, options, warn, from_store,
                                [&] { return std::make_unique<RetrievalIndex>(RetrievalIndex::Build(rows, options)); }));
}

std::unique_ptr<RetrievalIndex> OpenApproximateIndex(const std::string& map_path, const TopologicalMap& map,
                                                     const std::string& name, int layers,
                                                     const std::function<const Matrix&()>& rows,
                                                     const IndexOptions& options,
                                                     const std::function<void(const std::string&)>& warn,
                                                     bool* from_store) {
  if (from_store) *from_store = false;
  const bool may_store = !map_path.empty() && options.stored != StoredIndexUse::kIgnore;
  if (!may_store && ResolvedMethod(options, map.NumNodes()) == "exact") return nullptr;
  const Matrix& data = rows();
  auto index = OpenOrBuild(map_path, map, name, layers, data, options, warn, from_store,
                           [&]() -> std::unique_ptr<RetrievalIndex> {
                             if (ResolvedMethod(options, static_cast<std::size_t>(data.rows())) == "exact")
                               return nullptr;
                             return std::make_unique<RetrievalIndex>(RetrievalIndex::Build(data, options));
                           });
  if (index && index->Kind() == IndexKind::kExact) return nullptr;
  return index;
}

}  // namespace robohop::localization
