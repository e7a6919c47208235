// Foreign, corrupt, newer and incomplete files: every one is refused with a
// robohop::Error that names the file, and opening them never modifies them.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "robohop/storage/map_store.h"
#include "robohop/testing/test_maps.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {
namespace fs = std::filesystem;
using testing::ExecuteRawSql;
using testing::ExpectErrorContaining;
using testing::MakeTestMap;
using testing::ReadFileBytes;

void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

// Both modes refuse the file with `message`, and neither changes it.
void ExpectRefused(const std::string& path, const std::string& message) {
  ASSERT_TRUE(fs::exists(path));
  const std::string before = ReadFileBytes(path);
  ExpectErrorContaining([&] { LoadMap(path); }, {path, message});
  ExpectErrorContaining([&] { OpenMapStore(path, OpenMode::kReadWrite)->Load(); }, {path, message});
  const std::string after = ReadFileBytes(path);
  std::string diff;
  for (std::size_t i = 0; i < std::min(after.size(), before.size()) && diff.size() < 80; ++i)
    if (after[i] != before[i]) diff += std::to_string(i) + " ";
  EXPECT_TRUE(after == before) << "opening changed " << path << " (" << before.size() << " -> "
                               << after.size() << " bytes; differing offsets: " << diff << ")";
}

TEST(MapStoreErrors, TextFileIsNotAnSqliteDatabase) {
  testing::TempDir dir;
  const std::string path = dir.File("notes.db");
  WriteFile(path, "frame,x,y\n0,1.5,2.5\nthis is not a database\n");
  ExpectRefused(path, "is not an SQLite database");
}

TEST(MapStoreErrors, PngRenamedIsNotAnSqliteDatabase) {
  testing::TempDir dir;
  const std::string path = dir.File("image.db");
  std::vector<std::uint8_t> png;
  ASSERT_TRUE(cv::imencode(".png", cv::Mat(64, 64, CV_8UC3, cv::Scalar(10, 200, 30)), png));
  WriteFile(path, std::string(png.begin(), png.end()));
  ExpectRefused(path, "is not an SQLite database");
}

TEST(MapStoreErrors, TruncatedMapIsCorrupt) {
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  SaveNewMap(MakeTestMap({.frames = 30, .nodes_per_frame = 6, .descriptor_dim = 64}), path);
  const auto size = fs::file_size(path);
  ASSERT_GT(size, 8u * 4096u);  // spans many pages
  fs::resize_file(path, size / 2);
  ExpectErrorContaining([&] { LoadMap(path); }, {path, "corrupt"});
}

TEST(MapStoreErrors, ForeignSqliteDatabaseIsNotARobohopMap) {
  testing::TempDir dir;
  const std::string path = dir.File("colmap.db");
  ExecuteRawSql(path, "CREATE TABLE cameras(camera_id INTEGER PRIMARY KEY, model INT);"
                      "INSERT INTO cameras VALUES(1, 2);");
  ExpectRefused(path, "is not a robohop map");
}

TEST(MapStoreErrors, EmptyFileIsNotARobohopMapForReading) {
  testing::TempDir dir;
  const std::string path = dir.File("empty.db");
  WriteFile(path, "");
  ExpectErrorContaining([&] { LoadMap(path); }, {path, "is not a robohop map"});
  EXPECT_EQ(fs::file_size(path), 0u);
}

// A valid map file with `sql` applied to it must be refused with `message`.
struct Damage {
  std::string name;
  std::string sql;
  std::string message;
};

class MapStoreDamage : public ::testing::TestWithParam<Damage> {};

TEST_P(MapStoreDamage, IsRefusedNamingTheFile) {
  testing::TempDir dir;
  const std::string path = dir.File("map.db");
  SaveNewMap(MakeTestMap({.frames = 3, .nodes_per_frame = 3, .clip_dim = 4}), path);
  ASSERT_NO_THROW(LoadMap(path));
  ExecuteRawSql(path, GetParam().sql);
  ExpectRefused(path, GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(
    All, MapStoreDamage,
    ::testing::Values(
        Damage{"NewerSchema", "PRAGMA user_version = " + std::to_string(kMapSchemaVersion + 1),
               "was written by a newer robohop (schema " + std::to_string(kMapSchemaVersion + 1) +
                   " > " + std::to_string(kMapSchemaVersion) + ")"},
        Damage{"OtherApplicationId", "PRAGMA application_id = 1234", "is not a robohop map"},
        Damage{"MissingTable", "DROP TABLE clip", "is not a robohop map (table 'clip' is missing)"},
        Damage{"CompleteFlagRemoved", "DELETE FROM metadata WHERE key = 'complete'",
               "is incomplete (an interrupted build?)"},
        Damage{"ShortDescriptorBlob",
               "UPDATE descriptors SET data = substr(data, 1, 20) WHERE node_id = 4",
               "descriptors row of node 4 has a blob of 20 bytes, expected dim * 4 = 32"},
        Damage{"WrongDescriptorDtype", "UPDATE descriptors SET dtype = 'f64' WHERE node_id = 0",
               "descriptors row of node 0 has dtype 'f64', not 'f32' or 'f16'"},
        Damage{"F16DescriptorBlobOfWrongSize", "UPDATE descriptors SET dtype = 'f16' WHERE node_id = 3",
               "descriptors row of node 3 has a blob of 32 bytes, expected dim * 2 = 16 ('f16')"},
        Damage{"F16ClipBlobOfWrongSize",
               "UPDATE clip SET dtype = 'f16', data = substr(data, 1, 6) WHERE node_id = 2",
               "clip row of node 2 has a blob of 6 bytes, expected dim * 2 ="},
        Damage{"WrongDescriptorDim", "UPDATE descriptors SET dim = 4 WHERE node_id = 2",
               "has dim 4"},
        Damage{"MissingDescriptorRow", "DELETE FROM descriptors WHERE node_id = 8",
               "descriptors has 8 rows for 9 nodes"},
        Damage{"ShortClipBlob", "UPDATE clip SET data = substr(data, 1, 3) WHERE node_id = 1",
               "clip row of node 1 has a blob of 3 bytes"},
        Damage{"RleNotSummingToMaskSize",
               "UPDATE segments SET rle = substr(rle, 1, length(rle) - 4) WHERE node_id = 5",
               "the mask of node 5: RLE counts sum to"},
        Damage{"RleBlobOfOddSize", "UPDATE segments SET rle = substr(rle, 1, 6) WHERE node_id = 2",
               "RLE blob of 6 bytes"},
        Damage{"NodeFrameOutOfRange", "UPDATE segments SET frame_id = 99 WHERE node_id = 0",
               "node 0 refers to frame 99 but the map has 3 frames"},
        Damage{"MissingFrame", "DELETE FROM frames WHERE frame_id = 1", "frame 1 is missing"},
        Damage{"EdgeTypeContradictsFrames", "UPDATE edges SET type = 1 WHERE rowid = 1",
               "is inconsistent: map: edge (0, 1) has a type that contradicts its frames"},
        // Issue 13, cases 4, 5 and 7.
        Damage{"CorruptBuildOptions",
               "UPDATE metadata SET value = '{not json' WHERE key = 'build_options_json'",
               "metadata 'build_options_json' is not valid JSON"},
        Damage{"EmptyFrameSize", "UPDATE frames SET width = 0, height = 0 WHERE frame_id = 1",
               "frame 1 width is 0, out of range"},
        Damage{"HugeFrameSize", "UPDATE frames SET width = 65536, height = 65536 WHERE frame_id = 0",
               "frame 0 width is 65536, out of range"},
        Damage{"MaskOfAnotherSizeThanItsFrame",
               "UPDATE segments SET mask_height = 65536, mask_width = 65536, "
               "rle = x'ffffffff0000000001000000' WHERE node_id = 0",
               "the mask of node 0 is 65536x65536 (width x height) but its frame 0 is 40x30"},
        Damage{"DescriptorDimClaimingMoreThanTheFile",
               "UPDATE metadata SET value = '65536' WHERE key = 'descriptor_dim'",
               "descriptors would need 9 x 65536 values, more than the file's"},
        Damage{"BadDescriptorDimMetadata",
               "UPDATE metadata SET value = 'eight' WHERE key = 'descriptor_dim'",
               "metadata 'descriptor_dim' = 'eight'"},
        // Issue 26: session rows.
        Damage{"MissingSessionsTable", "DROP TABLE sessions", "is not a robohop map (table 'sessions' is missing)"},
        Damage{"NoSessionRecord", "DELETE FROM sessions",
               "is corrupt: it has no session records (schema 3 stores at least one)"},
        Damage{"SessionIdNotHex", "UPDATE sessions SET id = 'Day-Left' WHERE session = 0",
               "is corrupt: session 0 ('map') has id 'Day-Left', not 32 lower-case hex digits"},
        Damage{"SessionNumbersWithAGap", "UPDATE sessions SET session = 1 WHERE session = 0",
               "is corrupt: session 0 is missing (next stored session is 1)"},
        Damage{"SessionOfOtherDescriptors", "UPDATE sessions SET descriptor_dim = 16",
               "is corrupt: session 0 ('map') has descriptors 'test-descriptor' of dim 16 but the map's are "
               "'test-descriptor' of dim 8"},
        Damage{"SessionDescriptorDimOutOfRange", "UPDATE sessions SET descriptor_dim = -1",
               "is corrupt: session 0 descriptor_dim is -1, out of range"},
        Damage{"SessionBuildOptionsNotJson", "UPDATE sessions SET build_options_json = '{nope'",
               "is corrupt: session 0 ('map') has build options that are not valid JSON"},
        Damage{"FrameOfAMissingSession", "UPDATE frames SET session = 1 WHERE frame_id = 2",
               "is corrupt: frame 2 belongs to session 1 but the file has 1 sessions"},
        Damage{"FramesOfASessionNotContiguous",
               "INSERT INTO sessions SELECT 1, 'ffffffffffffffffffffffffffffffff', 'b', '', '', '', descriptor_name, "
               "descriptor_dim FROM sessions; UPDATE frames SET session = 1 WHERE frame_id = 0",
               "is inconsistent: map: the frames of a session are not contiguous at frame 1"},
        Damage{"InterEdgeAcrossSessions",
               "INSERT INTO sessions SELECT 1, 'ffffffffffffffffffffffffffffffff', 'b', '', '', '', descriptor_name, "
               "descriptor_dim FROM sessions; UPDATE frames SET session = 1 WHERE frame_id = 2",
               "has a type that contradicts its frames or sessions"},
        Damage{"CrossSessionEdgeWithinASession", "UPDATE edges SET type = 2 WHERE type = 1",
               "has a type that contradicts its frames or sessions"},
        Damage{"NegativeInliers", "UPDATE edges SET inliers = -1 WHERE rowid = 1", "edge 0 inliers is -1, out of range"},
        Damage{"StaleMarkOfASessionNotInTheMap", "INSERT INTO stale_nodes VALUES(2, 0, 5)",
               "is inconsistent: map: stale mark 0 (node 2) is out of range or out of order"}),
    [](const ::testing::TestParamInfo<Damage>& info) { return info.param.name; });

}  // namespace
}  // namespace robohop
