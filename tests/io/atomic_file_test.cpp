// Atomic writes: the file is replaced whole or not at all, and nothing else is left behind.
#include "kincal/io/atomic_file.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "kincal/input_error.hpp"

namespace kincal {
namespace {

namespace fs = std::filesystem;

/// A fresh folder, removed with everything in it at the end of the test.
class ScratchDir {
 public:
  ScratchDir() {
    std::string pattern = (fs::temp_directory_path() / "kincal_atomic_XXXXXX").string();
    path_ = ::mkdtemp(pattern.data()) != nullptr ? pattern : "";
    EXPECT_FALSE(path_.empty());
  }
  ~ScratchDir() { fs::remove_all(path_); }
  std::string file(const std::string& name) const { return path_ + "/" + name; }
  std::set<std::string> entries() const {
    std::set<std::string> names;
    for (const auto& entry : fs::directory_iterator(path_)) {
      names.insert(entry.path().filename().string());
    }
    return names;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

std::string contentOf(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(AtomicFile, WritesTheWholeContentAndLeavesNoTemporaryFile) {
  ScratchDir dir;
  const std::string path = dir.file("report.json");
  std::string content = "{\"a\": 1}\n";
  content += std::string(1, '\0') + "binary";
  writeFileAtomically(path, content);
  EXPECT_EQ(contentOf(path), content);
  EXPECT_EQ(readFile(path), content);
  EXPECT_EQ(dir.entries(), std::set<std::string>{"report.json"});
}

TEST(AtomicFile, ReplacesAnExistingFile) {
  ScratchDir dir;
  const std::string path = dir.file("out.csv");
  writeFileAtomically(path, std::string(100000, 'a'));
  writeFileAtomically(path, "short\n");
  EXPECT_EQ(readFile(path), "short\n");
  writeFileAtomically(path, "");
  EXPECT_EQ(readFile(path), "");
  EXPECT_EQ(dir.entries(), std::set<std::string>{"out.csv"});
}

TEST(AtomicFile, NewFilesGetTheUsualPermissions) {
  ScratchDir dir;
  const mode_t previous = ::umask(022);
  writeFileAtomically(dir.file("a.txt"), "x");
  ::umask(previous);
  struct stat info {};
  ASSERT_EQ(::stat(dir.file("a.txt").c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 0777, 0644u);
}

TEST(AtomicFile, AMissingFolderIsAnErrorAndCreatesNothing) {
  ScratchDir dir;
  const std::string path = dir.file("no/such/folder/out.yaml");
  try {
    writeFileAtomically(path, "data");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(std::string(e.what()), path + ": cannot write: No such file or directory");
  }
  EXPECT_TRUE(dir.entries().empty());
}

TEST(AtomicFile, ATargetThatIsAFolderIsAnErrorAndLeavesNoTemporaryFile) {
  ScratchDir dir;
  fs::create_directory(dir.file("taken"));
  EXPECT_THROW(writeFileAtomically(dir.file("taken"), "data"), InputError);
  EXPECT_EQ(dir.entries(), std::set<std::string>{"taken"});
  EXPECT_TRUE(fs::is_empty(dir.file("taken")));
}

TEST(AtomicFile, AFailedWriteKeepsTheOldFileWholeAndLeavesNoTemporaryFile) {
  ScratchDir dir;
  const std::string path = dir.file("calibrated.yaml");
  writeFileAtomically(path, "old content\n");
  // Limit the size of any file this process writes, so that the write fails part-way (EFBIG).
  struct rlimit previous {};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &previous), 0);
  struct rlimit small = previous;
  small.rlim_cur = 4096;
  void (*previous_handler)(int) = std::signal(SIGXFSZ, SIG_IGN);
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  bool threw = false;
  try {
    writeFileAtomically(path, std::string(1 << 20, 'n'));
  } catch (const InputError& e) {
    threw = true;
    EXPECT_NE(std::string(e.what()).find(path + ": cannot write: "), std::string::npos);
  }
  ::setrlimit(RLIMIT_FSIZE, &previous);
  std::signal(SIGXFSZ, previous_handler);
  EXPECT_TRUE(threw);
  EXPECT_EQ(readFile(path), "old content\n");
  EXPECT_EQ(dir.entries(), std::set<std::string>{"calibrated.yaml"});
}

TEST(AtomicFile, ConcurrentWritersEachLeaveAWholeFile) {
  ScratchDir dir;
  const std::string path = dir.file("shared.txt");
  const std::string a(50000, 'a');
  const std::string b(70000, 'b');
  std::vector<std::thread> writers;
  for (int t = 0; t < 4; ++t) {
    writers.emplace_back([&, t] {
      for (int i = 0; i < 25; ++i) writeFileAtomically(path, t % 2 == 0 ? a : b);
    });
  }
  // Meanwhile a reader only ever sees one whole version.
  for (int i = 0; i < 200; ++i) {
    if (!fs::exists(path)) continue;
    const std::string seen = readFile(path);
    EXPECT_TRUE(seen == a || seen == b) << "saw " << seen.size() << " bytes";
  }
  for (std::thread& w : writers) w.join();
  const std::string last = readFile(path);
  EXPECT_TRUE(last == a || last == b);
  EXPECT_EQ(dir.entries(), std::set<std::string>{"shared.txt"});
}

TEST(AtomicFile, ReadingAMissingFileNamesItAndTheReason) {
  ScratchDir dir;
  const std::string path = dir.file("absent.csv");
  try {
    readFile(path);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": cannot open: No such file or directory");
  }
  EXPECT_THROW(readFile(dir.path()), InputError);  // a folder is not a file
}

}  // namespace
}  // namespace kincal
