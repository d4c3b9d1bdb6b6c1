// Golden files: small .awc files written by earlier versions of the codec,
// committed with the checksum of their decoded output (MANIFEST).  A change
// that alters what an accepted old file decodes to fails here; a deliberate
// format change bumps the version and adds new files beside the old ones
// (docs/FORMAT.md, "Versioning").
#include "GoldenChecksum.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace {

struct GoldenLine {
  std::string file, budget, checksum;
};

std::vector<GoldenLine> manifest() {
  std::ifstream in(std::string(AWC_GOLDEN_DIR) + "/MANIFEST");
  std::vector<GoldenLine> lines;
  std::string text;
  while (std::getline(in, text)) {
    if (text.empty() || text[0] == '#') continue;
    std::istringstream s(text);
    GoldenLine l;
    s >> l.file >> l.budget >> l.checksum;
    lines.push_back(l);
  }
  return lines;
}

TEST(GoldenFiles, DecodeToTheirRecordedOutput) {
  const auto lines = manifest();
  ASSERT_GE(lines.size(), 8u) << "testing/golden/MANIFEST is missing or short";
  for (const GoldenLine& l : lines) {
    SCOPED_TRACE(l.file + " at " + l.budget);
    const std::string path = std::string(AWC_GOLDEN_DIR) + "/" + l.file;
    std::string got;
    ASSERT_NO_THROW(got = awc_golden::hex(awc_golden::decodedChecksum(path, awc_golden::parseBudget(l.budget))));
    EXPECT_EQ(got, l.checksum);
  }
}

// Every version directory the manifest names still has all four kinds of
// file, so a version cannot quietly lose coverage.
TEST(GoldenFiles, EachVersionCoversEveryKind) {
  std::map<std::string, std::set<std::string>> kinds;
  for (const GoldenLine& l : manifest()) {
    const size_t slash = l.file.find('/');
    kinds[l.file.substr(0, slash)].insert(l.file.substr(slash + 1));
  }
  ASSERT_FALSE(kinds.empty());
  for (const auto& [version, files] : kinds) {
    for (const char* f : {"ip_fixed.awc", "error_target.awc", "arrays.awc", "multi_component.awc"})
      EXPECT_TRUE(files.count(f)) << version << " has no " << f;
    // From format 5 on, a file whose mesh changes (segments).
    if (std::stod(version.substr(1)) >= 5)
      for (const char* f : {"segments.awc", "tear.awc"}) EXPECT_TRUE(files.count(f)) << version << " has no " << f;
    // From format 6 on, P-frames predicted to second order.
    if (std::stod(version.substr(1)) >= 6) EXPECT_TRUE(files.count("second_order.awc")) << version << " has no second_order.awc";
    // From format 7 on, hierarchical groups of B-frames.
    if (std::stod(version.substr(1)) >= 7) EXPECT_TRUE(files.count("b_frames.awc")) << version << " has no b_frames.awc";
    // From format 8 on, spatial blocks.
    if (std::stod(version.substr(1)) >= 8) EXPECT_TRUE(files.count("blocks.awc")) << version << " has no blocks.awc";
  }
}

} // namespace
