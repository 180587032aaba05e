// The picture plugin as the commands that draw use it: loaded from a file, refused with the file's
// name when it is missing or is not the plugin.
#include "ama/viewer/plugin.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace ama::viewer {
namespace {

namespace fs = std::filesystem;

const fs::path kBuiltPlugin = fs::path(AMA_BINARY_DIR) / "bin" / kPluginFile;

TrajectoryPlot plot() {
  TrajectoryPlot p;
  p.grid = {0.0, 0.0, 10.0, 3, 2};
  p.no_fly_old = {4};
  p.title = "plugin";
  for (int i = 0; i <= 10; ++i) p.path.push_back({1.0 + 2.0 * i, 5.0, PathSegment::old_mission});
  p.marks.push_back({5.0, 5.0, "grab[1]", PathSegment::old_mission});
  return p;
}

std::vector<unsigned char> bytes_of(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::uint32_t big_endian(const std::vector<unsigned char>& b, std::size_t at) {
  return static_cast<std::uint32_t>(b.at(at)) << 24 | static_cast<std::uint32_t>(b.at(at + 1)) << 16 |
         static_cast<std::uint32_t>(b.at(at + 2)) << 8 | static_cast<std::uint32_t>(b.at(at + 3));
}

class PicturePlugin : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ama_plugin_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(PicturePlugin, IsLookedForBesideTheExecutable) {
  EXPECT_EQ(plugin_path(), fs::read_symlink("/proc/self/exe").parent_path() / kPluginFile);
}

TEST_F(PicturePlugin, DrawsAPngOfThePicturesSize) {
  ASSERT_TRUE(fs::exists(kBuiltPlugin)) << kBuiltPlugin;
  const auto out = dir_ / "plot.png";
  const auto p = plot();
  const auto written = write_trajectory_picture(p, out, kBuiltPlugin);
  ASSERT_TRUE(written.ok()) << written.reason();
  const auto png = bytes_of(out);
  const std::array<unsigned char, 8> signature{0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  ASSERT_GT(png.size(), 1000u);
  EXPECT_TRUE(std::equal(signature.begin(), signature.end(), png.begin()));
  // The IHDR chunk follows the signature: length, "IHDR", width, height.
  EXPECT_EQ(std::string(png.begin() + 12, png.begin() + 16), "IHDR");
  const auto frame = picture_frame(p);
  EXPECT_EQ(big_endian(png, 16), static_cast<std::uint32_t>(frame.width));
  EXPECT_EQ(big_endian(png, 20), static_cast<std::uint32_t>(frame.height));
  // Loaded once, it draws again.
  EXPECT_TRUE(write_trajectory_picture(p, dir_ / "again.png", kBuiltPlugin).ok());
  EXPECT_TRUE(fs::exists(dir_ / "again.png"));
}

TEST_F(PicturePlugin, AFailureToWriteIsReported) {
  const auto written = write_trajectory_picture(plot(), dir_ / "no-such-dir" / "plot.png", kBuiltPlugin);
  ASSERT_FALSE(written.ok());
  EXPECT_NE(written.reason().find("no-such-dir"), std::string::npos) << written.reason();
}

TEST_F(PicturePlugin, AMissingPluginIsNamed) {
  const auto missing = dir_ / kPluginFile;
  const auto written = write_trajectory_picture(plot(), dir_ / "plot.png", missing);
  ASSERT_FALSE(written.ok());
  EXPECT_NE(written.reason().find(missing.string()), std::string::npos) << written.reason();
  EXPECT_NE(written.reason().find("missing"), std::string::npos) << written.reason();
  EXPECT_FALSE(fs::exists(dir_ / "plot.png"));
}

TEST_F(PicturePlugin, AFileThatIsNotThePluginIsNamed) {
  const auto fake = dir_ / kPluginFile;
  std::ofstream(fake) << "not a shared object\n";
  const auto written = write_trajectory_picture(plot(), dir_ / "plot.png", fake);
  ASSERT_FALSE(written.ok());
  EXPECT_NE(written.reason().find("cannot load the picture plugin " + fake.string()), std::string::npos)
      << written.reason();
}

TEST_F(PicturePlugin, ASharedObjectWithoutTheEntryPointsIsNamed) {
  const fs::path other = "/lib/x86_64-linux-gnu/libm.so.6";  // libc6's, always there
  ASSERT_TRUE(fs::exists(other));
  const auto written = write_trajectory_picture(plot(), dir_ / "plot.png", other);
  ASSERT_FALSE(written.ok());
  EXPECT_NE(written.reason().find(other.string() + " lacks its entry points"), std::string::npos) << written.reason();
}

}  // namespace
}  // namespace ama::viewer
