// The retrieval index stored in the map file (issue 28): round trip, stale,
// corrupt and foreign indexes, and the Localizer searching the stored one.
#include "robohop/localization/stored_index.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/localization/localizer.h"
#include "robohop/localization/retrieval.h"
#include "robohop/simulation/demo_sequence.h"
#include "robohop/storage/map_store.h"
#include "robohop/testing/test_maps.h"
#include "robohop/testing/testing.h"

namespace robohop::localization {
namespace {

using testing::ExpectErrorContaining;

// An index FAISS searches exhaustively on a small map (every list probed),
// so that its hits are exact's; the exact kind without FAISS.
IndexOptions ExhaustiveFaiss() {
  return RetrievalIndex::HasFaiss() ? IndexOptions{.method = "IVF4,Flat", .nprobe = 4}
                                    : IndexOptions{.method = "exact"};
}

void Save(const TopologicalMap& map, const std::string& path) { SaveNewMap(map, path); }

TEST(StoredIndex, RoundTripSearchesAsExactAndTheLocalizerUsesIt) {
  simulation::DemoSequenceOptions demo;
  demo.frames = 10;
  const std::vector<cv::Mat> images = simulation::RenderDemoSequence(demo);
  MapBuildOptions build;
  testing::TempDir dir;
  const std::string path = (dir.path() / "demo.db").string();
  Save(BuildMapFromImages(images, build), path);
  const TopologicalMap map = LoadMap(path);
  const Matrix rows = NodeIndexRows(map, 2);
  const StoredIndexReport report = StoreIndex(path, map, kNodeIndexName, 2, rows, ExhaustiveFaiss());
  EXPECT_EQ(report.rows, map.NumNodes());
  EXPECT_EQ(report.method, ExhaustiveFaiss().method);
  EXPECT_GT(report.bytes, 0u);
  EXPECT_EQ(OpenMapStore(path, OpenMode::kReadOnly)->IndexBlobNames(), std::vector<std::string>{"nodes"});

  bool from_store = false;
  const RetrievalIndex index =
      OpenIndex(path, map, kNodeIndexName, 2, rows, {.stored = StoredIndexUse::kRequire}, {}, &from_store);
  EXPECT_TRUE(from_store);
  EXPECT_EQ(index.MethodName(), ExhaustiveFaiss().method);
  const auto truth = RetrieveBest(rows, rows);
  const auto hits = index.Search(rows, 1);
  for (std::size_t q = 0; q < truth.size(); ++q) {
    ASSERT_EQ(hits[q].size(), 1u);
    EXPECT_EQ(hits[q][0].index, truth[q].index) << q;
  }

  // The Localizer searching the stored index localizes as exact search does.
  FrameProcessor processor(build);
  std::vector<FrameObservation> queries;
  for (int f : {1, 4, 8}) queries.push_back(processor.ProcessImage(images[f], std::to_string(f)));
  LocalizerOptions stored_options = LocalizerOptionsForMap(build, {});
  stored_options.index.stored = StoredIndexUse::kRequire;
  const Localizer from_file(map, stored_options, path);
  EXPECT_TRUE(from_file.IndexFromStore());
  EXPECT_EQ(from_file.IndexMethod(), ExhaustiveFaiss().method);
  LocalizerOptions exact_options = LocalizerOptionsForMap(build, {});
  exact_options.index.method = "exact";
  const Localizer exact(map, exact_options);
  EXPECT_FALSE(exact.IndexFromStore());
  const auto a = from_file.Localize(queries), b = exact.Localize(queries);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].frame, b[i].frame) << i;
    ASSERT_EQ(a[i].matches.size(), b[i].matches.size()) << i;
    for (std::size_t m = 0; m < a[i].matches.size(); ++m) EXPECT_EQ(a[i].matches[m].node, b[i].matches[m].node);
  }
  // Other layers than stored: built in memory with a warning; refused under require.
  std::vector<std::string> warnings;
  stored_options.index.stored = StoredIndexUse::kUse;
  stored_options.layers = 1;
  EXPECT_FALSE(Localizer(map, stored_options, path, [&](const std::string& w) { warnings.push_back(w); })
                   .IndexFromStore());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("was built for 2 layers, this localization uses 1"), std::string::npos) << warnings[0];
  stored_options.index.stored = StoredIndexUse::kRequire;
  ExpectErrorContaining([&] { Localizer(map, stored_options, path); },
                        {path, "stored retrieval index 'nodes' was built for 2 layers", "robohop index " + path});
}

TEST(StoredIndex, ASaveDropsItAndAStaleOneIsToldAndRebuiltOrRefused) {
  testing::TempDir dir;
  const TopologicalMap full = testing::MakeTestMap({.frames = 8, .nodes_per_frame = 6, .descriptor_dim = 8,
                                                    .sessions = 1});
  const TopologicalMap part = testing::PrefixMap(full, 5);
  const std::string path = (dir.path() / "m.db").string();
  Save(part, path);
  const TopologicalMap loaded = LoadMap(path);
  StoreIndex(path, loaded, kNodeIndexName, 2, NodeIndexRows(loaded, 2), ExhaustiveFaiss());
  const StoredIndexBlob blob = *OpenMapStore(path, OpenMode::kReadOnly)->LoadIndexBlob(kNodeIndexName);
  // Appending (robohop map --append, merge --into: MapStore::Save) drops it.
  OpenMapStore(path, OpenMode::kReadWrite)->Save(full, FrameId(5));
  EXPECT_TRUE(OpenMapStore(path, OpenMode::kReadOnly)->IndexBlobNames().empty());
  const TopologicalMap now = LoadMap(path);
  const Matrix rows = NodeIndexRows(now, 2);
  ExpectErrorContaining([&] { OpenIndex(path, now, kNodeIndexName, 2, rows, {.stored = StoredIndexUse::kRequire}, {}); },
                        {path, "no stored retrieval index 'nodes'", "run robohop index " + path});
  // The index left behind by a writer that did not drop it (an older
  // robohop's append): stale by its fingerprint.
  OpenMapStore(path, OpenMode::kReadWrite)->SaveIndexBlob(blob);
  std::vector<std::string> warnings;
  bool from_store = true;
  const RetrievalIndex rebuilt = OpenIndex(path, now, kNodeIndexName, 2, rows, {},
                                           [&](const std::string& w) { warnings.push_back(w); }, &from_store);
  EXPECT_FALSE(from_store);
  EXPECT_EQ(rebuilt.Size(), now.NumNodes());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("is stale: built for 30 nodes in 5 frames, 1 session, the map now has 48 nodes in 8 "
                             "frames, 1 session"),
            std::string::npos)
      << warnings[0];
  ExpectErrorContaining(
      [&] { OpenIndex(path, now, kNodeIndexName, 2, rows, {.stored = StoredIndexUse::kRequire}, {}); },
      {path + ": its stored retrieval index 'nodes' is stale", "(index stored require)"});
  // Ignored: not even read.
  EXPECT_EQ(OpenIndex(path, now, kNodeIndexName, 2, rows, {.method = "exact", .stored = StoredIndexUse::kIgnore}, {})
                .Kind(),
            IndexKind::kExact);
}

TEST(StoredIndex, CorruptAndForeignIndexesAreRefusedNamingTheMap) {
  testing::TempDir dir;
  const TopologicalMap a = testing::MakeTestMap({.frames = 6, .nodes_per_frame = 5, .sessions = 1, .seed = 3});
  const TopologicalMap b = testing::MakeTestMap({.frames = 6, .nodes_per_frame = 5, .sessions = 1, .seed = 4});
  const std::string pa = (dir.path() / "a.db").string(), pb = (dir.path() / "b.db").string();
  Save(a, pa);
  Save(b, pb);
  const TopologicalMap la = LoadMap(pa), lb = LoadMap(pb);
  const Matrix ra = NodeIndexRows(la, 2);
  StoreIndex(pa, la, kNodeIndexName, 2, ra, ExhaustiveFaiss());
  StoreIndex(pb, lb, kNodeIndexName, 2, NodeIndexRows(lb, 2), ExhaustiveFaiss());
  const StoredIndexBlob good = *OpenMapStore(pa, OpenMode::kReadOnly)->LoadIndexBlob(kNodeIndexName);
  auto put = [&](const StoredIndexBlob& blob) { OpenMapStore(pa, OpenMode::kReadWrite)->SaveIndexBlob(blob); };
  auto open = [&](StoredIndexUse use) { return OpenIndex(pa, la, kNodeIndexName, 2, ra, {.stored = use}, {}); };

  // A flipped bit of the payload.
  StoredIndexBlob bad = good;
  bad.bytes.back() ^= 1;
  put(bad);
  for (StoredIndexUse use : {StoredIndexUse::kUse, StoredIndexUse::kRequire})
    ExpectErrorContaining([&] { open(use); }, {pa + ": its stored retrieval index 'nodes'", "corrupt"});
  // Bytes that are no index, and a fingerprint that is no JSON.
  bad = good;
  bad.bytes.assign(40, 7);
  put(bad);
  ExpectErrorContaining([&] { open(StoredIndexUse::kUse); }, {pa, "not a robohop retrieval index"});
  bad = good;
  bad.fingerprint = "{";
  put(bad);
  ExpectErrorContaining([&] { open(StoredIndexUse::kUse); }, {pa, "corrupt: its fingerprint"});
  // Map b's index in map a: another map's (its first session), never used.
  put(*OpenMapStore(pb, OpenMode::kReadOnly)->LoadIndexBlob(kNodeIndexName));
  ExpectErrorContaining([&] { open(StoredIndexUse::kUse); },
                        {pa + ": its stored retrieval index 'nodes' is an index of another map", "first session " +
                                                                                           lb.SessionId(0)});
  // b's index under a's fingerprint: the rows' checksum tells.
  bad = *OpenMapStore(pb, OpenMode::kReadOnly)->LoadIndexBlob(kNodeIndexName);
  bad.fingerprint = good.fingerprint;
  put(bad);
  ExpectErrorContaining([&] { open(StoredIndexUse::kUse); }, {pa, "an index of another matrix"});
  // The good one again: used.
  put(good);
  bool from_store = false;
  OpenIndex(pa, la, kNodeIndexName, 2, ra, {}, {}, &from_store);
  EXPECT_TRUE(from_store);
}

}  // namespace
}  // namespace robohop::localization
