// Tests for cascade::io: atomic writes and whole-file reads with one-line errors.
#include "cascade/io/files.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "support/test_support.h"

namespace cascade::io {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> Listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  return names;
}

TEST(WriteFileAtomicallyTest, WritesContentAndLeavesNoTempFile) {
  test::TempDir dir;
  const std::string path = dir / "out.json";
  const std::string content = std::string("line one\nline two\n") + std::string(100000, 'x') + '\0' + "tail";
  std::string error;
  ASSERT_TRUE(WriteFileAtomically(path, content, &error)) << error;
  EXPECT_EQ(test::ReadText(path), content);
  EXPECT_EQ(Listing(dir.path()), std::vector<std::string>{"out.json"});
}

TEST(WriteFileAtomicallyTest, ReplacesExistingFile) {
  test::TempDir dir;
  const std::string path = dir / "out.txt";
  std::string error;
  ASSERT_TRUE(WriteFileAtomically(path, "a much longer first version\n", &error)) << error;
  ASSERT_TRUE(WriteFileAtomically(path, "short\n", &error)) << error;
  EXPECT_EQ(test::ReadText(path), "short\n");
  EXPECT_EQ(Listing(dir.path()), std::vector<std::string>{"out.txt"});
}

// A symbolic link is written through (its target replaced atomically), never replaced by
// a file; a link to something that is not a file is refused.
TEST(WriteFileAtomicallyTest, WritesThroughASymbolicLink) {
  test::TempDir dir;
  fs::create_directories(dir / "data");
  test::WriteText(dir / "data/target.json", "old\n");
  fs::create_symlink(dir / "data/target.json", dir / "link.json");
  std::string error;
  ASSERT_TRUE(WriteFileAtomically(dir / "link.json", "new\n", &error)) << error;
  EXPECT_TRUE(fs::is_symlink(dir / "link.json"));
  EXPECT_EQ(test::ReadText(dir / "data/target.json"), "new\n");
  EXPECT_EQ(Listing(dir / "data"), std::vector<std::string>{"target.json"});
  fs::create_symlink(dir / "data", dir / "folder_link");
  EXPECT_FALSE(WriteFileAtomically(dir / "folder_link", "x", &error));
  EXPECT_EQ(error, dir / "folder_link" + ": is a symbolic link to something other than a file; give a file");
  EXPECT_TRUE(fs::is_symlink(dir / "folder_link"));
}

TEST(WriteFileAtomicallyTest, WritesEmptyFile) {
  test::TempDir dir;
  const std::string path = dir / "empty";
  std::string error;
  ASSERT_TRUE(WriteFileAtomically(path, "", &error)) << error;
  EXPECT_TRUE(fs::is_regular_file(path));
  EXPECT_EQ(fs::file_size(path), 0u);
}

TEST(WriteFileAtomicallyTest, MissingDirectoryFailsNamingThePath) {
  test::TempDir dir;
  const std::string path = dir / "no_such_dir/out.txt";
  std::string error;
  EXPECT_FALSE(WriteFileAtomically(path, "content", &error));
  EXPECT_EQ(error.rfind(path + ": ", 0), 0u) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(dir / "no_such_dir"));
  EXPECT_TRUE(Listing(dir.path()).empty());
}

TEST(ReadFileTest, ReadsWholeFile) {
  test::TempDir dir;
  const std::string path = dir / "in.bin";
  const std::string content = std::string("abc\0def\n", 8) + std::string(70000, 'y');
  test::WriteText(path, content);
  std::string read, error;
  ASSERT_TRUE(ReadFile(path, &read, &error)) << error;
  EXPECT_EQ(read, content);
}

TEST(ReadFileTest, MissingFileFailsNamingIt) {
  test::TempDir dir;
  const std::string path = dir / "missing.txt";
  std::string read = "unchanged", error;
  EXPECT_FALSE(ReadFile(path, &read, &error));
  EXPECT_EQ(error.rfind(path + ": ", 0), 0u) << error;
  EXPECT_EQ(read, "unchanged");
}

TEST(ReadFileTest, ADirectoryIsNamedAsOne) {
  test::TempDir dir;
  std::string read, error;
  EXPECT_FALSE(ReadFile(dir.path().string(), &read, &error));
  EXPECT_EQ(error, dir.path().string() + ": is a directory, not a file");
}

TEST(CheckOutputFileTest, RefusesInputsLinksDirectoriesAndUnforcedReplacement) {
  test::TempDir dir;
  const std::string out = dir / "out.json", input = dir / "in.json";
  std::string error;
  EXPECT_TRUE(CheckOutputFile(out, {input}, false, &error)) << "a new file is always fine";
  test::WriteText(out, "old");
  test::WriteText(input, "input");
  EXPECT_FALSE(CheckOutputFile(out, {}, false, &error));
  EXPECT_EQ(error, out + ": exists: pass --force to replace it");
  EXPECT_TRUE(CheckOutputFile(out, {input}, true, &error));
  EXPECT_FALSE(CheckOutputFile(dir / "./in.json", {input}, true, &error)) << "the same file by another name";
  EXPECT_NE(error.find("is also an input (" + input + ")"), std::string::npos) << error;
  fs::create_symlink(input, dir / "link.json");
  EXPECT_FALSE(CheckOutputFile(dir / "link.json", {}, true, &error));
  EXPECT_NE(error.find("is a symbolic link"), std::string::npos) << error;
  EXPECT_FALSE(CheckOutputFile(dir.path().string(), {}, true, &error));
  EXPECT_NE(error.find("is a directory"), std::string::npos) << error;
}

TEST(FileLockTest, ASecondHolderIsRefusedWithTheFirstOnesPid) {
  test::TempDir dir;
  const std::string path = dir / ".lock";
  FileLock first, second;
  long holder = -1;
  std::string error;
  ASSERT_TRUE(first.Acquire(path, &holder, &error)) << error;
  EXPECT_FALSE(second.Acquire(path, &holder, &error));
  EXPECT_EQ(holder, static_cast<long>(::getpid()));
  first = FileLock();  // Released.
  EXPECT_TRUE(second.Acquire(path, &holder, &error)) << error;
  EXPECT_TRUE(second.held());
}

}  // namespace
}  // namespace cascade::io
