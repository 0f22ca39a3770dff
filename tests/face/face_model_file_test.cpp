#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "test_assets.h"
#include "viaface/base/error.h"
#include "viaface/face/face_model.h"

namespace viaface::face {
namespace {

namespace fs = std::filesystem;

constexpr int kVertices = 120;
constexpr int kDerived = 6;

/// A small model with every optional part filled in: derived vertices, uvs, two textures,
/// three materials, head and face markers (the head ones on vertices no posture moves).
face::FaceModelSource MakeRichSource() {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  face::FaceModelSource src;
  src.name = "rich";
  src.units_note = "synthetic, mm; ünïcode survives";
  src.posture_names = {"a", "i", "u", "e", "o", "open", "relaxed", "clenched"};
  Eigen::VectorXd rest(3 * kVertices);
  for (int i = 0; i < rest.size(); ++i) rest(i) = 100.0 * uniform(rng) - 50.0;
  Eigen::MatrixXd fields = Eigen::MatrixXd::Zero(3 * kVertices, 7);
  for (int j = 0; j < 7; ++j) {
    for (int i = 30; i < 3 * kVertices; ++i) fields(i, j) = 5.0 / (j + 1) * normal(rng);
  }
  Eigen::MatrixXd coeffs(7, 8);
  for (int i = 0; i < coeffs.size(); ++i) coeffs(i) = normal(rng);
  src.postures = (fields * coeffs).colwise() + rest;
  for (int m = 0; m < 18; ++m) {
    face::MarkerBinding b;
    b.name = "FACE" + std::to_string(m);
    b.vertices = {20 + 4 * m, 21 + 4 * m, 22 + 4 * m};
    b.weights = {0.25, 0.5, 0.25};
    src.markers.push_back(b);
  }
  for (int h = 0; h < 5; ++h) {
    face::MarkerBinding b;
    b.name = "HEAD" + std::to_string(h);
    b.role = corpus::MarkerRole::kHead;
    b.vertices = {h, h, h};
    src.markers.push_back(b);
  }
  std::vector<Eigen::Triplet<double>> w;
  for (int d = 0; d < kDerived; ++d) {
    w.emplace_back(d, 50 + d, 0.3);
    w.emplace_back(d, 60 + d, 0.7);
  }
  src.derived.weights.resize(kDerived, kVertices);
  src.derived.weights.setFromTriplets(w.begin(), w.end());
  src.derived.offsets.resize(3, kDerived);
  for (int i = 0; i < src.derived.offsets.size(); ++i) src.derived.offsets(i) = normal(rng);
  src.derived.rigid.push_back({"eye_l", face::RigidDerivedGroup::Kind::kEye, 0, 2, {}, {1.5, -2.25, 3.125}});
  src.derived.rigid.push_back({"lower_teeth", face::RigidDerivedGroup::Kind::kFollowAnchors, 3, 3, {40, 44, 48, 52}, {}});
  src.blink_shape.resize(3 * kVertices);
  for (int i = 0; i < src.blink_shape.size(); ++i) src.blink_shape(i) = normal(rng);

  render::MeshTopology& t = src.topology;
  t.vertex_count = kVertices + kDerived;
  t.materials.resize(3);
  t.materials[0].name = "skin";
  t.materials[0].texture = 1;
  t.materials[1].name = "lips";
  t.materials[1].base_color = {0.7f, 0.2f, 0.25f};
  t.materials[1].specular = 0.35f;
  t.materials[1].shininess = 33.3f;
  t.materials[1].wrap = 0.1f;
  t.materials[1].double_sided = true;
  t.materials[1].alpha_mode = render::AlphaMode::kBlend;
  t.materials[1].draw_order = 5;
  t.materials[2].name = "hidden";
  t.materials[2].alpha_mode = render::AlphaMode::kMask;
  t.materials[2].alpha_cutoff = 0.25f;
  t.materials[2].draw_order = -3;
  std::uniform_int_distribution<int> vertex(0, t.vertex_count - 1);
  for (int p = 0; p < 3; ++p) {
    render::MeshPart part{"part" + std::to_string(p), 2 - p, {}};
    for (int i = 0; i < 3 * (10 + 7 * p); ++i) part.triangles.push_back(static_cast<std::uint32_t>(vertex(rng)));
    t.parts.push_back(part);
  }
  t.uvs.resize(2, t.vertex_count);
  for (int i = 0; i < t.uvs.size(); ++i) t.uvs(i) = static_cast<float>(uniform(rng));
  for (int tex = 0; tex < 2; ++tex) {
    render::Image im;
    im.width = 5 + tex;
    im.height = 3;
    for (int i = 0; i < im.width * im.height * 3; ++i) im.rgb.push_back(static_cast<std::uint8_t>(rng()));
    if (tex == 1)
      for (int i = 0; i < im.width * im.height; ++i) im.alpha.push_back(static_cast<std::uint8_t>(rng()));
    t.textures.push_back(im);
  }
  t.occlusion.resize(t.vertex_count);
  for (int i = 0; i < t.vertex_count; ++i) t.occlusion(i) = static_cast<float>(uniform(rng));
  return src;
}

/// What MakeRichSource has of format 1 only: no offsets, rigid groups, blink, alpha, occlusion.
face::FaceModelSource MakeFormat1Source() {
  face::FaceModelSource src = MakeRichSource();
  src.derived.offsets.resize(3, 0);
  src.derived.rigid.clear();
  src.blink_shape.resize(0);
  for (auto& m : src.topology.materials) {
    m.alpha_mode = render::AlphaMode::kOpaque;
    m.alpha_cutoff = 0.5f;
    m.draw_order = 0;
  }
  for (auto& im : src.topology.textures) im.alpha.clear();
  src.topology.occlusion.resize(0);
  return src;
}

std::vector<std::uint8_t> ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void WriteBytes(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

/// Bitwise CRC-32 (IEEE, reflected), written independently of the table-driven one in the library.
std::uint32_t ReferenceCrc32(const std::uint8_t* data, std::size_t size) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i) {
    crc ^= data[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

template <class T>
T At(const std::vector<std::uint8_t>& bytes, std::size_t offset) {
  T value;
  std::memcpy(&value, bytes.data() + offset, sizeof(T));
  return value;
}

/// Loading `path` throws InputError whose message names the file and contains `fragment`.
void ExpectLoadFails(const fs::path& path, const std::string& fragment) {
  try {
    face::FaceModel::Load(path);
    ADD_FAILURE() << "loading " << path << " should fail with '" << fragment << "'";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
  }
}

class FaceModelFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = viaface::testing::ScratchDir("face-model-file");
    path_ = dir_ / "rich.vfm";
    face::FaceModelBuildOptions options;
    options.estimator = face::EstimatorKind::kPseudoInverse;  // a non-default kind must survive too
    model_ = std::make_unique<face::FaceModel>(face::FaceModel::Build(MakeRichSource(), options));
    model_->Save(path_);
    bytes_ = ReadBytes(path_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path dir_, path_;
  std::unique_ptr<face::FaceModel> model_;
  std::vector<std::uint8_t> bytes_;
};

TEST_F(FaceModelFileTest, SaveThenLoadIsBitIdenticalInEveryArrayAndField) {
  const face::FaceModel& a = *model_;
  const face::FaceModel b = face::FaceModel::Load(path_);
  EXPECT_EQ(a.name(), b.name());
  EXPECT_EQ(a.units_note(), b.units_note());
  EXPECT_EQ(a.posture_names(), b.posture_names());
  // Exact equality: the arrays are raw bytes and the JSON doubles print in round-trip form.
  EXPECT_EQ(a.mean(), b.mean());
  EXPECT_EQ(a.components(), b.components());
  EXPECT_EQ(a.component_variance(), b.component_variance());
  EXPECT_EQ(a.total_variance(), b.total_variance());
  EXPECT_EQ(a.posture_coefficients(), b.posture_coefficients());
  EXPECT_EQ(a.estimator(), b.estimator());
  EXPECT_EQ(a.face_marker_mean(), b.face_marker_mean());
  EXPECT_EQ(a.marker_basis(), b.marker_basis());
  EXPECT_EQ(a.estimator_kind(), b.estimator_kind());
  EXPECT_EQ(a.ridge_relative(), b.ridge_relative());
  EXPECT_EQ(a.pinv_tolerance(), b.pinv_tolerance());
  ASSERT_EQ(a.markers().size(), b.markers().size());
  for (std::size_t i = 0; i < a.markers().size(); ++i) {
    EXPECT_EQ(a.markers()[i].name, b.markers()[i].name);
    EXPECT_EQ(a.markers()[i].role, b.markers()[i].role);
    EXPECT_EQ(a.markers()[i].vertices, b.markers()[i].vertices);
    EXPECT_EQ(a.markers()[i].weights, b.markers()[i].weights);
  }
  const render::MeshTopology &ta = a.topology(), &tb = b.topology();
  EXPECT_EQ(ta.vertex_count, tb.vertex_count);
  ASSERT_EQ(ta.parts.size(), tb.parts.size());
  for (std::size_t i = 0; i < ta.parts.size(); ++i) {
    EXPECT_EQ(ta.parts[i].name, tb.parts[i].name);
    EXPECT_EQ(ta.parts[i].material, tb.parts[i].material);
    EXPECT_EQ(ta.parts[i].triangles, tb.parts[i].triangles);
  }
  ASSERT_EQ(ta.materials.size(), tb.materials.size());
  for (std::size_t i = 0; i < ta.materials.size(); ++i) {
    EXPECT_EQ(ta.materials[i].name, tb.materials[i].name);
    EXPECT_EQ(ta.materials[i].base_color, tb.materials[i].base_color);
    EXPECT_EQ(ta.materials[i].specular, tb.materials[i].specular);
    EXPECT_EQ(ta.materials[i].shininess, tb.materials[i].shininess);
    EXPECT_EQ(ta.materials[i].wrap, tb.materials[i].wrap);
    EXPECT_EQ(ta.materials[i].texture, tb.materials[i].texture);
    EXPECT_EQ(ta.materials[i].double_sided, tb.materials[i].double_sided);
    EXPECT_EQ(ta.materials[i].alpha_mode, tb.materials[i].alpha_mode);
    EXPECT_EQ(ta.materials[i].alpha_cutoff, tb.materials[i].alpha_cutoff);
    EXPECT_EQ(ta.materials[i].draw_order, tb.materials[i].draw_order);
  }
  EXPECT_EQ(ta.materials[2].alpha_mode, render::AlphaMode::kMask);
  EXPECT_EQ(ta.occlusion, tb.occlusion);
  EXPECT_EQ(tb.occlusion.size(), tb.vertex_count);
  EXPECT_EQ(ta.uvs, tb.uvs);
  ASSERT_EQ(ta.textures.size(), tb.textures.size());
  for (std::size_t i = 0; i < ta.textures.size(); ++i) {
    EXPECT_EQ(ta.textures[i].width, tb.textures[i].width);
    EXPECT_EQ(ta.textures[i].height, tb.textures[i].height);
    EXPECT_EQ(ta.textures[i].rgb, tb.textures[i].rgb);
    EXPECT_EQ(ta.textures[i].alpha, tb.textures[i].alpha);
  }
  EXPECT_TRUE(tb.textures[1].has_alpha());
  EXPECT_EQ(Eigen::MatrixXd(a.derived().weights), Eigen::MatrixXd(b.derived().weights));
  EXPECT_EQ(a.derived().weights.nonZeros(), b.derived().weights.nonZeros());
  EXPECT_EQ(a.derived().offsets, b.derived().offsets);
  EXPECT_EQ(b.derived().offsets.cols(), kDerived);
  ASSERT_EQ(a.derived().rigid.size(), b.derived().rigid.size());
  for (std::size_t i = 0; i < a.derived().rigid.size(); ++i) {
    const face::RigidDerivedGroup &ga = a.derived().rigid[i], &gb = b.derived().rigid[i];
    EXPECT_EQ(ga.name, gb.name);
    EXPECT_EQ(ga.kind, gb.kind);
    EXPECT_EQ(ga.first, gb.first);
    EXPECT_EQ(ga.count, gb.count);
    EXPECT_EQ(ga.anchors, gb.anchors);
    EXPECT_EQ(ga.pivot, gb.pivot);
  }
  EXPECT_EQ(a.blink_shape(), b.blink_shape());
  EXPECT_EQ(b.blink_shape().size(), 3 * kVertices);
  const face::RenderExtras extras{.blink = 0.7, .gaze_yaw_deg = 12.0, .gaze_pitch_deg = -5.0};
  EXPECT_EQ(a.RenderPositions(a.mean(), extras), b.RenderPositions(b.mean(), extras));
  const Eigen::VectorXd jawed = a.ShapeFromCoefficients(a.posture_coefficients().col(5));
  EXPECT_EQ(a.RenderPositions(jawed, extras), b.RenderPositions(jawed, extras));
  // And the loaded model computes the same thing.
  const Eigen::VectorXd p = a.FaceMarkersOfShape(a.ShapeFromCoefficients(a.posture_coefficients().col(2)));
  EXPECT_EQ(a.RenderPositions(a.ShapeFromFaceMarkers(p)), b.RenderPositions(b.ShapeFromFaceMarkers(p)));
  // Saving the loaded model writes the same bytes.
  b.Save(dir_ / "again.vfm");
  EXPECT_EQ(ReadBytes(dir_ / "again.vfm"), bytes_);
}

TEST_F(FaceModelFileTest, FileStartsWithMagicVersionAndEndsWithCrc32) {
  ASSERT_GT(bytes_.size(), 36u);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(bytes_.data()), 16), std::string("VIAFACE\0FACEMODL", 16));
  EXPECT_EQ(At<std::uint32_t>(bytes_, 16), 2u);
  EXPECT_EQ(At<std::uint32_t>(bytes_, 20), 0u);
  const auto header_bytes = At<std::uint64_t>(bytes_, 24);
  const std::string header(reinterpret_cast<const char*>(bytes_.data()) + 32, header_bytes);
  EXPECT_EQ(header.front(), '{');
  EXPECT_EQ(header.back(), '}');
  EXPECT_NE(header.find("\"components\""), std::string::npos);
  EXPECT_EQ(At<std::uint32_t>(bytes_, bytes_.size() - 4), ReferenceCrc32(bytes_.data(), bytes_.size() - 4));
}

TEST_F(FaceModelFileTest, TruncatedFileIsRejectedWithTheFileAndOffset) {
  const auto header_bytes = At<std::uint64_t>(bytes_, 24);
  for (std::size_t keep : {std::size_t{0}, std::size_t{10}, std::size_t{30}, std::size_t{40}, 32 + header_bytes / 2,
                           32 + header_bytes + 100, bytes_.size() / 2, bytes_.size() - 5, bytes_.size() - 1}) {
    SCOPED_TRACE("kept " + std::to_string(keep) + " of " + std::to_string(bytes_.size()) + " bytes");
    const fs::path cut = dir_ / "cut.vfm";
    WriteBytes(cut, std::vector<std::uint8_t>(bytes_.begin(), bytes_.begin() + keep));
    ExpectLoadFails(cut, "truncated");
  }
}

TEST_F(FaceModelFileTest, FlippedByteAnywhereIsRejected) {
  const fs::path bad = dir_ / "bad.vfm";
  // Every preamble byte, every 389th byte after it (JSON header, arrays) and the last eight.
  std::vector<std::size_t> positions;
  for (std::size_t at = 0; at < 32; ++at) positions.push_back(at);
  for (std::size_t at = 32; at < bytes_.size() - 8; at += 389) positions.push_back(at);
  for (std::size_t at = bytes_.size() - 8; at < bytes_.size(); ++at) positions.push_back(at);
  for (std::size_t at : positions) {
    std::vector<std::uint8_t> corrupt = bytes_;
    corrupt[at] ^= 0x10;
    WriteBytes(bad, corrupt);
    SCOPED_TRACE("flipped byte " + std::to_string(at));
    ExpectLoadFails(bad, "");
  }
  // A flip in the arrays is caught by the checksum and says so.
  std::vector<std::uint8_t> corrupt = bytes_;
  corrupt[bytes_.size() - 100] ^= 0x01;
  WriteBytes(bad, corrupt);
  ExpectLoadFails(bad, "checksum mismatch");
}

TEST_F(FaceModelFileTest, WrongMagicIsRejected) {
  std::vector<std::uint8_t> other = bytes_;
  std::memcpy(other.data(), "VIAFACE\0CODEXVPT", 16);
  const fs::path bad = dir_ / "other.vfm";
  WriteBytes(bad, other);
  ExpectLoadFails(bad, "not a viaface face-model file");
}

TEST_F(FaceModelFileTest, FutureVersionIsRejectedWithTheVersionNumbers) {
  std::vector<std::uint8_t> future = bytes_;
  const std::uint32_t version = 3;
  std::memcpy(future.data() + 16, &version, 4);
  const fs::path bad = dir_ / "future.vfm";
  WriteBytes(bad, future);
  ExpectLoadFails(bad, "was written by a newer viaface (format 3); this build reads formats 1 to 2");
}

TEST_F(FaceModelFileTest, MissingFileIsRejected) { ExpectLoadFails(dir_ / "nowhere.vfm", "no such file"); }

/// The file with its JSON header changed by `change` (length and CRC repaired).
std::vector<std::uint8_t> WithHeader(const std::vector<std::uint8_t>& bytes,
                                     const std::function<void(nlohmann::json&)>& change) {
  const auto length = At<std::uint64_t>(bytes, 24);
  nlohmann::json header = nlohmann::json::parse(bytes.begin() + 32, bytes.begin() + 32 + std::ptrdiff_t(length));
  change(header);
  const std::string text = header.dump();
  const std::size_t rest = bytes.size() - 32 - length;
  std::vector<std::uint8_t> out(32 + text.size() + rest);
  std::memcpy(out.data(), bytes.data(), 24);
  const std::uint64_t new_length = text.size();
  std::memcpy(out.data() + 24, &new_length, 8);
  std::memcpy(out.data() + 32, text.data(), text.size());
  std::memcpy(out.data() + 32 + text.size(), bytes.data() + 32 + length, rest);
  const std::uint32_t crc = ReferenceCrc32(out.data(), out.size() - 4);
  std::memcpy(out.data() + out.size() - 4, &crc, 4);
  return out;
}

// What Save would not write back is refused, so a file that loads saves to its own bytes.
TEST_F(FaceModelFileTest, FieldsTheReaderDoesNotKnowAndDisorderedWeightsAreRefused) {
  const fs::path bad = dir_ / "bad.vfm";
  WriteBytes(bad, WithHeader(bytes_, [](nlohmann::json& h) { h["topology"]["lighting"] = "soft"; }));
  ExpectLoadFails(bad, "header field 'topology.lighting': is not a field of a format-2 face-model file");
  WriteBytes(bad, WithHeader(bytes_, [](nlohmann::json& h) { h["markers"][3]["role"] = "nose"; }));
  ExpectLoadFails(bad, "header field 'markers[3].role': is 'nose'");
  WriteBytes(bad, WithHeader(bytes_, [](nlohmann::json& h) { h["total_variance"] = 7; }));
  ExpectLoadFails(bad, "header field 'total_variance': is the integer 7, expected a float64 number");
  // The first two derived weights swapped: the same matrix, but not in the order Save writes.
  std::vector<std::uint8_t> swapped = bytes_;
  const auto length = At<std::uint64_t>(bytes_, 24);
  const nlohmann::json header = nlohmann::json::parse(bytes_.begin() + 32, bytes_.begin() + 32 + std::ptrdiff_t(length));
  for (const nlohmann::json& a : header["arrays"]) {
    if (a["name"] != "derived_rows" && a["name"] != "derived_cols" && a["name"] != "derived_values") continue;
    const std::size_t at = 32 + length + a["offset"].get<std::size_t>();
    const std::size_t size = a["dtype"] == "f64" ? 8 : 4;
    std::swap_ranges(swapped.begin() + std::ptrdiff_t(at), swapped.begin() + std::ptrdiff_t(at + size),
                     swapped.begin() + std::ptrdiff_t(at + size));
  }
  const std::uint32_t crc = ReferenceCrc32(swapped.data(), swapped.size() - 4);
  std::memcpy(swapped.data() + swapped.size() - 4, &crc, 4);
  WriteBytes(bad, swapped);
  ExpectLoadFails(bad, "array 'derived_rows': entry 1 does not follow entry 0 in row-major order");
}

/// A format-1 file, as format-1 viaface wrote it: the format-2 file of a model with none of the
/// new data, less the header fields format 1 did not have, with version 1 (CRC repaired).
std::vector<std::uint8_t> AsFormat1(const std::vector<std::uint8_t>& format2) {
  std::vector<std::uint8_t> bytes = WithHeader(format2, [](nlohmann::json& h) {
    h.erase("has_derived_offsets");
    h.erase("rigid_groups");
    h.erase("has_blink_shape");
    h["topology"].erase("has_occlusion");
    for (auto& texture : h["topology"]["textures"]) texture.erase("has_alpha");
    for (auto& material : h["topology"]["materials"]) {
      material.erase("alpha_mode");
      material.erase("alpha_cutoff");
      material.erase("draw_order");
    }
  });
  const std::uint32_t version = 1;
  std::memcpy(bytes.data() + 16, &version, 4);
  const std::uint32_t crc = ReferenceCrc32(bytes.data(), bytes.size() - 4);
  std::memcpy(bytes.data() + bytes.size() - 4, &crc, 4);
  return bytes;
}

TEST_F(FaceModelFileTest, FormatOneFileStillLoadsWithTheNewFieldsEmpty) {
  const face::FaceModel old = face::FaceModel::Build(MakeFormat1Source());
  old.Save(dir_ / "plain.vfm");
  const fs::path v1 = dir_ / "format1.vfm";
  WriteBytes(v1, AsFormat1(ReadBytes(dir_ / "plain.vfm")));
  ASSERT_EQ(At<std::uint32_t>(ReadBytes(v1), 16), 1u);
  const face::FaceModel loaded = face::FaceModel::Load(v1);
  EXPECT_EQ(loaded.mean(), old.mean());
  EXPECT_EQ(loaded.estimator(), old.estimator());
  EXPECT_EQ(loaded.topology().parts.size(), old.topology().parts.size());
  EXPECT_EQ(loaded.topology().textures[0].rgb, old.topology().textures[0].rgb);
  EXPECT_EQ(Eigen::MatrixXd(loaded.derived().weights), Eigen::MatrixXd(old.derived().weights));
  EXPECT_EQ(loaded.derived().offsets.size(), 0);
  EXPECT_TRUE(loaded.derived().rigid.empty());
  EXPECT_EQ(loaded.blink_shape().size(), 0);
  EXPECT_EQ(loaded.topology().occlusion.size(), 0);
  for (const auto& im : loaded.topology().textures) EXPECT_FALSE(im.has_alpha());
  for (const auto& m : loaded.topology().materials) {
    EXPECT_EQ(m.alpha_mode, render::AlphaMode::kOpaque);
    EXPECT_EQ(m.draw_order, 0);
  }
  EXPECT_EQ(loaded.RenderPositions(loaded.mean()), old.RenderPositions(old.mean()));
  // Saved again it is a format-2 file, byte for byte what the model saves.
  loaded.Save(dir_ / "again.vfm");
  EXPECT_EQ(ReadBytes(dir_ / "again.vfm"), ReadBytes(dir_ / "plain.vfm"));
  // A format-1 file carrying a format-2 field is not canonical format 1.
  std::vector<std::uint8_t> extra = WithHeader(ReadBytes(v1), [](nlohmann::json& h) { h["has_blink_shape"] = false; });
  WriteBytes(v1, extra);
  ExpectLoadFails(v1, "header field 'has_blink_shape': is not a field of a format-1 face-model file");
}

TEST_F(FaceModelFileTest, SaveIsAtomicAndLeavesNoTemporaryFile) {
  // Overwriting replaces the file and leaves only it in the folder.
  model_->Save(path_);
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir_)) names.push_back(entry.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"rich.vfm"});
  EXPECT_EQ(ReadBytes(path_), bytes_);
  // A save that cannot finish (the target is a non-empty folder) throws and leaves the folder
  // as it was, with no temporary beside it.
  const fs::path blocked = dir_ / "blocked";
  fs::create_directories(blocked / "inside");
  EXPECT_THROW(model_->Save(blocked), InputError);
  EXPECT_TRUE(fs::is_directory(blocked / "inside"));
  names.clear();
  for (const auto& entry : fs::directory_iterator(dir_)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"blocked", "rich.vfm"}));
  // A folder that does not exist: nothing is created.
  EXPECT_THROW(model_->Save(dir_ / "no" / "such.vfm"), InputError);
  EXPECT_FALSE(fs::exists(dir_ / "no"));
}

}  // namespace
}  // namespace viaface::face
