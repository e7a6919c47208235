// A full disk (issue 13 cases 3 and 7): every writing command fails with a
// message saying the disk is full, exit 1, leaves no partial or truncated
// file, and never changes or loses an existing map. The disk is a small
// tmpfs the test mounts (root only; skipped with a message otherwise) and
// fills with a file, leaving 0 to 256 KiB free.
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "robohop/cli/cli_test_util.h"
#include "robohop/simulation/demo_sequence.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {
namespace fs = std::filesystem;

std::string ReadBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::set<std::string> Listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

class FullDisk : public ::testing::Test {
 protected:
  void SetUp() override {
    disk_ = tmp_.path() / "disk";
    fs::create_directories(disk_);
    if (geteuid() != 0) GTEST_SKIP() << "mounting a small tmpfs needs root; full-disk cases not run";
    if (mount("tmpfs", disk_.c_str(), "tmpfs", 0, "size=8m") != 0) {
      GTEST_SKIP() << "cannot mount a tmpfs at " << disk_ << " (" << std::strerror(errno)
                   << "); full-disk cases not run";
    }
    mounted_ = true;
    simulation::DemoSequenceOptions demo;
    demo.frames = 6;
    const auto images = simulation::RenderDemoSequence(demo);
    fs::create_directories(tmp_.path() / "images");
    for (std::size_t i = 0; i < images.size(); ++i) {
      cv::imwrite(tmp_.File("images/f" + std::to_string(10 + i) + ".png"), images[i]);
    }
  }
  void TearDown() override {
    if (mounted_) umount2(disk_.c_str(), MNT_DETACH);
  }

  // Fills the disk with a file, then frees `leave_kib` KiB of it.
  void Fill(int leave_kib) {
    const fs::path fill = disk_ / "fill";
    fs::remove(fill);
    {
      std::ofstream out(fill, std::ios::binary);
      const std::string block(4096, '\0');
      while (out.write(block.data(), block.size())) {
      }
    }
    const auto size = fs::file_size(fill);
    ASSERT_GT(size, 0u);
    fs::resize_file(fill, size > leave_kib * 1024u ? size - leave_kib * 1024u : 0);
  }
  void Unfill() { fs::remove(disk_ / "fill"); }

  std::string OnDisk(const std::string& name) const { return (disk_ / name).string(); }

  testing::TempDir tmp_;
  fs::path disk_;
  bool mounted_ = false;
};

bool SaysDiskFull(const std::string& err) {
  return err.find("disk is full") != std::string::npos ||
         err.find("No space left on device") != std::string::npos;
}

TEST_F(FullDisk, NewMapFailsAndLeavesNothing) {
  Fill(0);
  const CliRun r = RunRobohop("map " + tmp_.File("images") + " -o " + OnDisk("m.db"), tmp_);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_TRUE(SaysDiskFull(r.err)) << r.err;
  EXPECT_NE(r.err.find(OnDisk("m.db")), std::string::npos) << "names the map: " << r.err;
  EXPECT_EQ(Listing(disk_), std::set<std::string>{"fill"});
}

TEST_F(FullDisk, AppendFailsAndKeepsTheMapByteForByte) {
  CliRun r = RunRobohop("map " + tmp_.File("images/f1[0-3].png") + " -o " + OnDisk("m.db"), tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string before = ReadBytes(OnDisk("m.db"));
  for (int leave_kib : {0, 16, 64, 256}) {
    SCOPED_TRACE("free KiB: " + std::to_string(leave_kib));
    Fill(leave_kib);
    r = RunRobohop("map " + tmp_.File("images/f1[45].png") + " -o " + OnDisk("m.db") + " --append",
                   tmp_);
    if (r.code == 0) {  // it fitted: nothing to check at this size, but nothing fits in 0 KiB
      EXPECT_NE(leave_kib, 0) << "the append succeeded on a full disk";
      continue;
    }
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_TRUE(SaysDiskFull(r.err)) << r.err;
    EXPECT_EQ(ReadBytes(OnDisk("m.db")), before);
    EXPECT_EQ(Listing(disk_), (std::set<std::string>{"fill", "m.db"}));
    // Readers open it at once, without a recovery step.
    r = RunRobohop("info " + OnDisk("m.db") + " --json", tmp_);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.Json()["frames"], 4);
  }
  Unfill();
  r = RunRobohop("map " + tmp_.File("images/f1[45].png") + " -o " + OnDisk("m.db") + " --append --json",
                 tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.Json()["frames"], 6);
}

TEST_F(FullDisk, ExportDrawAndPlanDrawLeaveNoPartialFile) {
  CliRun r = RunRobohop("map " + tmp_.File("images") + " -o " + OnDisk("m.db"), tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  Fill(0);
  const std::string map = OnDisk("m.db");
  for (const std::string& cmd :
       {"export " + map + " -o " + OnDisk("x.graphml"), "export " + map + " -o " + OnDisk("x.npz"),
        "draw frame " + map + " 1 -o " + OnDisk("f.png"),
        "draw plan " + map + " --from-frame 0 --to-frame 4 -o " + OnDisk("p.png"),
        "plan " + map + " --from-frame 0 --to-frame 4 --draw " + OnDisk("q.png")}) {
    SCOPED_TRACE(cmd);
    r = RunRobohop(cmd, tmp_);
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_TRUE(SaysDiskFull(r.err)) << r.err;
    EXPECT_EQ(Listing(disk_), (std::set<std::string>{"fill", "m.db"}));
  }
}

}  // namespace
}  // namespace robohop
