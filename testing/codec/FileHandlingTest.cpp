// What the codec does with the user's paths: non-regular inputs refused by
// name (a FIFO would block the reader forever), and an overwrite that keeps
// the file's mode and a symlink, and cleans up after killed writers.
#include "SequenceFixtures.h"

#include "awc/Decoder.h"
#include "awc/Encoder.h"
#include "awc/Error.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace {

std::string errorOpening(const std::string& path) {
  try {
    awc::Decoder d;
    d.open(path);
  } catch (const awc::Error& e) {
    return e.what();
  }
  return "";
}

void encodeSmall(const std::string& path, double bpv = 4) {
  const auto s = awc_test::wavingCloth(6, 5, 2);
  awc::EncoderOptions o;
  o.bitsPerVertex = bpv;
  awc::Encoder e;
  e.open(path, s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells, o);
  for (size_t f = 0; f < s.frames.size(); ++f) e.addFrame(s.times[f], s.frames[f].data());
  e.finish();
}

} // namespace

TEST(FileHandling, NonRegularInputsAreRefusedByName) {
  awc_test::TempDir dir;
  const std::string fifo = dir.file("pipe.awc");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // Would block in open() if the reader opened it.
  const std::string m = errorOpening(fifo);
  EXPECT_NE(m.find("a FIFO"), std::string::npos) << m;
  EXPECT_NE(m.find(fifo), std::string::npos) << m;
  EXPECT_FALSE(awc::looksLikeAwcFile(fifo));
  const std::string d = errorOpening(dir.path);
  EXPECT_NE(d.find("a directory"), std::string::npos) << d;
}

TEST(FileHandling, OverwriteKeepsTheModeAndWritesThroughASymlink) {
  awc_test::TempDir dir;
  const std::string real = dir.file("real.awc"), link = dir.file("link.awc");
  encodeSmall(real);
  ASSERT_EQ(::chmod(real.c_str(), 0640), 0);
  ASSERT_EQ(::symlink("real.awc", link.c_str()), 0);
  encodeSmall(link, 6);  // a different file through the link
  struct stat st;
  ASSERT_EQ(::lstat(link.c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode)) << "the symlink was replaced by a regular file";
  ASSERT_EQ(::stat(real.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0640u);
  awc::Decoder d;
  d.open(real);
  EXPECT_NEAR(d.storedBitsPerVertex(1), 6.0, 0.2) << "the target does not hold the new file";
  // Nothing left beside it.
  EXPECT_FALSE(std::ifstream(real + ".tmp." + std::to_string(::getpid())).good());
}

TEST(FileHandling, AWriterCannotReplaceADirectory) {
  awc_test::TempDir dir;
  const std::string sub = dir.file("out.awc");
  ASSERT_EQ(::mkdir(sub.c_str(), 0755), 0);
  try {
    encodeSmall(sub);
    FAIL() << "a directory was accepted as the output";
  } catch (const awc::Error& e) {
    EXPECT_NE(std::string(e.what()).find("a directory"), std::string::npos) << e.what();
  }
}

TEST(FileHandling, TemporariesOfKilledWritersAreRemoved) {
  awc_test::TempDir dir;
  const std::string out = dir.file("run.awc");
  // A writer that was killed: its process is gone, its temporary is not.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  const std::string stale = out + ".tmp." + std::to_string(child);
  const std::string alive = out + ".tmp.1";  // pid 1 exists: not touched
  const std::string staleBlock = stale + ".block1";  // a blocked write's stream (format 8)
  const std::string notOurs = stale + ".notes";      // not a name the writer makes
  std::ofstream(stale) << "half an encode";
  std::ofstream(staleBlock) << "half a block";
  std::ofstream(notOurs) << "someone's file";
  std::ofstream(alive) << "another writer";
  encodeSmall(out);
  EXPECT_FALSE(std::ifstream(stale).good()) << "the stale temporary is still there";
  EXPECT_FALSE(std::ifstream(staleBlock).good()) << "the stale block stream is still there";
  EXPECT_TRUE(std::ifstream(notOurs).good()) << "a file the writer does not make was removed";
  EXPECT_TRUE(std::ifstream(alive).good()) << "a live writer's temporary was removed";
  EXPECT_EQ(errorOpening(out), "");
}
