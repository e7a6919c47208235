#include "robohop/storage/map_store.h"

#include <signal.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cerrno>
#include <cstring>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <sqlite3.h>

#include "robohop/core/error.h"
#include "robohop/testing/test_maps.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {
namespace fs = std::filesystem;
using testing::ExecuteRawSql;
using testing::MakeOldSchema;
using testing::ExpectErrorContaining;
using testing::ExpectMapsEqual;
using testing::MakeTestMap;
using testing::PrefixMap;
using testing::QueryRawText;
using testing::ReadFileBytes;
using testing::TestMapOptions;

// The pid of a process that has exited (and been reaped).
pid_t DeadPid() {
  const pid_t pid = fork();
  if (pid == 0) _exit(0);
  waitpid(pid, nullptr, 0);
  return pid;
}

std::vector<std::string> FileNames(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(MapStore, DefaultOptionsAreValid) {
  std::string error;
  EXPECT_TRUE(MapStoreOptions{}.IsValid(&error)) << error;
  MapStoreOptions bad;
  bad.busy_timeout_ms = 0;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("busy_timeout_ms"), std::string::npos);
}

TEST(MapStore, RoundTripKeepsEveryField) {
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  TopologicalMap map = MakeTestMap({.frames = 3, .nodes_per_frame = 4, .clip_dim = 5});
  map.segments[1].mask = RleMask{};  // an empty mask is stored as such
  ASSERT_GT(map.CountEdges(EdgeType::kIntra), 0u);
  ASSERT_GT(map.CountEdges(EdgeType::kInter), 0u);
  SaveNewMap(map, path);
  const TopologicalMap loaded = LoadMap(path);
  ExpectMapsEqual(map, loaded);
  EXPECT_EQ(OpenMapStore(path, OpenMode::kReadOnly)->NumStoredFrames(), 3u);
}

// plan and info load the graph alone: the same frames, nodes, geometry,
// edges and options, without masks and vectors.
TEST(MapStore, LoadsTheGraphAloneWhenAsked) {
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  const TopologicalMap map = MakeTestMap({.frames = 3, .nodes_per_frame = 4, .clip_dim = 5});
  SaveNewMap(map, path);
  const TopologicalMap graph = LoadMap(path, MapParts{.masks = false, .vectors = false});
  ASSERT_EQ(graph.NumNodes(), map.NumNodes());
  EXPECT_EQ(graph.frames.size(), map.frames.size());
  EXPECT_EQ(graph.build_options_json, map.build_options_json);
  EXPECT_EQ(graph.descriptor_name, map.descriptor_name);
  ASSERT_EQ(graph.edges.size(), map.edges.size());
  for (std::size_t i = 0; i < map.edges.size(); ++i) {
    EXPECT_EQ(graph.edges[i].source, map.edges[i].source);
    EXPECT_EQ(graph.edges[i].target, map.edges[i].target);
    EXPECT_EQ(graph.edges[i].type, map.edges[i].type);
  }
  for (std::size_t i = 0; i < map.NumNodes(); ++i) {
    EXPECT_EQ(graph.nodes[i].frame, map.nodes[i].frame);
    EXPECT_EQ(graph.nodes[i].x, map.nodes[i].x);
    EXPECT_EQ(graph.segments[i].bbox, map.segments[i].bbox);
    EXPECT_EQ(graph.segments[i].area, map.segments[i].area);
    EXPECT_EQ(graph.segments[i].mask, RleMask{});
  }
  EXPECT_EQ(graph.descriptors.rows(), static_cast<Eigen::Index>(map.NumNodes()));
  EXPECT_EQ(graph.descriptors.cols(), 0);
  EXPECT_FALSE(graph.clip.has_value());
  // Masks without vectors, and vectors without masks.
  const TopologicalMap masks = LoadMap(path, MapParts{.masks = true, .vectors = false});
  EXPECT_EQ(masks.segments[2].mask, map.segments[2].mask);
  const TopologicalMap vectors = LoadMap(path, MapParts{.masks = false, .vectors = true});
  EXPECT_TRUE(vectors.descriptors.isApprox(map.descriptors));
  ASSERT_TRUE(vectors.clip.has_value());
}

TEST(MapStore, FileHeaderAndMetadataFollowTheSchema) {
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  const TopologicalMap map = MakeTestMap({.frames = 2, .clip_dim = 3});
  SaveNewMap(map, path);
  EXPECT_EQ(QueryRawText(path, "PRAGMA application_id"), std::to_string(0x52484F50));
  EXPECT_EQ(QueryRawText(path, "PRAGMA user_version"), std::to_string(kMapSchemaVersion));
  EXPECT_EQ(QueryRawText(path, "PRAGMA journal_mode"), "delete");
  const auto meta = [&](const std::string& key) {
    return QueryRawText(path, "SELECT value FROM metadata WHERE key = '" + key + "'");
  };
  EXPECT_EQ(meta("complete"), "1");
  EXPECT_EQ(meta("created_by"), "robohop 0.1.0");
  EXPECT_EQ(meta("descriptor_name"), map.descriptor_name);
  EXPECT_EQ(meta("descriptor_dim"), "8");
  EXPECT_EQ(meta("clip_dim"), "3");
  EXPECT_EQ(meta("build_options_json"), map.build_options_json);
  EXPECT_EQ(QueryRawText(path, "SELECT count(*) FROM edges WHERE type = 1"),
            std::to_string(map.CountEdges(EdgeType::kInter)));
  EXPECT_EQ(QueryRawText(path, "SELECT length(data) FROM descriptors WHERE node_id = 0"), "32");
  // RLE blob: the uint32 counts, little-endian.
  const RleMask& mask = map.segments[0].mask;
  EXPECT_EQ(QueryRawText(path, "SELECT length(rle) FROM segments WHERE node_id = 0"),
            std::to_string(4 * mask.counts.size()));
  const std::uint32_t c = mask.counts[0];
  char hex[9];
  std::snprintf(hex, sizeof hex, "%02X%02X%02X%02X", c & 0xff, (c >> 8) & 0xff, (c >> 16) & 0xff,
                c >> 24);
  EXPECT_EQ(QueryRawText(path, "SELECT hex(substr(rle, 1, 4)) FROM segments WHERE node_id = 0"), hex);
}

TEST(MapStore, RoundTripWithoutClipAndOfAnEmptyMap) {
  testing::TempDir dir;
  const TopologicalMap map = MakeTestMap({.frames = 2, .nodes_per_frame = 2});
  SaveNewMap(map, dir.File("a.db"));
  const TopologicalMap loaded = LoadMap(dir.File("a.db"));
  EXPECT_FALSE(loaded.clip.has_value());
  ExpectMapsEqual(map, loaded);

  TopologicalMap empty;
  empty.descriptor_name = "none";
  empty.descriptors = Matrix(0, 16);
  SaveNewMap(empty, dir.File("b.db"));
  const TopologicalMap loaded_empty = LoadMap(dir.File("b.db"));
  ExpectMapsEqual(empty, loaded_empty);
}

TEST(MapStore, AppendEqualsTheFullMap) {
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  const TopologicalMap full = MakeTestMap({.frames = 4, .nodes_per_frame = 3, .clip_dim = 4});
  const TopologicalMap first_two = PrefixMap(full, 2);
  ASSERT_LT(first_two.edges.size(), full.edges.size());
  SaveNewMap(first_two, path);
  {
    const auto store = OpenMapStore(path, OpenMode::kReadWrite);
    EXPECT_EQ(store->NumStoredFrames(), 2u);
    ExpectMapsEqual(first_two, store->Load());
    store->Save(full, FrameId(2));
    EXPECT_EQ(store->NumStoredFrames(), 4u);
  }
  ExpectMapsEqual(full, LoadMap(path));
  // No new frame, one new edge between stored nodes: only the edge is added.
  TopologicalMap more = full;
  more.edges.push_back(MakeEdge(NodeId(0), NodeId(10), EdgeType::kInter, 0.25f));
  OpenMapStore(path, OpenMode::kReadWrite)->Save(more, FrameId(4));
  ExpectMapsEqual(more, LoadMap(path));
}

// Rows are inserted many to a statement (256, fewer where SQLite allows
// fewer parameters) and the rest one by one: maps of node, edge and frame
// counts that are not multiples of that, new and appended across a batch,
// load back equal, edges in their order.
TEST(MapStore, RowsWrittenManyAStatementLoadBackInOrderNewAndAppended) {
  testing::TempDir dir;
  const TopologicalMap full =
      MakeTestMap({.frames = 23, .nodes_per_frame = 29, .clip_dim = 4, .keypoints_per_frame = 5, .sessions = 2});
  ASSERT_GT(full.NumNodes(), 2u * 256u);
  ASSERT_NE(full.NumNodes() % 256, 0u);
  ASSERT_GT(full.edges.size(), 3u * 256u);
  ASSERT_NE(full.edges.size() % 256, 0u);
  const std::string whole = dir.File("whole.db");
  SaveNewMap(full, whole);
  ExpectMapsEqual(full, LoadMap(whole));
  const std::string appended = dir.File("appended.db");
  const TopologicalMap first = PrefixMap(full, 9);  // 261 nodes: one batch and 5 more
  ASSERT_EQ(first.NumNodes(), 261u);
  SaveNewMap(first, appended);
  OpenMapStore(appended, OpenMode::kReadWrite)->Save(full, FrameId(9));
  ExpectMapsEqual(full, LoadMap(appended));
}

// Issue 28: descriptors and CLIP vectors stored as IEEE halves ('f16',
// dim x 2 bytes a row) when the map's build options say descriptor_storage
// "float16", read back as floats within half precision.
void ExpectWithinHalfPrecision(const Matrix& expected, const Matrix& actual, const char* what) {
  ASSERT_EQ(expected.rows(), actual.rows()) << what;
  ASSERT_EQ(expected.cols(), actual.cols()) << what;
  double worst = 0;
  for (Eigen::Index i = 0; i < expected.size(); ++i) {
    const float e = expected.data()[i], a = actual.data()[i];
    // Round to nearest: half the spacing of an 11-bit significand, and of the
    // subnormals below 2^-14.
    const double tolerance = std::abs(e) * std::ldexp(1.0, -11) + std::ldexp(1.0, -25);
    ASSERT_LE(std::abs(double(a) - e), tolerance) << what << " value " << i << ": " << e << " -> " << a;
    worst = std::max(worst, std::abs(double(a) - e));
  }
  EXPECT_GT(worst, 0) << what << ": stored as halves, some value must round";
}

TopologicalMap WithDescriptorStorage(TopologicalMap map, const std::string& storage) {
  map.build_options_json = "{\"descriptor_storage\":\"" + storage + "\"}";
  return map;
}

TEST(MapStore, Float16MapRoundTripsWithinHalfPrecision) {
  testing::TempDir dir;
  const std::string path = dir.File("half.db");
  const TopologicalMap map =
      WithDescriptorStorage(MakeTestMap({.frames = 23, .nodes_per_frame = 29, .descriptor_dim = 128, .clip_dim = 6}), "float16");
  SaveNewMap(map, path);
  EXPECT_EQ(QueryRawText(path, "SELECT group_concat(DISTINCT dtype) FROM descriptors"), "f16");
  EXPECT_EQ(QueryRawText(path, "SELECT group_concat(DISTINCT dtype) FROM clip"), "f16");
  EXPECT_EQ(QueryRawText(path, "SELECT group_concat(DISTINCT length(data)) FROM descriptors"), "256");  // 128 x 2
  EXPECT_EQ(QueryRawText(path, "SELECT group_concat(DISTINCT length(data)) FROM clip"), "12");         // 6 x 2
  TopologicalMap loaded = LoadMap(path);
  ExpectWithinHalfPrecision(map.descriptors, loaded.descriptors, "descriptors");
  ASSERT_TRUE(loaded.clip.has_value());
  ExpectWithinHalfPrecision(*map.clip, *loaded.clip, "clip");
  // Everything else exactly as saved; stored again, the halves are exact.
  TopologicalMap expected = map;
  expected.descriptors = loaded.descriptors;
  expected.clip = loaded.clip;
  ExpectMapsEqual(expected, loaded);
  const std::string again = dir.File("again.db");
  SaveNewMap(loaded, again);
  ExpectMapsEqual(loaded, LoadMap(again));
  // The float32 file of the same map holds at least the halved bytes more.
  const std::string full = dir.File("full.db");
  SaveNewMap(WithDescriptorStorage(map, "float32"), full);
  EXPECT_GE(fs::file_size(full), fs::file_size(path) + map.NumNodes() * (128 + 6) * 2) << map.NumNodes();
}

TEST(MapStore, Float32MapsLoadBitExact) {
  testing::TempDir dir;
  for (const std::string options : {"", "{}", "{\"descriptor_storage\":\"float32\"}"}) {
    TopologicalMap map = MakeTestMap({.frames = 5, .nodes_per_frame = 7, .clip_dim = 4});
    map.build_options_json = options;
    const std::string path = dir.File("f32.db");
    SaveNewMap(map, path);
    EXPECT_EQ(QueryRawText(path, "SELECT group_concat(DISTINCT dtype) FROM descriptors"), "f32") << options;
    const TopologicalMap loaded = LoadMap(path);
    ASSERT_EQ(loaded.descriptors.size(), map.descriptors.size());
    EXPECT_EQ(std::memcmp(loaded.descriptors.data(), map.descriptors.data(), map.descriptors.size() * 4), 0);
    ASSERT_TRUE(loaded.clip.has_value());
    EXPECT_EQ(std::memcmp(loaded.clip->data(), map.clip->data(), map.clip->size() * 4), 0);
    ExpectMapsEqual(map, loaded);
  }
  // A descriptor_storage that is neither is refused naming the file and the option.
  ExpectErrorContaining([&] { SaveNewMap(WithDescriptorStorage(MakeTestMap({}), "float8"), dir.File("bad.db")); },
                        {"bad.db", "descriptor_storage is \"float8\", not \"float32\" or \"float16\""});
  EXPECT_FALSE(fs::exists(dir.File("bad.db")));
}

// An append (map --append, merge --into) writes as the file's rows are
// stored, whatever the appended map's build options say.
TEST(MapStore, AppendToAFloat16MapStaysFloat16AndToAFloat32MapFloat32) {
  testing::TempDir dir;
  const TopologicalMap full = MakeTestMap({.frames = 12, .nodes_per_frame = 30, .clip_dim = 4});
  const std::string half = dir.File("half.db");
  SaveNewMap(WithDescriptorStorage(PrefixMap(full, 3), "float16"), half);
  {
    const auto store = OpenMapStore(half, OpenMode::kReadWrite);
    TopologicalMap appended = full;
    appended.build_options_json = "{}";  // even options without it: the file's rows decide
    store->Save(appended, FrameId(3));
  }
  EXPECT_EQ(QueryRawText(half, "SELECT group_concat(DISTINCT dtype) FROM descriptors"), "f16");
  EXPECT_EQ(QueryRawText(half, "SELECT group_concat(DISTINCT dtype) FROM clip"), "f16");
  const TopologicalMap loaded = LoadMap(half);
  ExpectWithinHalfPrecision(full.descriptors, loaded.descriptors, "descriptors");
  ExpectWithinHalfPrecision(*full.clip, *loaded.clip, "clip");

  const std::string single = dir.File("single.db");
  SaveNewMap(PrefixMap(full, 3), single);
  OpenMapStore(single, OpenMode::kReadWrite)->Save(WithDescriptorStorage(full, "float16"), FrameId(3));
  EXPECT_EQ(QueryRawText(single, "SELECT group_concat(DISTINCT dtype) FROM descriptors"), "f32");
  const TopologicalMap exact = LoadMap(single);
  EXPECT_EQ(std::memcmp(exact.descriptors.data(), full.descriptors.data(), full.descriptors.size() * 4), 0);
}

TEST(MapStore, KeypointsRoundTripAndAppend) {
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  const TopologicalMap full = MakeTestMap({.frames = 4, .nodes_per_frame = 3, .keypoints_per_frame = 20});
  ASSERT_EQ(full.keypoints.size(), 4u);
  ASSERT_TRUE(full.keypoints[1].empty());  // a frame without keypoints keeps its row
  SaveNewMap(PrefixMap(full, 2), path);
  ExpectMapsEqual(PrefixMap(full, 2), LoadMap(path));
  OpenMapStore(path, OpenMode::kReadWrite)->Save(full, FrameId(2));
  const TopologicalMap loaded = LoadMap(path);
  ExpectMapsEqual(full, loaded);
  EXPECT_EQ(loaded.keypoints[0].segment.front(), -1);
  // Appending frames without keypoints to it, or with keypoints to a map
  // without them, is refused and changes nothing.
  TopologicalMap without = full;
  without.keypoints.clear();
  ExpectErrorContaining([&] { OpenMapStore(path, OpenMode::kReadWrite)->Save(without, FrameId(4)); },
                        {"map.db", "stores keypoints"});
  const std::string plain = dir.File("plain.db");
  SaveNewMap(PrefixMap(without, 2), plain);
  ExpectErrorContaining([&] { OpenMapStore(plain, OpenMode::kReadWrite)->Save(full, FrameId(2)); },
                        {"plain.db", "stores no keypoints"});
  EXPECT_TRUE(LoadMap(plain).keypoints.empty());
}

TEST(MapStore, ASchemaOneMapIsReadWithoutKeypointsAndMigratedWhenWritten) {
  testing::TempDir dir;
  const std::string path = dir.File("old.db");
  const TopologicalMap map = MakeTestMap({.frames = 3, .nodes_per_frame = 2});
  SaveNewMap(map, path);
  MakeOldSchema(path, 1);  // as robohop 1 wrote it
  const std::string before = ReadFileBytes(path);
  ExpectMapsEqual(map, LoadMap(path));
  EXPECT_EQ(OpenMapStore(path, OpenMode::kReadOnly)->SchemaVersion(), 1);  // read as it is
  EXPECT_EQ(ReadFileBytes(path), before);  // reading changes nothing
  EXPECT_EQ(OpenMapStore(path, OpenMode::kReadWrite)->SchemaVersion(), kMapSchemaVersion);
  EXPECT_EQ(QueryRawText(path, "PRAGMA user_version"), "3");
  EXPECT_EQ(QueryRawText(path, "SELECT count(*) FROM keypoints"), "0");
  ExpectMapsEqual(map, LoadMap(path));
}

// Issue 26: a map written before sessions loads as one session whose id is
// derived from the file's content (ImplicitSession): the same on every
// read-only load, stored by the migration, kept by later appends.
class OldSchemaSessions : public ::testing::TestWithParam<int> {};

TEST_P(OldSchemaSessions, LoadAsOneSessionWithTheSameIdOnEveryLoadAndAfterMigration) {
  testing::TempDir dir;
  const std::string path = dir.File("day_left.db");
  const TopologicalMap full = MakeTestMap({.frames = 4, .nodes_per_frame = 2, .clip_dim = 3});
  const TopologicalMap map = PrefixMap(full, 3);
  SaveNewMap(map, path);
  MakeOldSchema(path, GetParam());
  const std::string before = ReadFileBytes(path);
  const TopologicalMap first = LoadMap(path);
  ASSERT_EQ(first.sessions.size(), 1u);
  const Session& s = first.sessions[0];
  EXPECT_EQ(s.id.size(), 32u);
  EXPECT_EQ(s.id.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_EQ(s.id, ImplicitSession(map, path).id);
  EXPECT_EQ(s.name, "day_left");
  EXPECT_EQ(s.created, "");
  EXPECT_EQ(s.source, "");
  EXPECT_EQ(s.build_options_json, map.build_options_json);
  EXPECT_EQ(s.descriptor_name, map.descriptor_name);
  EXPECT_EQ(s.descriptor_dim, 8);
  EXPECT_TRUE(first.stale_nodes.empty());
  for (const Frame& f : first.frames) EXPECT_EQ(f.session, 0u);
  ExpectMapsEqual(map, first);
  // Every read-only load, of the graph alone too, gives the same id and changes nothing.
  EXPECT_EQ(LoadMap(path).sessions.at(0).id, s.id);
  EXPECT_EQ(LoadMap(path, MapParts{.masks = false, .vectors = false}).sessions.at(0).id, s.id);
  EXPECT_EQ(ReadFileBytes(path), before);
  // A copy under another name is the same session under another name.
  fs::copy_file(path, dir.File("copy.db"));
  EXPECT_EQ(LoadMap(dir.File("copy.db")).sessions.at(0).id, s.id);
  EXPECT_EQ(LoadMap(dir.File("copy.db")).sessions.at(0).name, "copy");
  // The migration stores that record; appending keeps it.
  {
    const auto store = OpenMapStore(path, OpenMode::kReadWrite);
    EXPECT_EQ(QueryRawText(path, "PRAGMA user_version"), "3");
    EXPECT_EQ(QueryRawText(path, "SELECT id FROM sessions WHERE session = 0"), s.id);
    EXPECT_EQ(QueryRawText(path, "SELECT name FROM sessions WHERE session = 0"), "day_left");
    ExpectMapsEqual(first, store->Load());
    store->Save(full, FrameId(3));
  }
  const TopologicalMap appended = LoadMap(path);
  ASSERT_EQ(appended.sessions.size(), 1u);
  EXPECT_EQ(appended.sessions[0].id, s.id);
  ExpectMapsEqual(full, appended);
  EXPECT_EQ(QueryRawText(path, "SELECT count(*) FROM sessions"), "1");
}

INSTANTIATE_TEST_SUITE_P(Schema, OldSchemaSessions, ::testing::Values(1, 2),
                         [](const ::testing::TestParamInfo<int>& info) { return "V" + std::to_string(info.param); });

TEST(MapStore, AMultiSessionMapRoundTripsWithCrossSessionEdgesInliersAndStaleMarks) {
  testing::TempDir dir;
  const std::string path = dir.File("merged.db");
  TopologicalMap map = MakeTestMap({.frames = 6, .nodes_per_frame = 3, .clip_dim = 2, .keypoints_per_frame = 4,
                                    .sessions = 3});
  map.stale_nodes = {StaleNode{NodeId(1), 0, 1}, StaleNode{NodeId(4), 1, 2}, StaleNode{NodeId(5), 0, 2}};
  ASSERT_NO_THROW(map.Validate());
  ASSERT_EQ(map.CountEdges(EdgeType::kCrossSession), 6u);  // frames 1-2 and 3-4
  SaveNewMap(map, path);
  const TopologicalMap loaded = LoadMap(path);
  ExpectMapsEqual(map, loaded);
  EXPECT_EQ(loaded.KeyOf(NodeId(7)), (NodeKey{1, 1}));
  EXPECT_EQ(QueryRawText(path, "SELECT count(*) FROM sessions"), "3");
  EXPECT_EQ(QueryRawText(path, "SELECT group_concat(session, ',') FROM (SELECT session FROM frames ORDER BY frame_id)"),
            "0,0,1,1,2,2");
  EXPECT_EQ(QueryRawText(path, "SELECT group_concat(inliers, ',') FROM (SELECT inliers FROM edges WHERE type = 2 "
                               "ORDER BY rowid)"),
            "10,11,12,10,11,12");
  EXPECT_EQ(QueryRawText(path, "SELECT count(*) FROM edges WHERE type <> 2 AND inliers <> 0"), "0");
  EXPECT_EQ(QueryRawText(path, "SELECT count(*) FROM stale_nodes"), "3");
  // The graph alone keeps sessions, keys, edge types and marks.
  const TopologicalMap graph = LoadMap(path, MapParts{.masks = false, .vectors = false});
  ASSERT_EQ(graph.sessions.size(), 3u);
  EXPECT_EQ(graph.sessions[2].id, map.sessions[2].id);
  EXPECT_EQ(graph.frames[3].session, 1u);
  EXPECT_EQ(graph.CountEdges(EdgeType::kCrossSession), 6u);
  EXPECT_EQ(graph.stale_nodes.size(), 3u);
}

TEST(MapStore, AppendingContinuesTheStoredSessionsAndAddsNewOnes) {
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  TopologicalMap full = MakeTestMap({.frames = 6, .nodes_per_frame = 2, .sessions = 3});
  // Frames 0-2 first (sessions 0 and 1; the third record is not stored yet).
  TopologicalMap start = PrefixMap(full, 3);
  start.sessions.resize(2);
  SaveNewMap(start, path);
  EXPECT_EQ(QueryRawText(path, "SELECT count(*) FROM sessions"), "2");
  full.stale_nodes = {StaleNode{NodeId(0), 0, 2}};
  full.sessions[1].name = "renamed";  // a stored record's other fields are rewritten
  OpenMapStore(path, OpenMode::kReadWrite)->Save(full, FrameId(3));
  ExpectMapsEqual(full, LoadMap(path));
  // Marks are replaced by the map's.
  full.stale_nodes.clear();
  OpenMapStore(path, OpenMode::kReadWrite)->Save(full, FrameId(6));
  EXPECT_TRUE(LoadMap(path).stale_nodes.empty());
  // Stored sessions cannot be replaced, reordered or dropped.
  const std::string before = ReadFileBytes(path);
  TopologicalMap other = full;
  other.sessions[1].id = NewSessionId();
  ExpectErrorContaining([&] { OpenMapStore(path, OpenMode::kReadWrite)->Save(other, FrameId(6)); },
                        {"cannot save to", "map.db", "its session 1 is " + full.sessions[1].id,
                         "has " + other.sessions[1].id});
  EXPECT_EQ(ReadFileBytes(path), before);
  // A file of two sessions (the second without frames yet) and a map without records.
  const std::string two = dir.File("two.db");
  TopologicalMap first_two = PrefixMap(full, 2);
  first_two.sessions.resize(2);
  SaveNewMap(first_two, two);
  TopologicalMap none = PrefixMap(full, 2);
  none.sessions.clear();
  ExpectErrorContaining([&] { OpenMapStore(two, OpenMode::kReadWrite)->Save(none, FrameId(2)); },
                        {"two.db", "stores 2 sessions but the map to save has no session records"});
  EXPECT_EQ(ReadFileBytes(path), before);
}

TEST(MapStore, AMapWithoutSessionRecordsIsStoredAsOneImplicitSession) {
  testing::TempDir dir;
  const std::string path = dir.File("built.db");
  const TopologicalMap map = MakeTestMap({.frames = 3});
  ASSERT_TRUE(map.sessions.empty());
  SaveNewMap(map, path);  // through a partial file: named after the map
  const TopologicalMap loaded = LoadMap(path);
  ASSERT_EQ(loaded.sessions.size(), 1u);
  const Session expected = ImplicitSession(map, path);
  EXPECT_EQ(loaded.sessions[0].id, expected.id);
  EXPECT_EQ(loaded.sessions[0].name, "built");
  EXPECT_EQ(expected.name, "built");
  EXPECT_EQ(ImplicitSession(map, path + ".partial-123-4").name, "built");
  EXPECT_EQ(ImplicitSession(map, dir.File("a.b.partial-x")).name, "a.b");  // not a partial name
  // Appending a map without records continues it.
  const TopologicalMap more = MakeTestMap({.frames = 3});
  OpenMapStore(path, OpenMode::kReadWrite)->Save(more, FrameId(3));
  EXPECT_EQ(LoadMap(path).sessions.at(0).id, expected.id);
  // The id follows the content: another map has another.
  EXPECT_NE(ImplicitSession(MakeTestMap({.frames = 4}), path).id, expected.id);
  EXPECT_NE(ImplicitSession(MakeTestMap({.frames = 3, .seed = 8}), path).id, expected.id);
}

TEST(MapStore, SessionRecordsThatBreakTheRulesAreNotSaved) {
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  const TopologicalMap good = MakeTestMap({.frames = 4, .sessions = 2});
  TopologicalMap map = good;
  map.sessions[1].id = "not-hex";
  ExpectErrorContaining([&] { SaveNewMap(map, path); },
                        {"cannot save to", "session 1 ('session-1') has id 'not-hex', not 32 lower-case hex digits"});
  map = good;
  map.sessions[0].descriptor_dim = 16;
  ExpectErrorContaining([&] { SaveNewMap(map, path); },
                        {"session 0 ('session-0') has descriptors 'test-descriptor' of dim 16 but the map's are "
                         "'test-descriptor' of dim 8"});
  map = good;
  map.sessions[1].build_options_json = "{nope";
  ExpectErrorContaining([&] { SaveNewMap(map, path); }, {"session 1", "build options that are not valid JSON"});
  EXPECT_FALSE(fs::exists(path));
}

TEST(MapStore, KeypointRowsThatDisagreeWithTheirCountsAreCorrupt) {
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  SaveNewMap(MakeTestMap({.frames = 3, .nodes_per_frame = 2, .keypoints_per_frame = 5}), path);
  ExecuteRawSql(path, "UPDATE keypoints SET count = 1000000 WHERE frame_id = 0");
  ExpectErrorContaining([&] { LoadMap(path); }, {"map.db", "is corrupt", "keypoints of frame 0"});
  ExecuteRawSql(path, "UPDATE keypoints SET count = 5 WHERE frame_id = 0; DELETE FROM keypoints WHERE frame_id = 2");
  ExpectErrorContaining([&] { LoadMap(path); }, {"map.db", "is corrupt", "2 rows for 3 frames"});
}

TEST(MapStore, IncrementalBuildIntoAnOpenStore) {
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  const TopologicalMap full = MakeTestMap({.frames = 5, .nodes_per_frame = 2});
  const auto store = OpenMapStore(path, OpenMode::kReadWrite);
  EXPECT_EQ(store->NumStoredFrames(), 0u);
  for (std::size_t f = 1; f <= 5; ++f)
    store->Save(PrefixMap(full, f), FrameId(static_cast<std::uint32_t>(f - 1)));
  ExpectMapsEqual(full, LoadMap(path));
}

TEST(MapStore, AppendFromTheWrongFrameIsRefusedAndChangesNothing) {
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  const TopologicalMap full = MakeTestMap({.frames = 4});
  SaveNewMap(PrefixMap(full, 2), path);
  const std::string before = ReadFileBytes(path);
  const auto store = OpenMapStore(path, OpenMode::kReadWrite);
  ExpectErrorContaining([&] { store->Save(full, FrameId(3)); },
                        {path, "holds 2 frames, cannot append from frame 3"});
  ExpectErrorContaining([&] { store->Save(full, FrameId(1)); }, {path, "holds 2 frames"});
  EXPECT_EQ(ReadFileBytes(path), before);
  ExpectMapsEqual(PrefixMap(full, 2), LoadMap(path));
}

TEST(MapStore, AppendWithOtherDescriptorsIsRefusedAndChangesNothing) {
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  SaveNewMap(PrefixMap(MakeTestMap({.frames = 4}), 2), path);
  const std::string before = ReadFileBytes(path);
  const auto store = OpenMapStore(path, OpenMode::kReadWrite);
  TopologicalMap wider = MakeTestMap({.frames = 4, .descriptor_dim = 12});
  ExpectErrorContaining([&] { store->Save(wider, FrameId(2)); },
                        {path, "of dim 8", "of dim 12"});
  TopologicalMap renamed = MakeTestMap({.frames = 4});
  renamed.descriptor_name = "other-descriptor";
  ExpectErrorContaining([&] { store->Save(renamed, FrameId(2)); },
                        {path, "'test-descriptor'", "'other-descriptor'"});
  TopologicalMap with_clip = MakeTestMap({.frames = 4, .clip_dim = 3});
  ExpectErrorContaining([&] { store->Save(with_clip, FrameId(2)); }, {path, "CLIP"});
  EXPECT_EQ(ReadFileBytes(path), before);
  EXPECT_NO_THROW(LoadMap(path));
}

TEST(MapStore, FailureMidWriteRollsBack) {
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  TopologicalMap full = MakeTestMap({.frames = 4});
  SaveNewMap(PrefixMap(full, 2), path);
  // Frames 2-3 are written before the last mask fails (the masks are
  // checked before any segment row is written).
  full.segments.back().mask.counts.back() += 1;
  const auto store = OpenMapStore(path, OpenMode::kReadWrite);
  ExpectErrorContaining([&] { store->Save(full, FrameId(2)); },
                        {path, "mask of node " + std::to_string(full.NumNodes() - 1)});
  EXPECT_EQ(store->NumStoredFrames(), 2u);
  ExpectMapsEqual(PrefixMap(full, 2), LoadMap(path));
}

TEST(MapStore, InvalidMapsAreNotSaved) {
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  TopologicalMap map = MakeTestMap({});
  map.descriptors = Matrix::Zero(1, 8);
  ExpectErrorContaining([&] { SaveNewMap(map, path); }, {path, "descriptor rows"});
  map = MakeTestMap({});
  map.build_options_json = "{not json";
  ExpectErrorContaining([&] { SaveNewMap(map, path); }, {path, "build_options_json"});
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(FileNames(dir.path()), std::vector<std::string>{});
}

TEST(MapStore, SaveNewMapReplacesAtomicallyAndLeavesNoPartialFile) {
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  {
    // Left over by a killed run (its pid is gone).
    const std::string stale = path + ".partial-" + std::to_string(DeadPid()) + "-0";
    std::ofstream(stale) << "left over by a killed run";
    std::ofstream(stale + "-journal") << "and its journal";
  }
  SaveNewMap(MakeTestMap({.frames = 2}), path);
  const TopologicalMap bigger = MakeTestMap({.frames = 5, .seed = 3});
  SaveNewMap(bigger, path);
  ExpectMapsEqual(bigger, LoadMap(path));
  EXPECT_EQ(FileNames(dir.path()), std::vector<std::string>{"map.db"});
}

TEST(MapStore, SaveNewMapKeepingAnExistingMapRefusesToReplaceIt) {
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  const TopologicalMap first = MakeTestMap({.frames = 2});
  SaveNewMap(first, path);
  // Issue 24 item 4: it exists (it did not "appear while being written").
  ExpectErrorContaining(
      [&] { SaveNewMap(MakeTestMap({.frames = 5, .seed = 3}), path, AtomicFile::Existing::kKeep); },
      {"'" + path + "' exists; pass --overwrite (Python: overwrite=True) to replace it"});
  ExpectMapsEqual(first, LoadMap(path));
  EXPECT_EQ(FileNames(dir.path()), std::vector<std::string>{"map.db"});
}

// Issue 24 item 11: SaveNewMap replaced whatever was at the path (a device,
// a FIFO, a symlink, a text file). Only a regular file that is a robohop map
// is replaced; anything else is refused naming the path and the rule, and
// left as it was (a symlink's target too), with no lock or partial file left.
TEST(MapStore, SaveNewMapReplacesOnlyARegularFileThatIsARobohopMap) {
  testing::TempDir dir;
  const TopologicalMap map = MakeTestMap({.frames = 2});
  const std::string text = dir.File("notes.txt");
  std::ofstream(text) << "not a map";
  const std::string link = dir.File("link.db");
  fs::create_symlink(text, link);
  const std::string fifo = dir.File("fifo.db");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0644), 0);
  const std::string empty = dir.File("empty.db");
  std::ofstream{empty};
  const std::string folder = dir.File("folder.db");
  fs::create_directory(folder);
  const std::string rule = "robohop replaces only a regular file that is a robohop map";
  for (const auto existing : {AtomicFile::Existing::kReplace, AtomicFile::Existing::kKeep}) {
    SCOPED_TRACE(existing == AtomicFile::Existing::kReplace ? "replace" : "keep");
    ExpectErrorContaining([&] { SaveNewMap(map, text, existing); }, {"'" + text + "'", "not a robohop map", rule});
    ExpectErrorContaining([&] { SaveNewMap(map, link, existing); }, {"'" + link + "'", "symbolic link", rule});
    ExpectErrorContaining([&] { SaveNewMap(map, fifo, existing); }, {"'" + fifo + "'", "FIFO", rule});
    ExpectErrorContaining([&] { SaveNewMap(map, empty, existing); }, {"'" + empty + "'", "not a robohop map", rule});
    ExpectErrorContaining([&] { SaveNewMap(map, folder, existing); }, {folder, "directory"});
  }
  EXPECT_EQ(ReadFileBytes(text), "not a map");
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(fs::read_symlink(link), text);
  EXPECT_EQ(fs::status(fifo).type(), fs::file_type::fifo);
  EXPECT_EQ(fs::file_size(empty), 0u);
  EXPECT_EQ(FileNames(dir.path()),
            (std::vector<std::string>{"empty.db", "fifo.db", "folder.db", "link.db", "notes.txt"}));
  // A map is replaced.
  const std::string real = dir.File("map.db");
  SaveNewMap(MakeTestMap({.frames = 1}), real);
  SaveNewMap(map, real, AtomicFile::Existing::kReplace);
  ExpectMapsEqual(map, LoadMap(real));
  // The check is also on its own, for commands that refuse before working.
  ExpectErrorContaining([&] { CheckNewMapPath(link, AtomicFile::Existing::kReplace); },
                        {"'" + link + "'", "symbolic link"});
  EXPECT_NO_THROW(CheckNewMapPath(real, AtomicFile::Existing::kReplace));
  EXPECT_NO_THROW(CheckNewMapPath(dir.File("new.db"), AtomicFile::Existing::kKeep));
}

// The same for a device node (mknod needs CAP_MKNOD).
TEST(MapStore, SaveNewMapRefusesADeviceNode) {
  testing::TempDir dir;
  const std::string dev = dir.File("null.db");
  if (mknod(dev.c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0)
    GTEST_SKIP() << "cannot create a device node here (" << std::strerror(errno) << ")";
  ExpectErrorContaining([&] { SaveNewMap(MakeTestMap({}), dev, AtomicFile::Existing::kReplace); },
                        {"'" + dev + "'", "character device", "robohop replaces only a regular file"});
  struct stat st {};
  ASSERT_EQ(lstat(dev.c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
}

TEST(MapStore, ASecondWriterIsRefusedAtOnceNamingTheMapAndTheHolder) {
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  const TopologicalMap map = MakeTestMap({.frames = 2});
  SaveNewMap(map, path);
  {
    const MapWriteLock lock(path);
    const std::string pid = "pid " + std::to_string(getpid());
    // "At once": this thread holds the lock throughout, so a writer that
    // waited for it would never return (flock of another open file blocks in
    // the same process too); returning with this error is the refusal.
    ExpectErrorContaining([&] { SaveNewMap(MakeTestMap({.frames = 3}), path); },
                          {path, "is being written by another robohop process", pid});
    ExpectErrorContaining([&] { OpenMapStore(path, OpenMode::kReadWrite); }, {path, pid});
    ExpectMapsEqual(map, LoadMap(path));  // readers need no lock
    SaveNewMap(map, lock, AtomicFile::Existing::kReplace);  // the holder may write
  }
  EXPECT_EQ(FileNames(dir.path()), std::vector<std::string>{"map.db"});  // lock file removed
  OpenMapStore(path, OpenMode::kReadWrite);                               // free again
}

// Kills a child process in the middle of a write transaction on `path` that
// has spilled pages into the file: a hot journal is left beside it.
void KillMidTransaction(const std::string& path) {
  const pid_t pid = fork();
  if (pid == 0) {
    sqlite3* db = nullptr;
    sqlite3_open(path.c_str(), &db);
    sqlite3_exec(db,
                 "PRAGMA cache_size = 2; BEGIN; DELETE FROM edges; "
                 "UPDATE descriptors SET data = zeroblob(length(data));"
                 "INSERT INTO metadata SELECT 'junk' || node_id, hex(randomblob(3000)) FROM segments;",
                 nullptr, nullptr, nullptr);
    raise(SIGKILL);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_TRUE(fs::exists(path + "-journal"));
}

TEST(MapStore, AReaderRollsBackAHotJournalRestoringTheLastCommit) {
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  const TopologicalMap map = MakeTestMap({.frames = 6, .nodes_per_frame = 5, .descriptor_dim = 64});
  SaveNewMap(map, path);
  const std::string before = ReadFileBytes(path);
  KillMidTransaction(path);
  ASSERT_NE(ReadFileBytes(path), before);  // torn: the spilled pages are in the file
  ExpectMapsEqual(map, LoadMap(path));     // a read-only command rolls back
  EXPECT_EQ(ReadFileBytes(path), before);  // byte for byte
  EXPECT_FALSE(fs::exists(path + "-journal"));
}

TEST(MapStore, AHotJournalThatCannotBeRolledBackIsExplained) {
  if (geteuid() == 0) GTEST_SKIP() << "root may write a read-only file";
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  SaveNewMap(MakeTestMap({}), path);
  KillMidTransaction(path);
  chmod(path.c_str(), 0444);
  ExpectErrorContaining([&] { LoadMap(path); },
                        {path, "hot journal", "interrupted write", "roll it back"});
  chmod(path.c_str(), 0644);
  EXPECT_NO_THROW(LoadMap(path));
}

TEST(MapStore, AnAppendWhileAReaderHoldsATransactionFailsInBoundedTimeSayingWhy) {
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  // Larger than SQLite's default 2 MB page cache, which made the append spill
  // and wait forever for the reader.
  const TopologicalMap full = MakeTestMap({.frames = 12, .nodes_per_frame = 30, .descriptor_dim = 2048});
  const TopologicalMap first = PrefixMap(full, 2);
  SaveNewMap(first, path);
  sqlite3* reader = nullptr;
  ASSERT_EQ(sqlite3_open_v2(path.c_str(), &reader, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(reader, "BEGIN; SELECT count(*) FROM segments;", nullptr, nullptr, nullptr),
            SQLITE_OK);
  MapStoreOptions options;
  options.busy_timeout_ms = 1500;
  std::vector<std::string> notices;
  options.on_wait = [&](const std::string& s) { notices.push_back(s); };
  // Bounded by the busy timeout: the reader (this thread) keeps its
  // transaction throughout, so the Save returns only by giving up after
  // busy_timeout_ms, as the message says, having announced its wait once.
  ExpectErrorContaining([&] { OpenMapStore(path, OpenMode::kReadWrite, options)->Save(full, FrameId(2)); },
                        {path, "locked by another connection", "reader", "1500 ms", "committing",
                         "the map is as before"});
  ASSERT_EQ(notices.size(), 1u);
  EXPECT_NE(notices[0].find(path), std::string::npos) << notices[0];
  sqlite3_exec(reader, "COMMIT", nullptr, nullptr, nullptr);
  sqlite3_close(reader);
  ExpectMapsEqual(first, LoadMap(path));
  OpenMapStore(path, OpenMode::kReadWrite, options)->Save(full, FrameId(2));
  ExpectMapsEqual(full, LoadMap(path));
}

TEST(MapStore, ReadOnlyOpenOfAMissingPathCreatesNothing) {
  testing::TempDir dir;
  const std::string path = dir.File("missing.db");
  ExpectErrorContaining([&] { OpenMapStore(path, OpenMode::kReadOnly); }, {path, "does not exist"});
  ExpectErrorContaining([&] { LoadMap(path); }, {path});
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(MapStore, ReadOnlyStoreCreatesNoSideFilesAndRefusesToSave) {
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  const TopologicalMap map = MakeTestMap({});
  SaveNewMap(map, path);
  const std::string before = ReadFileBytes(path);
  const auto store = OpenMapStore(path, OpenMode::kReadOnly);
  store->Load();
  ExpectErrorContaining([&] { store->Save(map, FrameId(4)); }, {path, "read-only"});
  EXPECT_EQ(ReadFileBytes(path), before);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

TEST(MapStore, ReadWriteOpenOfADirectoryOrMissingFolderFails) {
  testing::TempDir dir;
  ExpectErrorContaining([&] { OpenMapStore(dir.path().string(), OpenMode::kReadWrite); },
                        {dir.path().string(), "directory"});
  const std::string nested = dir.File("no/such/dir/map.db");
  ExpectErrorContaining([&] { OpenMapStore(nested, OpenMode::kReadWrite); }, {nested});
}

TEST(MapStore, ANeverSavedStoreIsIncomplete) {
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  OpenMapStore(path, OpenMode::kReadWrite);
  ExpectErrorContaining([&] { LoadMap(path); }, {path, "is incomplete (an interrupted build?)"});
}

TEST(MapStore, ALockedFileFailsWithinTheBusyTimeout) {
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  SaveNewMap(MakeTestMap({}), path);
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &other), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr), SQLITE_OK);
  MapStoreOptions options;
  options.busy_timeout_ms = 50;
  ExpectErrorContaining([&] { OpenMapStore(path, OpenMode::kReadOnly, options)->Load(); },
                        {path, "locked"});
  sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_close(other);
  EXPECT_NO_THROW(OpenMapStore(path, OpenMode::kReadOnly, options)->Load());
}

}  // namespace
}  // namespace robohop
