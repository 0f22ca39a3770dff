#include "viaface/face/face_assets.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <optional>

#include "error_of.h"
#include "scoped_env.h"
#include "test_assets.h"
#include "viaface/base/checksum.h"
#include "viaface/base/error.h"

namespace viaface::face {
namespace {

using testing::ErrorOf;
using testing::ScopedEnv;

TEST(FaceAssets, AssetsFolderIsOptionThenEnvironmentThenXdgDataHome) {
  ScopedEnv assets("VIAFACE_ASSETS", "/from/env");
  ScopedEnv xdg("XDG_DATA_HOME", "/xdg/data");
  ScopedEnv home("HOME", "/home/someone");
  EXPECT_EQ(face::FindAssetsDir("/from/option"), "/from/option");
  EXPECT_EQ(face::FindAssetsDir(""), "/from/env");
  {
    ScopedEnv no_assets("VIAFACE_ASSETS", nullptr);
    EXPECT_EQ(face::FindAssetsDir(""), "/xdg/data/viaface/assets");
    ScopedEnv no_xdg("XDG_DATA_HOME", nullptr);
    EXPECT_EQ(face::FindAssetsDir(""), "/home/someone/.local/share/viaface/assets");
  }
}

TEST(FaceAssets, ManifestListsEverySetWithPinnedUpstreams) {
  const face::AssetManifest manifest = face::LoadAssetManifest();
  EXPECT_EQ(manifest.sets(), (std::vector<std::string>{"ict-facekit", "makehuman", "mocha-timit-sample",
                                                       "talkinghead-targets", "makehuman-kit"}));
  EXPECT_EQ(manifest.files.size(), 148u + 33u);
  int zipped = 0, kit = 0;
  for (const auto& file : manifest.files) {
    EXPECT_EQ(file.sha256.size(), 64u);
    EXPECT_EQ(file.source.commit.size(), 40u);
    if (!file.source.zip_member.empty()) {
      ++zipped;
      EXPECT_EQ(file.source.path, "blender/MPFB/talkinghead-targets.zip");
    }
    if (file.set == "makehuman-kit") {
      ++kit;
      // The kit's PNGs are Git LFS pointers in makehuman-assets; the plain copies are in the
      // Unity mirror (or makehuman itself), byte-identical (makehuman-kit/README.md).
      if (file.relative_path.ends_with(".png")) {
        EXPECT_NE(file.source.repo, "makehumancommunity/makehuman-assets") << file.relative_path;
      }
    }
    if (file.relative_path == "makehuman-kit/eyes/brown_eye.png") {
      EXPECT_EQ(file.source.Url(),
                "https://raw.githubusercontent.com/makehumancommunity/makehuman/a8bc2d54ff0ac92e78ff71431b1023eda42bf482/"
                "makehuman/data/eyes/materials/brown_eye.png");
    }
    if (file.relative_path == "ict-facekit/jawOpen.obj") {
      EXPECT_EQ(file.source.Url(),
                "https://raw.githubusercontent.com/ICT-VGL/ICT-FaceKit/da5f95a607f5e6b37755b38d3385d7f2853732e5/FaceXModel/jawOpen.obj");
    }
  }
  EXPECT_EQ(zipped, 67);  // the TalkingHead targets
  EXPECT_EQ(kit, 33);     // every asset file of the kit (not its checks/, README, REPORT, licence text)
}

TEST(FaceAssets, CheckingAnEmptyFolderFindsEverySetIncomplete) {
  const auto dir = testing::ScratchDir("assets-empty");
  const face::AssetsStatus status = face::CheckAssets(dir);
  ASSERT_EQ(status.sets.size(), 5u);
  for (const auto& set : status.sets) {
    EXPECT_FALSE(set.complete()) << set.name;
    EXPECT_EQ(set.present, 0);
    EXPECT_EQ(static_cast<int>(set.problems.size()), set.files);
  }
  EXPECT_NE(ErrorOf([&] { face::CheckAssets(dir, {"nonsense"}); }).find("asset set 'nonsense': unknown"), std::string::npos);
}

TEST(FaceAssetsDataTest, ImportVerifiesEveryChecksumAndRefusesAlteredBytes) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const auto to = testing::ScratchDir("assets-import");
  face::ImportAssets(assets, to);
  const face::AssetsStatus status = face::CheckAssets(to);
  for (const auto& set : status.sets) {
    EXPECT_TRUE(set.complete()) << set.name;
    EXPECT_GT(set.verified, 0);
  }

  // A local copy with one byte changed is refused, naming the file, and leaves nothing behind.
  const auto altered = testing::ScratchDir("assets-altered");
  std::filesystem::copy(assets / "makehuman", altered / "makehuman", std::filesystem::copy_options::recursive);
  std::filesystem::permissions(altered / "makehuman/base.obj", std::filesystem::perms::owner_write, std::filesystem::perm_options::add);
  {
    std::fstream file(altered / "makehuman/base.obj", std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(1000);
    file.put('#');
  }
  const auto to2 = testing::ScratchDir("assets-import2");
  const std::string error = ErrorOf([&] { face::ImportAssets(altered, to2, {"makehuman"}); });
  EXPECT_NE(error.find("makehuman/base.obj: sha256 mismatch"), std::string::npos) << error;
  EXPECT_FALSE(std::filesystem::exists(to2 / "makehuman/base.obj"));
  // A missing file is named too.
  std::filesystem::remove(altered / "makehuman/base.obj");
  EXPECT_NE(ErrorOf([&] { face::ImportAssets(altered, to2, {"makehuman"}); }).find("makehuman/base.obj: missing"), std::string::npos);
  // Checking finds the altered file even when its size is unchanged.
  std::filesystem::permissions(to / "makehuman/base.obj", std::filesystem::perms::owner_write, std::filesystem::perm_options::add);
  {
    std::fstream file(to / "makehuman/base.obj", std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(2000);
    file.put('#');
  }
  const face::AssetsStatus after = face::CheckAssets(to, {"makehuman"});
  EXPECT_FALSE(after.Complete("makehuman"));
  ASSERT_EQ(after.sets[0].problems.size(), 1u);
  EXPECT_EQ(after.sets[0].problems[0], "makehuman/base.obj: sha256 mismatch");
  std::filesystem::remove_all(to);
  std::filesystem::remove_all(to2);
  std::filesystem::remove_all(altered);
}

TEST(FaceAssets, FetchWithoutNetworkFailsFastWithAClearMessage) {
  const auto to = testing::ScratchDir("assets-fetch");
  const auto start = std::chrono::steady_clock::now();
  std::string error;
  try {
    face::FetchAssets(to, {"mocha-timit-sample"});
  } catch (const InputError& e) {
    error = e.what();
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (error.empty()) GTEST_SKIP() << "this machine has network: the pinned files were fetched";
  RecordProperty("fetch_fail_seconds", std::to_string(seconds));
  EXPECT_LT(seconds, 15.0);
  EXPECT_TRUE(error.find("no network") != std::string::npos || error.find("no libcurl") != std::string::npos) << error;
  EXPECT_NE(error.find("viaface assets import DIR"), std::string::npos) << error;
  EXPECT_FALSE(std::filesystem::exists(to / "mocha-timit-sample"));
}

// A zip made with Python's zipfile: one deflated member (dynamic Huffman blocks) in a folder,
// one stored member at the root.
const std::string kZip(
    "\x50\x4b\x03\x04\x14\x00\x00\x00\x08\x00\x00\x00\x21\x00\xb4\x9c\xa3\x21\x86\x07\x00\x00\xb1\x0f"
    "\x00\x00\x24\x00\x00\x00\x74\x61\x6c\x6b\x69\x6e\x67\x68\x65\x61\x64\x2d\x74\x61\x72\x67\x65\x74"
    "\x73\x2f\x76\x69\x73\x65\x6d\x65\x5f\x61\x61\x2e\x74\x61\x72\x67\x65\x74\x2d\x97\x59\x92\x23\x31"
    "\x08\x05\xff\x75\x0a\x1d\xa1\x84\x56\xee\x7f\xb1\xce\xc4\x1d\x13\xee\x18\x97\x6d\x91\xc0\x63\xd1"
    "\xd7\x3f\xff\xb5\xd1\x73\x64\x5f\xab\x8f\x16\xfd\xcd\xd7\xdf\xeb\xd1\x66\xbf\xfb\xf6\x31\xa3\xcf"
    "\xb6\xfa\xb9\xa7\x0f\x5e\xab\xed\xbe\x73\xf7\x88\xaf\xef\x76\xfa\x1e\xab\xc7\xe1\xf3\x76\xfb\x9a"
    "\xb3\xcf\xef\xf5\xdb\x5e\x9f\x3b\xea\xf5\x5a\xf6\xb8\xa3\xcf\x3c\x3d\xdb\xf8\xfa\xc8\x0f\x53\x65"
    "\x76\xf4\xf1\x61\xf7\x69\x78\x44\x8f\xd7\x77\x68\x79\xcc\x9e\xeb\xf6\x7d\x35\xcd\xf9\xef\x9c\x7e"
    "\x86\xb6\xc7\xee\xf7\xed\x7e\x8e\xc6\x79\x72\xbf\x55\xaf\xd3\xc6\xed\x27\x40\x5e\x9a\x1f\x9c\xb4"
    "\xa2\xdf\xd4\xbe\xae\x9d\x81\x5f\x02\x40\x3d\xdf\x87\x83\x02\xc4\xe8\x91\xd9\x33\xca\x73\x00\xf8"
    "\x5d\x1e\x09\x38\x69\x4c\x9c\xdf\x00\xf0\xe9\xc6\x4f\x4e\x69\xb1\x7b\xde\x0d\xf5\xc4\x7c\x9c\xfe"
    "\x92\x5f\x42\x7a\x5a\xdc\xfe\xc0\x1e\x39\x30\x8f\x13\x97\xb0\xc5\xdc\x98\x8f\xec\x67\x63\xe8\x62"
    "\xa8\x4d\xb8\x2f\x08\x9c\xff\xb5\x39\xf0\x3d\xfb\x3c\x18\x6a\x7c\x7f\x11\xba\x45\x50\x08\x3d\x71"
    "\xe4\xc4\xb5\xb5\x3f\x09\xf0\xc2\xf9\x94\x80\x23\xc7\x21\x03\x4b\x02\x3c\x22\x76\xfb\x09\x00\xed"
    "\xec\x67\x6a\x9e\x04\x26\xde\x9c\xab\xf9\x99\x7c\x87\xa7\x43\xf3\x84\xfd\x1e\x5f\x9a\xe7\xe9\x01"
    "\xea\x7d\x9a\x27\x5a\x3b\x49\xbc\xa4\xcd\xc3\x89\xe7\x4b\xcd\x23\x8b\x65\xe8\xa6\xe6\x17\x4f\x80"
    "\xca\xa7\x79\xa0\xe2\x2e\x32\x8e\x79\x82\x30\xd2\xf0\x63\x9f\x14\x0c\xd2\x39\x88\xe6\x6b\x0b\x07"
    "\xc9\xf3\x09\xcc\xef\xaf\x27\xaf\xf8\x0e\xe6\xb1\xf4\x0e\xda\xe0\xc1\x68\x08\xe5\x2a\x3a\xe2\x19"
    "\x6d\x73\x0e\x50\x13\x3f\x66\xdb\x24\x97\x48\xcf\x17\x4a\x4f\xcf\x77\x5f\x3c\xd8\x8d\xa4\x2c\x84"
    "\xb7\xae\xf6\x51\xea\x14\x6a\x08\xb0\xf9\xe1\x87\x43\x5b\x00\x12\x17\x24\xfa\x7c\x12\xe0\xfc\x20"
    "\x08\x67\x49\x80\x28\xf8\xf0\xa4\x00\xf2\x5d\xd3\x26\x00\xe1\x79\x79\xfb\xbd\x02\x60\xe2\xa1\xb4"
    "\x17\x02\x10\xfa\x6b\x56\x8f\x00\xaa\x12\xbc\x1c\x02\x1c\xf5\x8a\x6e\xb7\x00\x68\x68\xa1\x3d\x3c"
    "\x6c\xb8\x68\x4e\xa1\xce\x66\xe6\x89\x16\x39\xff\x1a\x25\x11\xc4\x66\x90\xea\xd1\x10\xfa\xe0\x37"
    "\xe3\x5e\xac\x73\x0a\x19\x95\x79\x36\xe2\x49\x90\xb1\xba\x1a\xd9\x4c\xf4\x37\xa9\x98\xdd\xae\x99"
    "\x27\xf4\x84\x8a\xc2\xbb\x95\xd1\x29\x72\x83\xf9\x18\xab\xa5\x71\xd2\x7b\x3e\x55\xa6\x75\x24\xbf"
    "\x2d\xda\xd0\xfc\xe3\x29\x19\x15\x79\xb4\x67\xa9\xf2\xbb\xa1\x79\xa2\x18\x9c\x78\x8e\xf6\x2d\xcd"
    "\xb4\xcc\x24\xe0\x94\x61\x01\x2e\x09\x1e\x39\xc1\xd5\x14\x00\xdc\x84\xe4\x4d\x01\x48\xe3\xc3\x9f"
    "\xf7\x04\xc0\xd5\x4b\x49\x08\x9e\x8d\x40\x5f\x62\x95\x47\x00\x9e\x1e\x48\x88\xec\x68\x84\x6a\x23"
    "\x1a\x92\x13\x8d\x03\x97\x05\x41\x51\xcf\x86\x1c\x26\x86\x06\x1f\xae\xa6\x1a\xe1\x18\x7e\xbb\x01"
    "\x15\x14\x66\xa0\xcc\xd3\x70\x7c\xa0\xd9\xc0\xc3\xdb\x50\x31\xc9\x9c\x7c\x48\xeb\x41\xf4\x70\x4c"
    "\x62\x6b\xef\xc1\x36\xaf\x85\x36\x69\x3e\xc4\xe5\xd9\x1a\xb6\x04\x03\x75\x5c\xf4\xb6\x3f\x19\xac"
    "\xef\x83\xa2\xb6\x21\x6e\xa2\x6c\x02\xbe\x9f\x14\xc3\x50\x80\x72\xa6\x18\x03\x29\xaf\xf1\xeb\x8e"
    "\xf4\xa0\x52\x2d\xea\x0d\x41\x06\xe5\x1c\x0a\x5b\x05\x35\x3b\xdd\x20\xe9\xef\x2b\x16\xe3\x80\x12"
    "\x76\xa1\xa0\x0f\xea\x30\x0b\x04\xb8\xa4\x7f\xe4\x2a\x10\x5a\xca\xa3\xb4\xf2\x15\x88\xe2\x46\x74"
    "\xf6\x8d\x66\x26\x0e\x19\x41\x16\x60\x10\xc6\x03\xe6\xc0\x21\x30\xc8\xe3\xb6\x83\x21\x0a\x30\x28"
    "\xc3\x45\x79\x07\x70\x60\x0c\x1b\x0e\xda\xa3\xfc\xc0\x00\xd4\xa8\x05\x0e\xc1\x81\xe4\x06\x21\x9b"
    "\x08\xc3\x86\xfc\x2b\x61\xcb\x0a\x12\xce\x23\xbd\x8b\xae\x04\x08\xc1\x4d\xcb\xef\x16\x09\xc9\x7d"
    "\x62\x8c\x42\xa1\x36\x2f\x79\xdb\xbb\x50\xf8\xfe\xc5\x89\xf3\x15\x0a\x8e\x19\xb7\xb3\x0a\x85\xf4"
    "\x6f\x30\x4e\x16\x0a\x85\x61\x29\x5b\x5e\xa0\xe0\xe3\x54\x3c\xb7\x50\x9c\x41\xc4\xed\x45\xa1\x10"
    "\xe1\xb0\xdf\x9e\x62\x99\xb6\x60\xfa\xd3\x28\x16\x7e\x4d\xb5\xe4\x2e\x14\xdb\x16\x91\x0b\x41\x80"
    "\xcf\x4f\x6d\xc9\xe1\x88\xc3\x3d\x33\xc0\x1b\xcc\x50\x2d\x1e\x04\x86\xdd\xc1\x2e\x41\x1d\x81\xc1"
    "\xf3\x7d\x6d\x20\x21\x06\x51\x5c\xc8\x2b\xc8\x01\x18\x28\x6e\x11\xe9\x49\x2a\x9d\x52\x64\x08\x7b"
    "\x93\xfa\x07\x83\x72\x0f\x9b\x37\xdf\x86\x63\x39\x3a\x57\x65\x01\x12\xf3\xc9\x4f\x5f\x91\xd8\x2b"
    "\x11\xd2\x2c\x12\x0a\x2b\xa7\x16\x8b\x64\xab\x0f\x68\x46\x91\x10\xa8\x4b\xe1\x9c\x53\x24\xe8\xe6"
    "\x20\xc7\xfb\x15\x89\x5d\x80\xec\xde\x5d\x24\x10\xec\xff\x24\x38\x30\x91\x2b\x34\x4e\x75\x48\x48"
    "\xda\x54\x8e\xaf\x48\x90\x78\x90\xdd\x8c\x42\xa1\x03\x84\x4d\xf2\x16\x0b\xe9\x2b\x3d\x5c\x51\x08"
    "\x88\x71\x19\x82\xf0\x37\xfd\xd0\x52\x6c\xf6\xf5\x47\xa8\x44\x07\x44\xc1\xe5\x6f\x12\x00\x82\xa1"
    "\x8b\x30\x43\xdd\x34\xa7\xd6\x21\x3b\x41\x3d\x3a\xba\xa9\x27\x40\x27\xda\x01\x84\x4c\x2e\x3a\xd1"
    "\xc4\x41\x40\xa8\xd6\x49\x91\x2f\xc5\xcf\x3b\x07\x88\x0d\xb4\x48\x80\x0b\x87\xe8\x57\x2c\xe8\x4f"
    "\xcb\xce\x04\x58\xae\x41\xa1\x4c\x0b\xc5\x5e\xec\x60\x9c\x85\x62\x44\x89\xd5\xb9\x85\xe2\x60\xc4"
    "\xf0\x8d\x42\xa1\x74\xef\xb2\xb2\x0a\xa5\x5a\x1f\x86\xbf\x42\xb9\x9e\x87\x8b\xbb\x50\x50\x82\x86"
    "\x9d\x0d\xa0\x50\x37\x8b\xfa\xc9\x55\x28\xb6\x99\x69\xbb\x29\x14\x7e\x13\x4e\xa1\x10\x85\x10\x8f"
    "\xea\xd1\x92\xa0\x47\x0b\x9d\x1f\x02\xe2\x97\x1d\xe8\x4b\x8e\xe7\x90\x45\xad\x08\x1d\x0e\xd8\xb5"
    "\x5a\x0d\x84\x77\xe4\x1a\xf7\x82\x9f\xc2\xf1\xb2\x8a\x66\x92\x13\x38\xd2\xcc\xb8\xd6\x2c\x39\x78"
    "\x6e\x87\x5f\x94\x1a\x1c\x86\xd1\xe6\x79\x0b\xc4\xb4\x38\xa7\x46\x91\x38\x6b\xb1\xb9\x4f\xa1\xb8"
    "\xd2\x91\x52\xbb\x08\x2c\x85\x48\x5b\x5b\xc5\x92\xae\x76\x98\x2c\x94\x74\x47\xb2\x5b\x16\x0a\xed"
    "\xc2\x4e\x7f\xdf\x57\xcb\x15\xd2\xf1\x15\xa2\xc4\xf7\x5b\x3b\x9e\x93\xad\x29\xad\xe3\x66\xe2\xa2"
    "\xc7\x3b\x66\xb5\x19\x55\x90\xbc\x73\x8c\xf3\x3f\x57\xac\xcf\xb2\x41\xb4\xd7\x15\xeb\xb3\xdb\x39"
    "\x62\x5d\xb1\x90\x78\x38\x2e\x51\x11\x3b\x16\x61\xb2\x0c\x4c\x0a\x4b\x96\xe9\xa2\xab\xd1\x20\xc0"
    "\xb0\xb9\x12\x95\xc0\x57\x97\x3c\x04\xfb\xfd\x44\x04\x06\xe6\x5f\xbc\xda\x62\xc0\x18\xae\x2c\xd4"
    "\xb0\x5d\x8f\x77\x78\x8c\x30\xd7\x2a\x10\xdb\x19\x09\x5a\xaf\x48\x88\xd9\x36\x36\xb3\x50\x86\xad"
    "\x10\x17\x6e\xa1\xd8\x25\xad\xed\x51\x28\xfc\x0d\x8a\x44\x15\xc1\x42\xa2\x55\x8a\x0b\x0d\x2c\x28"
    "\x0e\x53\x77\x17\x8a\x4d\x85\xbc\x66\x91\x48\x4e\xa1\xbc\x59\x24\x4e\x2f\x42\xf3\x5e\x91\xa8\xd5"
    "\x1a\xff\x45\x42\xb5\x1e\x72\x97\xb7\x48\x78\x76\x5c\x3c\x5d\x7b\xc3\x0d\xda\xfe\xea\xda\x1b\xaa"
    "\x40\x43\x5f\xed\xbd\x14\xcd\xa4\x78\xec\x2a\x70\xe0\x45\xa0\x22\x35\x00\x88\x32\x75\x58\xcd\xdf"
    "\xea\xcb\x69\x61\x67\x70\xfb\x0e\x14\x49\xfb\x9a\xe1\xf6\xed\x42\x9b\x94\x89\x07\x01\xa2\x02\x10"
    "\x5d\xcd\xbf\x66\x95\x3f\x1b\xec\x2e\x12\x8e\xba\xf8\xb7\xbf\x42\xc1\xa9\x63\x2b\x5d\x85\x82\x6c"
    "\x15\xdd\xce\x42\xe1\xf9\x72\x4f\x99\x85\x42\x18\x6d\x9a\xe7\x16\x0a\x89\x98\x84\xda\x93\xdc\xc3"
    "\x7f\xf3\xde\x11\x08\x8b\x35\x4f\x12\xdf\x28\x16\xfb\xba\x31\x2b\x14\x3b\x6c\xba\xc3\x15\xca\xfa"
    "\x89\x2e\x57\xa1\xd0\x2e\x1e\xde\xe7\x2b\x14\xa2\x51\x5d\xd3\x7d\xd8\x91\x78\xec\x40\xee\xc3\xd6"
    "\x9d\x03\xdf\x1e\x08\x08\x95\xb8\xdd\x93\x4f\x5d\x08\xec\xf1\x04\x44\xd1\x79\x27\xe0\x59\xf5\xfb"
    "\xba\x14\xec\x53\xd7\xa1\xc8\xba\x15\x78\x81\x22\x87\x73\xd5\xb5\x80\xd0\xb8\x68\xcc\x57\xf7\x02"
    "\x17\x53\x7c\x0f\x17\xf3\x38\x5f\x8d\x7c\xbb\x20\x24\x5e\x57\xf8\xd8\x25\x1c\x14\xab\xcd\x46\x74"
    "\x0a\xe5\x58\x89\x1c\xfe\x15\x8a\x37\x2f\x87\xff\x2a\x14\x6f\x06\x4e\xc0\xfc\xdd\x4f\x88\x93\xeb"
    "\xe8\x2c\x14\xa7\x25\xa7\xdf\x57\x28\xde\x72\xbc\x1d\x45\xa1\xb8\x87\x8f\xdf\x3e\x0e\x8b\x32\x41"
    "\x2e\x39\x8a\xc5\x19\xcf\xe3\x5d\x28\xf4\x11\x2f\x48\x2e\xc9\xe1\x9e\x4a\x6d\x2c\x97\x64\xef\x01"
    "\x4f\xa1\xb9\x24\x87\x55\xc1\xc1\xce\x5f\x30\x5c\x8d\xbc\x5b\xbe\xaf\xee\x49\x68\xf8\xcc\x5a\xde"
    "\xc0\xc0\xad\x65\xaf\x3c\x6e\xea\x5e\x91\x16\x4d\x63\x9a\xad\xe6\x5e\x32\xbd\xae\x6d\x77\x75\xc7"
    "\x86\x32\x5a\x9f\xdb\xba\xda\x74\x5e\xad\x55\x24\x44\xd8\xc6\xfe\x8a\xc4\x06\x4b\xfb\xb2\x0e\x40"
    "\x71\xf3\xb5\x90\x6f\xa1\x90\xf4\x37\xbd\x50\x14\xca\x73\x64\x12\xcd\x53\x28\x4f\xd5\x11\xe9\xaf"
    "\x50\x28\x8e\xed\x5d\x6e\x17\x0a\x4a\xdd\xe8\xec\x66\xa1\xe4\x2f\x6b\x6f\x15\x0a\x2e\xcf\xf5\xaa"
    "\x12\x40\x21\xf2\x46\xda\x15\x0e\x16\xcb\x4b\xa1\xdd\x62\xc9\xfd\x9b\x9a\xae\xcf\x76\x72\x1b\xac"
    "\xeb\xb3\x5a\x49\xa4\xee\xfa\x08\x88\xd7\x30\xa7\xbc\x17\xa4\xe6\xfd\xd4\x94\xd9\x9f\xb3\xfd\x01"
    "\x50\x4b\x03\x04\x14\x00\x00\x00\x00\x00\x00\x00\x21\x00\xea\x59\x06\x6c\x0d\x00\x00\x00\x0d\x00"
    "\x00\x00\x07\x00\x00\x00\x4c\x49\x43\x45\x4e\x53\x45\x73\x74\x6f\x72\x65\x64\x20\x62\x79\x74\x65"
    "\x73\x0a\x50\x4b\x01\x02\x14\x03\x14\x00\x00\x00\x08\x00\x00\x00\x21\x00\xb4\x9c\xa3\x21\x86\x07"
    "\x00\x00\xb1\x0f\x00\x00\x24\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x80\x01\x00\x00\x00\x00"
    "\x74\x61\x6c\x6b\x69\x6e\x67\x68\x65\x61\x64\x2d\x74\x61\x72\x67\x65\x74\x73\x2f\x76\x69\x73\x65"
    "\x6d\x65\x5f\x61\x61\x2e\x74\x61\x72\x67\x65\x74\x50\x4b\x01\x02\x14\x03\x14\x00\x00\x00\x00\x00"
    "\x00\x00\x21\x00\xea\x59\x06\x6c\x0d\x00\x00\x00\x0d\x00\x00\x00\x07\x00\x00\x00\x00\x00\x00\x00"
    "\x00\x00\x00\x00\x80\x01\xc8\x07\x00\x00\x4c\x49\x43\x45\x4e\x53\x45\x50\x4b\x05\x06\x00\x00\x00"
    "\x00\x02\x00\x02\x00\x87\x00\x00\x00\xfa\x07\x00\x00\x00\x00",
    2199);

TEST(FaceAssets, ZipMembersAreInflatedToTheirKnownContents) {
  ASSERT_EQ(kZip.size(), 2199u);
  std::string expected;
  for (int i = 0; i < 300; ++i)
    expected += std::to_string(i) + " " + std::to_string((i * 7919) % 1000) + " " + std::to_string((i * 104729) % 997) +
                " " + std::to_string(i % 10) + "\n";
  EXPECT_EQ(face::ExtractZipMember(kZip, "viseme_aa.target", "t.zip"), expected);
  EXPECT_EQ(face::ExtractZipMember(kZip, "LICENSE", "t.zip"), "stored bytes\n");
  EXPECT_NE(ErrorOf([&] { face::ExtractZipMember(kZip, "absent.target", "t.zip"); }).find("t.zip: byte"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { face::ExtractZipMember(kZip, "absent.target", "t.zip"); }).find("not in the archive"), std::string::npos);
  std::string corrupt = kZip;
  corrupt[200] ^= 0x55;  // inside the deflated data (local header + name end at byte 66)
  EXPECT_NE(ErrorOf([&] { face::ExtractZipMember(corrupt, "viseme_aa.target", "t.zip"); }), "no error");
}

// A zip archive of one member, built by hand (PKWARE APPNOTE 4.3.7, 4.3.12, 4.3.16) so that its
// directory can state any size: `data` as stored (method 0) or raw DEFLATE (method 8) bytes.
struct ZipMember {
  std::string name;
  int method = 8;
  std::string data;
  std::uint32_t stated_size = 0;
  std::uint32_t crc = 0;
};

void PutLe(std::string& out, std::uint32_t value, int bytes) {
  // Bytes past the fourth are 0 (a 32-bit value in a wider field; shifting by 32 is undefined).
  for (int b = 0; b < bytes; ++b) out += static_cast<char>(b < 4 ? (value >> (8 * b)) & 0xFF : 0);
}

std::string ZipOf(const ZipMember& m) {
  std::string zip;
  PutLe(zip, 0x04034b50, 4);  // local file header
  PutLe(zip, 20, 2);
  PutLe(zip, 0, 2);
  PutLe(zip, m.method, 2);
  PutLe(zip, 0, 4);  // time, date
  PutLe(zip, m.crc, 4);
  PutLe(zip, static_cast<std::uint32_t>(m.data.size()), 4);
  PutLe(zip, m.stated_size, 4);
  PutLe(zip, static_cast<std::uint32_t>(m.name.size()), 2);
  PutLe(zip, 0, 2);
  zip += m.name + m.data;
  const auto directory = static_cast<std::uint32_t>(zip.size());
  PutLe(zip, 0x02014b50, 4);  // central directory entry
  PutLe(zip, 20, 2);
  PutLe(zip, 20, 2);
  PutLe(zip, 0, 2);
  PutLe(zip, m.method, 2);
  PutLe(zip, 0, 4);
  PutLe(zip, m.crc, 4);
  PutLe(zip, static_cast<std::uint32_t>(m.data.size()), 4);
  PutLe(zip, m.stated_size, 4);
  PutLe(zip, static_cast<std::uint32_t>(m.name.size()), 2);
  PutLe(zip, 0, 2 + 2 + 2 + 2);  // extra, comment, disk, internal attributes
  PutLe(zip, 0, 4);              // external attributes
  PutLe(zip, 0, 4);              // the local header's offset
  zip += m.name;
  const auto directory_size = static_cast<std::uint32_t>(zip.size()) - directory;
  PutLe(zip, 0x06054b50, 4);  // end of central directory
  PutLe(zip, 0, 4);
  PutLe(zip, 1, 2);
  PutLe(zip, 1, 2);
  PutLe(zip, directory_size, 4);
  PutLe(zip, directory, 4);
  PutLe(zip, 0, 2);
  return zip;
}

// Raw DEFLATE (no zlib header), as zip members hold it.
std::string Deflate(const std::string& bytes) {
  z_stream stream{};
  EXPECT_EQ(deflateInit2(&stream, 9, Z_DEFLATED, -MAX_WBITS, 8, Z_DEFAULT_STRATEGY), Z_OK);
  std::string out(deflateBound(&stream, bytes.size()), '\0');
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  stream.avail_in = static_cast<uInt>(bytes.size());
  stream.next_out = reinterpret_cast<Bytef*>(out.data());
  stream.avail_out = static_cast<uInt>(out.size());
  EXPECT_EQ(deflate(&stream, Z_FINISH), Z_STREAM_END);
  out.resize(stream.total_out);
  deflateEnd(&stream);
  return out;
}

// Runs `f` in a forked child whose address space may grow by at most `headroom_mib` MiB beyond
// what it has now; the child first proves the limit holds (1 GiB cannot be allocated), then
// returns f's exit code. 100: the limit did not hold; 101: f threw std::bad_alloc.
// An address-space limit (RLIMIT_AS) cannot hold under AddressSanitizer, whose shadow memory
// alone reserves terabytes: those tests skip there (tools/harden.sh's build).
#if defined(__SANITIZE_ADDRESS__)
#define VIAFACE_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VIAFACE_UNDER_ASAN 1
#endif
#endif
#ifdef VIAFACE_UNDER_ASAN
#define VIAFACE_SKIP_UNDER_ASAN() GTEST_SKIP() << "an address-space limit cannot be set under AddressSanitizer"
#else
#define VIAFACE_SKIP_UNDER_ASAN() static_cast<void>(0)
#endif

int InChildWithAddressSpaceLimit(std::size_t headroom_mib, const std::function<int()>& f) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::ifstream statm("/proc/self/statm");
    std::size_t pages = 0;
    statm >> pages;
    const rlim_t limit = pages * static_cast<rlim_t>(::sysconf(_SC_PAGE_SIZE)) + (rlim_t{headroom_mib} << 20);
    const rlimit rl{limit, limit};
    if (::setrlimit(RLIMIT_AS, &rl) != 0) ::_exit(100);
    volatile std::size_t gib = std::size_t{1} << 30;  // volatile: the allocation is not optimised away
    void* volatile block = std::malloc(gib);
    if (block != nullptr) ::_exit(100);
    try {
      ::_exit(f());
    } catch (const std::bad_alloc&) {
      ::_exit(101);
    }
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A zip bomb's directory: a member that claims 4 GB (0xFFFFFFF0 bytes; 0xFFFFFFFF would be the
// zip64 marker) is refused by name and size, in a process that could not allocate 4 GB anyway —
// under a 256 MiB address-space headroom, where a reservation of the stated size would throw.
TEST(FaceAssets, ZipMemberClaimingFourGigabytesIsRefusedWithoutAllocatingIt) {
  VIAFACE_SKIP_UNDER_ASAN();
  const std::string zip = ZipOf({"bomb.target", 8, Deflate(std::string(4096, '\0')), 0xFFFFFFF0u, 0});
  const int code = InChildWithAddressSpaceLimit(256, [&] {
    const std::string error = ErrorOf([&] { face::ExtractZipMember(zip, "bomb.target", "bomb.zip"); });
    const bool named = error.find("bomb.zip: byte ") == 0 && error.find("member 'bomb.target'") != std::string::npos;
    return named && error.find("4294967280 bytes") != std::string::npos ? 0 : 1;
  });
  EXPECT_EQ(code, 0) << "0: refused, naming the member and its size; 1: another message (below); "
                        "100: the address-space limit did not hold; 101: it allocated";
  // The same in this process, to see the message.
  const std::string error = ErrorOf([&] { face::ExtractZipMember(zip, "bomb.target", "bomb.zip"); });
  EXPECT_NE(error.find("member 'bomb.target': the directory says it unpacks to 4294967280 bytes, more than the "
                       "268435456 an asset may have"),
            std::string::npos)
      << error;
}

TEST(FaceAssets, ZipMemberClaimingMoreThanItsCompressedSizeCanGiveIsRefusedBeforeInflating) {
  VIAFACE_SKIP_UNDER_ASAN();
  // 200 MiB (within kMaxMemberBytes) from a few bytes: more than DEFLATE's 1032:1 allows.
  const std::string data = Deflate("tiny");
  const std::string zip = ZipOf({"ratio.target", 8, data, 200u << 20, 0});
  const int code = InChildWithAddressSpaceLimit(64, [&] {
    const std::string error = ErrorOf([&] { face::ExtractZipMember(zip, "ratio.target", "r.zip"); });
    return error.find("member 'ratio.target'") != std::string::npos &&
                   error.find("unpack to 209715200, more than DEFLATE can give") != std::string::npos
               ? 0
               : 1;
  });
  EXPECT_EQ(code, 0) << ErrorOf([&] { face::ExtractZipMember(zip, "ratio.target", "r.zip"); });
}

TEST(FaceAssets, ZipMemberThatInflatesToMoreThanItClaimsIsCutOffAtTheStatedSize) {
  VIAFACE_SKIP_UNDER_ASAN();
  // 64 MiB of zeros (about 64 KB deflated) stated as 1000 bytes: inflating stops at 1000 bytes and
  // the member is refused; with 32 MiB of address space to spare, inflating it whole could not fit.
  const std::string big(std::size_t{64} << 20, '\0');
  const std::string zip = ZipOf({"liar.target", 8, Deflate(big), 1000, base::Crc32(big)});
  const auto extract = [&] { face::ExtractZipMember(zip, "liar.target", "liar.zip"); };
  const int code = InChildWithAddressSpaceLimit(32, [&] {
    return ErrorOf(extract).find("unpacks to more than the directory's 1000 bytes") != std::string::npos ? 0 : 1;
  });
  EXPECT_EQ(code, 0) << ErrorOf(extract);
  EXPECT_NE(ErrorOf(extract).find("liar.zip: byte 41: member 'liar.target': unpacks to more than the directory's 1000 bytes"),
            std::string::npos)
      << ErrorOf(extract);
  // One that gives less than it claims is refused too; the truth is extracted.
  const std::string text = "the stated size is the truth\n";
  EXPECT_NE(ErrorOf([&] { face::ExtractZipMember(ZipOf({"short.target", 8, Deflate(text), 100, base::Crc32(text)}), "short.target", "s.zip"); })
                .find("unpacked size differs from the directory's"),
            std::string::npos);
  const std::uint32_t size = static_cast<std::uint32_t>(text.size());
  EXPECT_EQ(face::ExtractZipMember(ZipOf({"true.target", 8, Deflate(text), size, base::Crc32(text)}), "true.target", "t.zip"), text);
  EXPECT_EQ(face::ExtractZipMember(ZipOf({"stored.target", 0, text, size, base::Crc32(text)}), "stored.target", "t.zip"), text);
}

}  // namespace
}  // namespace viaface::face
