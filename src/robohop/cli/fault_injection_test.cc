// Fault injection (issue 13): `robohop map`, `map --append` and
// `map --overwrite` killed with SIGKILL at the N-th storage write (the
// ROBOHOP_FAULT_KILL_AT hook of core/fault_point.h, deterministic), each
// followed by `info`, `plan` and a rerun; readers during an append; two
// writers of one map. The map is never lost, torn or refused while intact.
// `robohop merge` (-o and --into) likewise, its inputs never changed.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "robohop/cli/cli_test_util.h"
#include "robohop/simulation/demo_sequence.h"
#include "robohop/testing/test_maps.h"
#include "robohop/testing/testing.h"

extern char** environ;

namespace robohop {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

// Kill points tried per operation: every point when there are at most this
// many, else this many spread evenly from the first to the last (bounds the
// suite's run time; each point costs about five robohop runs).
constexpr int kMaxKillPoints = 16;

class FaultInjection : public ::testing::Test {
 protected:
  void SetUp() override {
    simulation::DemoSequenceOptions demo;
    demo.frames = 5;
    demo.width = 96;
    demo.height = 72;
    demo.objects = 6;
    const auto images = simulation::RenderDemoSequence(demo);
    for (const char* sub : {"a", "b", "work"}) fs::create_directories(tmp_.path() / sub);
    for (std::size_t i = 0; i < images.size(); ++i)
      cv::imwrite(tmp_.File((i < 3 ? "a/f" : "b/f") + std::to_string(i) + ".png"), images[i]);
    // Reference maps: A (3 frames) and A with B appended (5 frames).
    ASSERT_EQ(Run("", "map " + Dir("a") + " -o " + tmp_.File("old.db") + kWidth).code, 0);
    fs::copy_file(tmp_.File("old.db"), tmp_.File("new.db"));
    ASSERT_EQ(Run("", "map " + Dir("b") + " -o " + tmp_.File("new.db") + " --append").code, 0);
    old_ = Info(tmp_.File("old.db"));
    new_ = Info(tmp_.File("new.db"));
    ASSERT_EQ(old_["frames"], 3);
    ASSERT_EQ(new_["frames"], 5);
  }

  std::string Dir(const char* sub) const { return tmp_.File(sub); }
  std::string Work() const { return tmp_.File("work/m.db"); }

  CliRun Run(const std::string& env, const std::string& args) {
    return RunRobohopWithEnv(env, args, tmp_);
  }

  // `info --json` without the path; fails the test on an error.
  json Info(const std::string& map) {
    const CliRun r = Run("", "info " + map + " --json");
    EXPECT_EQ(r.code, 0) << "info " << map << ": " << r.err;
    if (r.code != 0) return json();
    json j = r.Json();
    j.erase("map");
    // Each `map` run starts a session with a fresh id and creation time
    // (issue 26): maps built apart compare without them.
    for (json& s : j["sessions"]) {
      s.erase("id");
      s.erase("created");
    }
    return j;
  }

  // `plan` over the whole map must answer (a path or "unreachable").
  void ExpectPlanAnswers(const std::string& map, int frames) {
    const CliRun r = Run("", "plan " + map + " --from-frame 0 --to-frame " +
                                 std::to_string(frames - 1) + " --json");
    EXPECT_TRUE(r.code == 0 || r.code == 3) << "plan " << map << ": " << r.err;
  }

  // Number of fault points `args` passes when it runs to the end on a copy
  // of `start` (or no file).
  int CountPoints(const std::string& args, const std::string& start) {
    ResetWork(start);
    const std::string count_file = tmp_.File("count.txt");
    const CliRun r = Run("ROBOHOP_FAULT_COUNT_FILE=" + count_file, args);
    EXPECT_EQ(r.code, 0) << r.err;
    int n = 0;
    std::ifstream(count_file) >> n;
    return n;
  }

  void ResetWork(const std::string& start) {
    fs::remove_all(tmp_.path() / "work");
    fs::create_directories(tmp_.path() / "work");
    if (!start.empty()) fs::copy_file(start, Work());
  }

  static std::vector<int> Schedule(int n) {
    std::vector<int> ks;
    if (n <= kMaxKillPoints) {
      for (int k = 1; k <= n; ++k) ks.push_back(k);
    } else {
      for (int i = 0; i < kMaxKillPoints; ++i)
        ks.push_back(1 + static_cast<int>(static_cast<long long>(i) * (n - 1) / (kMaxKillPoints - 1)));
    }
    return ks;
  }

  // Files left in the work folder besides the map (partials, journals, locks).
  std::vector<std::string> Leftovers() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(tmp_.path() / "work"))
      if (e.path().filename() != "m.db") names.push_back(e.path().filename().string());
    return names;
  }

  // Kills `args` (run on a copy of `start`) at each scheduled point; after
  // each, the map must read as `before` or `after` (or be absent when
  // `start` is empty), answer a plan, and `rerun` (given whether the map
  // reads as `after` already) must bring it to `after`.
  void KillAtEveryPoint(const std::string& args, const std::string& start, const json& before,
                        const json& after, bool new_after_last_point,
                        const std::function<std::string(bool exists, bool done)>& rerun) {
    const int n = CountPoints(args, start);
    ASSERT_GT(n, 3);
    const std::vector<int> ks = Schedule(n);
    std::cout << "[ fault    ] " << args.substr(0, args.find(' ', 4)) << ": " << n
              << " fault points, killing at " << ks.size() << " of them\n";
    int saw_before = 0, saw_after = 0, saw_none = 0;
    for (const int k : ks) {
      SCOPED_TRACE("killed at fault point " + std::to_string(k) + " of " + std::to_string(n));
      ResetWork(start);
      const CliRun killed = Run("ROBOHOP_FAULT_KILL_AT=" + std::to_string(k), args);
      ASSERT_TRUE(killed.killed) << "exit " << killed.code << ": " << killed.err;
      const bool exists = fs::exists(Work());
      bool done = false;
      if (!exists) {
        EXPECT_TRUE(start.empty()) << "the map was lost";
        EXPECT_EQ(saw_after, 0) << "a later kill left no map after an earlier one left the new";
        ++saw_none;
      } else {
        const json now = Info(Work());  // read-only first: rolls a hot journal back
        done = now == after;
        EXPECT_TRUE(now == before || done) << "a map that is neither the old nor the new one";
        // Without an old map, a file at the path must be the whole new map.
        EXPECT_TRUE(done || !start.empty()) << "a new map killed mid-write left a file that is not the map";
        // The commit is one point in the sequence: killed later, never older.
        EXPECT_TRUE(done || saw_after == 0) << "a later kill left the old map after an earlier one left the new";
        (done ? saw_after : saw_before)++;
        ExpectPlanAnswers(Work(), now.value("frames", 1));
      }
      const std::string again = rerun(exists, done);
      if (!again.empty()) {
        const CliRun r = Run("", again);
        ASSERT_EQ(r.code, 0) << again << ": " << r.err;
      }
      EXPECT_EQ(Info(Work()), after);
      ExpectPlanAnswers(Work(), after["frames"].get<int>());
      // A writer killed after its last write leaves its lock file (the flock
      // itself died with it; the next writer takes the file over): with no
      // rerun, that file may remain, nothing else.
      std::vector<std::string> left = Leftovers();
      if (again.empty()) std::erase(left, std::string("m.db.lock"));
      EXPECT_EQ(left, std::vector<std::string>{}) << "left over after the rerun";
    }
    std::cout << "[ fault    ] outcomes: " << saw_none << " no map, " << saw_before << " old map, "
              << saw_after << " new map\n";
    // Every scheduled kill happened (asserted above) and left one of the
    // allowed outcomes; both sides of the commit were hit: an early kill
    // leaves what was there before (no map, or the old one), the kill at the
    // last point, after the commit, the new one.
    EXPECT_EQ(saw_none + saw_before + saw_after, static_cast<int>(ks.size()));
    EXPECT_GT(start.empty() ? saw_none : saw_before, 0) << "no kill point was before the commit";
    EXPECT_EQ(start.empty() ? saw_before : saw_none, 0);
    // A new file is renamed into place before AtomicFile's last fault point;
    // an append's last point (removing its journal) precedes its commit.
    if (new_after_last_point) EXPECT_GT(saw_after, 0) << "no kill point was after the commit";
  }

  static constexpr const char* kWidth = " --width 96";
  testing::TempDir tmp_;
  json old_, new_;
};

TEST_F(FaultInjection, MapKilledAtEveryWriteLeavesNoMapOrTheWholeOne) {
  const std::string args = "map " + Dir("a") + " -o " + Work() + kWidth;
  KillAtEveryPoint(args, "", json(), old_, true, [&](bool exists, bool) {
    return exists ? args + " --overwrite" : args;  // a plain rerun when nothing was left
  });
}

TEST_F(FaultInjection, AppendKilledAtEveryWriteLeavesTheOldOrTheNewMap) {
  const std::string args = "map " + Dir("b") + " -o " + Work() + " --append";
  KillAtEveryPoint(args, tmp_.File("old.db"), old_, new_, false,
                   [&](bool, bool done) { return done ? std::string() : args; });
}

TEST_F(FaultInjection, OverwriteKilledAtEveryWriteLeavesTheOldOrTheNewMap) {
  const std::string args = "map " + Dir("a") + " -o " + Work() + kWidth + " --overwrite";
  KillAtEveryPoint(args, tmp_.File("new.db"), new_, old_, true,
                   [&](bool, bool done) { return done ? std::string() : args; });
}

// A robohop process in the background, stdout and stderr to files.
struct Background {
  pid_t pid = -1;
  std::string err_file;

  Background(const std::vector<std::string>& env, const std::string& args_line,
             const std::string& err) : err_file(err) {
    std::vector<std::string> args = {ROBOHOP_BIN};
    std::istringstream in(args_line);
    for (std::string a; in >> a;) args.push_back(a);  // no quoting needed here
    std::vector<char*> argv, envp;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::vector<std::string> env_all = env;
    for (char** e = environ; *e != nullptr; ++e) env_all.emplace_back(*e);
    for (auto& e : env_all) envp.push_back(e.data());
    envp.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), envp.data()) != 0) pid = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  bool Running() const { return pid > 0 && waitpid(pid, nullptr, WNOHANG) == 0; }
  // Exit code (-1 when killed), waiting at most `timeout`.
  int Wait(std::chrono::seconds timeout = std::chrono::seconds(120)) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    int status = 0;
    while (waitpid(pid, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > end) {
        kill(pid, SIGKILL);
        waitpid(pid, &status, 0);
        return -2;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    pid = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string Err() const {
    std::stringstream ss;
    ss << std::ifstream(err_file).rdbuf();
    return ss.str();
  }
  ~Background() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  }
};

// Polls (bounded) until `path` exists.
bool WaitForFile(const std::string& path, std::chrono::seconds timeout = std::chrono::seconds(60)) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!fs::exists(path))
    if (std::chrono::steady_clock::now() > end) return false;
    else std::this_thread::sleep_for(std::chrono::milliseconds(5));
  return true;
}

TEST_F(FaultInjection, ReadersDuringAnAppendSeeTheOldOrTheNewMapNeverAnError) {
  ResetWork(tmp_.File("old.db"));
  // Every storage write of the append sleeps 40 ms: its write phase lasts
  // seconds, and readers run all through it (including the commit).
  Background writer({"ROBOHOP_FAULT_SLEEP_MS=40"},
                    "map " + Dir("b") + " -o " + Work() + " --append", tmp_.File("writer.txt"));
  ASSERT_GT(writer.pid, 0);
  ASSERT_TRUE(WaitForFile(Work() + "-journal")) << writer.Err();
  int old_seen = 0, new_seen = 0;
  for (int i = 0; i < 60 && (i < 3 || writer.Running()); ++i) {
    const json now = Info(Work());
    if (now == old_) ++old_seen;
    else if (now == new_) ++new_seen;
    else ADD_FAILURE() << "reader " << i << " saw neither the old nor the new map";
  }
  EXPECT_EQ(writer.Wait(), 0) << writer.Err();
  EXPECT_GT(old_seen, 0);
  std::cout << "[ readers  ] " << old_seen << " saw the old map, " << new_seen << " the new one\n";
  EXPECT_EQ(Info(Work()), new_);
}

TEST_F(FaultInjection, ASecondWriterIsRefusedAtOnceAndTheFirstMapIsIntact) {
  ResetWork("");
  // The first writer stops itself (SIGSTOP) at its first storage write,
  // holding the map's write lock, and stays stopped until SIGCONT: the
  // others certainly run while it writes. A writer that waited for the lock
  // would never finish meanwhile (the bound below would be hit), so one that
  // finishes was refused at once.
  Background first({"ROBOHOP_FAULT_STOP_AT=1"}, "map " + Dir("a") + " -o " + Work() + kWidth,
                   tmp_.File("first.txt"));
  ASSERT_GT(first.pid, 0);
  int status = 0;
  ASSERT_EQ(waitpid(first.pid, &status, WUNTRACED), first.pid);
  ASSERT_TRUE(WIFSTOPPED(status)) << "the first writer did not reach a storage write: " << first.Err();
  const std::string pid = "pid " + std::to_string(first.pid);
  for (const std::string& flags : {std::string(), std::string(" --overwrite")}) {
    SCOPED_TRACE("second writer" + flags);
    Background other({}, "map " + Dir("b") + " -o " + Work() + kWidth + flags, tmp_.File("other.txt"));
    ASSERT_GT(other.pid, 0);
    EXPECT_EQ(other.Wait(std::chrono::seconds(120)), 1) << "-2: it waited for the lock; " << other.Err();
    EXPECT_NE(other.Err().find(Work()), std::string::npos) << other.Err();
    EXPECT_NE(other.Err().find(pid), std::string::npos) << other.Err();
  }
  ASSERT_EQ(kill(first.pid, SIGCONT), 0);
  EXPECT_EQ(first.Wait(), 0) << first.Err();
  EXPECT_EQ(Info(Work()), old_);
  EXPECT_EQ(Leftovers(), std::vector<std::string>{});
}

TEST_F(FaultInjection, ASecondAppenderIsRefusedAndTheMapGetsOneAppend) {
  ResetWork(tmp_.File("old.db"));
  Background first({"ROBOHOP_FAULT_SLEEP_MS=20"}, "map " + Dir("b") + " -o " + Work() + " --append",
                   tmp_.File("first.txt"));
  ASSERT_GT(first.pid, 0);
  ASSERT_TRUE(WaitForFile(Work() + ".lock")) << first.Err();
  const CliRun second = Run("", "map " + Dir("b") + " -o " + Work() + " --append");
  EXPECT_EQ(second.code, 1);
  EXPECT_NE(second.err.find("is being written by another robohop process"), std::string::npos)
      << second.err;
  EXPECT_EQ(first.Wait(), 0) << first.Err();
  EXPECT_EQ(Info(Work()), new_);
}

// Issue 26: `robohop merge` killed at every storage write. Its inputs are
// only read (their bytes never change); -o leaves no map or the whole merged
// one, --into the old map or the merged one; readers of an --into map see
// one or the other; a second writer is refused while it writes.
class MergeFaultInjection : public FaultInjection {
 protected:
  void SetUp() override {
    FaultInjection::SetUp();
    ASSERT_EQ(Run("", "map " + Dir("b") + " -o " + B() + kWidth).code, 0);
    ASSERT_EQ(Run("", "merge " + A() + " " + B() + " -o " + tmp_.File("merged.db")).code, 0);
    merged_ = Info(tmp_.File("merged.db"));
    ASSERT_EQ(merged_["frames"], 5);
    bytes_a_ = testing::ReadFileBytes(A());
    bytes_b_ = testing::ReadFileBytes(B());
  }
  std::string A() const { return tmp_.File("old.db"); }
  std::string B() const { return tmp_.File("b.db"); }
  void ExpectInputsUntouched() const {
    EXPECT_TRUE(testing::ReadFileBytes(A()) == bytes_a_) << A() << " changed";
    EXPECT_TRUE(testing::ReadFileBytes(B()) == bytes_b_) << B() << " changed";
    for (const char* side : {"-journal", ".lock"}) {
      EXPECT_FALSE(fs::exists(A() + side)) << A() << side;
      EXPECT_FALSE(fs::exists(B() + side)) << B() << side;
    }
  }
  json merged_;
  std::string bytes_a_, bytes_b_;
};

TEST_F(MergeFaultInjection, MergeKilledAtEveryWriteLeavesItsInputsAndNoPartialOutput) {
  const std::string args = "merge " + A() + " " + B() + " -o " + Work();
  KillAtEveryPoint(args, "", json(), merged_, true, [&](bool exists, bool) {
    ExpectInputsUntouched();
    return exists ? args + " --overwrite" : args;
  });
  ExpectInputsUntouched();
}

TEST_F(MergeFaultInjection, MergeIntoKilledAtEveryWriteLeavesTheOldOrTheMergedMap) {
  const std::string args = "merge --into " + Work() + " " + B();
  KillAtEveryPoint(args, A(), old_, merged_, true, [&](bool, bool done) {
    ExpectInputsUntouched();
    return done ? std::string() : args;
  });
}

TEST_F(MergeFaultInjection, ReadersDuringAMergeIntoSeeTheOldOrTheMergedMap) {
  ResetWork(A());
  // Every storage write sleeps 40 ms: the write phase lasts seconds, and
  // readers run all through it (including the rename).
  Background writer({"ROBOHOP_FAULT_SLEEP_MS=40"}, "merge --into " + Work() + " " + B(), tmp_.File("writer.txt"));
  ASSERT_GT(writer.pid, 0);
  ASSERT_TRUE(WaitForFile(Work() + ".lock")) << writer.Err();
  int old_seen = 0, new_seen = 0;
  for (int i = 0; i < 60 && (i < 3 || writer.Running()); ++i) {
    const json now = Info(Work());
    if (now == old_) ++old_seen;
    else if (now == merged_) ++new_seen;
    else ADD_FAILURE() << "reader " << i << " saw neither the old nor the merged map";
  }
  EXPECT_EQ(writer.Wait(), 0) << writer.Err();
  EXPECT_GT(old_seen, 0);
  std::cout << "[ readers  ] " << old_seen << " saw the old map, " << new_seen << " the merged one\n";
  EXPECT_EQ(Info(Work()), merged_);
  EXPECT_EQ(Leftovers(), std::vector<std::string>{});
  ExpectInputsUntouched();
}

TEST_F(MergeFaultInjection, ASecondWriterIsRefusedWhileAMergeIntoWrites) {
  ResetWork(A());
  // The merge stops itself at its first storage write, holding the lock.
  Background merge({"ROBOHOP_FAULT_STOP_AT=1"}, "merge --into " + Work() + " " + B(), tmp_.File("merge.txt"));
  ASSERT_GT(merge.pid, 0);
  int status = 0;
  ASSERT_EQ(waitpid(merge.pid, &status, WUNTRACED), merge.pid);
  ASSERT_TRUE(WIFSTOPPED(status)) << "the merge did not reach a storage write: " << merge.Err();
  for (const std::string& other : {"map " + Dir("b") + " -o " + Work() + " --append",
                                   "merge --into " + Work() + " " + B()}) {
    SCOPED_TRACE(other);
    const CliRun r = Run("", other);
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find("pid " + std::to_string(merge.pid)), std::string::npos) << r.err;
  }
  ASSERT_EQ(kill(merge.pid, SIGCONT), 0);
  EXPECT_EQ(merge.Wait(), 0) << merge.Err();
  EXPECT_EQ(Info(Work()), merged_);
  EXPECT_EQ(Leftovers(), std::vector<std::string>{});
}

}  // namespace
}  // namespace robohop
