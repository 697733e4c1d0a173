// io/file_read.h: the readers every library uses for a file it did not just write. Each refuses what
// is not a regular file before opening it -- a FIFO would block the reader until a writer came, a
// folder reads as nothing -- and reads a regular file whole, by its head, by its tail or in chunks.
#include "refshape/io/file_read.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <string>

namespace refshape::io {
namespace {

namespace fs = std::filesystem;

class FileReadTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("refshape_file_read_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return dir_ / name;
  }
  fs::path dir_;
};

TEST_F(FileReadTest, ARegularFileIsReadWholeByItsHeadItsTailAndInChunks) {
  std::string text;
  for (int i = 0; i < 30000; ++i) text += static_cast<char>('a' + i % 26);
  text += std::string("\0end\n", 5);
  const fs::path f = Write("f.bin", text);
  EXPECT_EQ(ReadFileIfReadable(f), text);
  EXPECT_EQ(ReadFileHead(f, 5), "abcde");
  EXPECT_EQ(ReadFileHead(f, 1 << 20), text);
  EXPECT_EQ(ReadFileTail(f, 5), std::string("\0end\n", 5));
  EXPECT_EQ(ReadFileTail(f, 1 << 20), text);
  std::string chunks;
  int calls = 0;
  EXPECT_EQ(ReadFileChunks(f, [&](const char* d, std::size_t n) { chunks.append(d, n), ++calls; }), 0);
  EXPECT_EQ(chunks, text);
  EXPECT_GE(calls, 1);
  std::ifstream in = OpenFileForReading(f);
  ASSERT_TRUE(in);
  std::string first;
  std::getline(in, first, 'e');
  EXPECT_EQ(first, "abcd");
  const fs::path empty = Write("empty", "");
  EXPECT_EQ(ReadFileIfReadable(empty), std::string());
  EXPECT_EQ(ReadFileHead(empty, 10), "");
  EXPECT_EQ(ReadFileTail(empty, 10), "");
}

TEST_F(FileReadTest, AMissingFileAFolderAndAFifoAreNotRead) {
  const fs::path fifo = dir_ / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // Each call returns at once: none opens the FIFO (an open for reading would wait for a writer).
  for (const fs::path& p : {dir_ / "missing", dir_, fifo}) {
    EXPECT_EQ(ReadFileIfReadable(p), std::nullopt) << p;
    EXPECT_EQ(ReadFileHead(p, 10), "") << p;
    EXPECT_EQ(ReadFileTail(p, 10), "") << p;
    EXPECT_FALSE(OpenFileForReading(p)) << p;
  }
  const auto none = [](const char*, std::size_t) { ADD_FAILURE() << "a chunk of a file that is not read"; };
  EXPECT_EQ(ReadFileChunks(dir_ / "missing", none), ENOENT);
  EXPECT_EQ(ReadFileChunks(dir_, none), EISDIR);
  EXPECT_EQ(ReadFileChunks(fifo, none), EINVAL);
}

}  // namespace
}  // namespace refshape::io
