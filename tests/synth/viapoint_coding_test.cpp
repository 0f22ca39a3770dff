#include "viaface/synth/viapoint_coding.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "viaface/base/error.h"
#include "viaface/codex/via_point_extraction.h"
#include "viaface/face/builtin_head.h"
#include "viaface/face/posture_sequence.h"

namespace viaface::synth {
namespace {

const face::FaceModel& Model() {
  static const face::FaceModel model = face::FaceModel::Build(face::MakeBuiltinHeadSource());
  return model;
}

// The same postures with only 5 components kept: same names, a different coefficient space.
const face::FaceModel& FiveComponentModel() {
  static const face::FaceModel model = [] {
    face::FaceModelBuildOptions options;
    options.components = 5;
    return face::FaceModel::Build(face::MakeBuiltinHeadSource(), options);
  }();
  return model;
}

corpus::MarkerTrack Speechlike(double head_sway_deg = 0.0) {
  face::PostureSequenceOptions options;
  options.head_sway_deg = head_sway_deg;
  options.head_sway_mm = head_sway_deg > 0 ? 3.0 : 0.0;
  return face::PoseThroughPostures(Model(), {{"relaxed", 0.3}, {"a", 0.25}, {"u", 0.2}, {"open", 0.3}, {"i", 0.25}},
                             options);
}

double MaxAbs(const Eigen::MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

TEST(ViaPointCoding, ModelFaceMarkersAreMeanPlusMarkerBasisTimesCoefficients) {
  // The relation the coefficient basis decodes with: face markers of μ + U α are μp + B α.
  std::mt19937 random(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  const face::FaceModel& model = Model();
  for (int trial = 0; trial < 3; ++trial) {
    Eigen::VectorXd alpha(model.component_count());
    for (auto& a : alpha) a = 20.0 * normal(random);
    const Eigen::VectorXd direct = model.FaceMarkersOfShape(model.ShapeFromCoefficients(alpha));
    const Eigen::VectorXd mapped = model.face_marker_mean() + model.marker_basis() * alpha;
    EXPECT_LT((direct - mapped).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(ViaPointCoding, CoefficientBasisReproducesTheModelsOwnMarkerImage) {
  // A track made by the model itself (head sway included, so registration is exercised) lies in
  // its span: the coefficients, mapped back, give the measured markers to rounding.
  const corpus::MarkerTrack track = Speechlike(2.0);
  ViaPointChannelOptions options;
  options.basis = codex::ChannelBasis::kFaceCoefficients;
  options.model = &Model();
  const ViaPointChannels c = ChannelsFromTrack(track, "posed", options);
  EXPECT_EQ(c.channel_count(), Model().component_count());
  EXPECT_EQ(c.frame_count(), track.frame_count());
  EXPECT_EQ(c.header.model_fingerprint, FaceModelFingerprint(Model()));
  EXPECT_EQ(c.header.channel_names.front(), "c1");
  ASSERT_EQ(c.reference_markers.cols(), 54);
  EXPECT_LT(MaxAbs(c.MarkersOfChannels(c.channels) - c.reference_markers), 1e-3);  // mm
  // The face markers move with the postures (≥ 5 mm somewhere): the check above is not vacuous.
  EXPECT_GT((c.reference_markers.colwise().maxCoeff() - c.reference_markers.colwise().minCoeff()).maxCoeff(), 5.0);
}

TEST(ViaPointCoding, CoefficientsOfAFrameWithAGapComeFromTheMarkersPresent) {
  corpus::MarkerTrack track = Speechlike();
  ViaPointChannelOptions options;
  options.basis = codex::ChannelBasis::kFaceCoefficients;
  options.model = &Model();
  const ViaPointChannels whole = ChannelsFromTrack(track, "posed", options);
  const int lip = track.IndexOf("LIP_LOWER");
  for (int f = 20; f < 30; ++f) track.SetPosition(f, lip, Eigen::Vector3d::Constant(std::nan("")));
  const ViaPointChannels gapped = ChannelsFromTrack(track, "posed", options);
  EXPECT_TRUE(gapped.channels.allFinite());
  EXPECT_LT(MaxAbs(gapped.channels - whole.channels), 1e-3);
  EXPECT_FALSE(gapped.reference_markers.allFinite());  // the reference keeps its gap
}

TEST(ViaPointCoding, MarkerBasisWithoutAModelRemovesHeadMotionByRole) {
  // Three coils fixed to a head that turns and moves, two "lip" coils fixed in the head frame: after
  // removal the lips stand still, whatever their names (no face model involved).
  corpus::MarkerTrack track;
  track.rate_hz = 100;
  for (const char* n : {"REF", "BN", "UI"}) track.markers.push_back({n, corpus::MarkerRole::kHead});
  for (const char* n : {"UL", "LL"}) track.markers.push_back({n, corpus::MarkerRole::kFace});
  const Eigen::Vector3d local[5] = {{0, 0, 0}, {0, 57, 5}, {110, -39, 0}, {-10, -5, 3}, {-9, -25, 2}};
  track.positions.resize(50, 15);
  for (int f = 0; f < 50; ++f) {
    const double angle = 0.2 * std::sin(f / 7.0);
    const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
    const Eigen::Vector3d t(2.0 * f / 50, -1, 0.5 * std::cos(f / 5.0));
    for (int m = 0; m < 5; ++m) track.SetPosition(f, m, r * local[m] + t);
  }
  ViaPointChannelOptions options;
  options.markers = {"LL", "UL"};
  const ViaPointChannels c = ChannelsFromTrack(track, "coils", options);
  ASSERT_EQ(c.marker_names, (std::vector<std::string>{"LL", "UL"}));
  EXPECT_EQ(c.header.channel_names[0], "LL.x");
  EXPECT_EQ(c.header.model_fingerprint, MarkerSetFingerprint({"LL", "UL"}));
  const Eigen::RowVectorXd first = c.channels.row(0);
  EXPECT_LT(MaxAbs(c.channels.rowwise() - first), 1e-9);
  EXPECT_EQ(c.output_map.size(), 0);

  options.markers = {"TT"};
  EXPECT_THROW(ChannelsFromTrack(track, "coils", options), InputError);
  options.markers = {"BN"};
  EXPECT_THROW(ChannelsFromTrack(track, "coils", options), InputError);  // a head marker
  options.markers = {};
  options.basis = codex::ChannelBasis::kFaceCoefficients;
  options.model = &Model();
  EXPECT_THROW(ChannelsFromTrack(track, "coils", options), InputError);  // not the model's markers
}

TEST(ViaPointCoding, FingerprintsTellModelsAndMarkerSetsApart) {
  EXPECT_EQ(FaceModelFingerprint(Model()), FaceModelFingerprint(face::FaceModel::Build(face::MakeBuiltinHeadSource())));
  EXPECT_NE(FaceModelFingerprint(Model()), FaceModelFingerprint(FiveComponentModel()));
  EXPECT_EQ(FaceModelFingerprint(Model()).size(), 32u);
  EXPECT_NE(MarkerSetFingerprint({"A", "B"}), MarkerSetFingerprint({"B", "A"}));
  EXPECT_NE(MarkerSetFingerprint({"AB"}), MarkerSetFingerprint({"A", "B"}));
}

TEST(ViaPointCoding, DecodingRefusesAStreamOfAnotherFaceModelNamingBoth) {
  codex::ViaPointStream stream;
  stream.header.basis = codex::ChannelBasis::kFaceCoefficients;
  stream.header.model_name = "builtin";
  stream.header.model_fingerprint = FaceModelFingerprint(Model());
  for (int j = 0; j < Model().component_count(); ++j) stream.header.channel_names.push_back(std::string("c").append(std::to_string(j + 1)));
  stream.header.duration_s = 1.0;
  stream.header.quantiser_steps = Eigen::VectorXd::Constant(Model().component_count(), 0.01);
  stream.ticks = {0, 30};
  stream.values = Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic>::Zero(2, Model().component_count());
  try {
    DecodeViaPointMarkers(stream, 60.0, &FiveComponentModel(), "take.vpt");
    FAIL() << "a stream of another face model was decoded";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("take.vpt"), std::string::npos) << message;
    EXPECT_NE(message.find(FaceModelFingerprint(Model())), std::string::npos) << message;
    EXPECT_NE(message.find(FaceModelFingerprint(FiveComponentModel())), std::string::npos) << message;
  }
  EXPECT_THROW(DecodeViaPointMarkers(stream, 60.0, nullptr, "take.vpt"), InputError);  // no model at all

  // Zero coefficients at both via points decode to the mean face's markers, 60 frames.
  const corpus::MarkerTrack mean = DecodeViaPointMarkers(stream, 60.0, &Model(), "take.vpt");
  ASSERT_EQ(mean.frame_count(), 60);
  ASSERT_EQ(mean.marker_count(), 18);
  EXPECT_LT((mean.positions.row(37).transpose() - Model().face_marker_mean()).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(ViaPointCoding, TrackToStreamToMarkersStaysWithinTheBound) {
  for (const auto basis : {codex::ChannelBasis::kMarkers, codex::ChannelBasis::kFaceCoefficients}) {
    SCOPED_TRACE(std::string(codex::ToString(basis)));
    const corpus::MarkerTrack track = Speechlike(2.0);
    ViaPointChannelOptions options;
    options.basis = basis;
    options.model = &Model();
    const ViaPointChannels c = ChannelsFromTrack(track, "posed", options);
    const double bound = 0.5;
    const auto encoder = ViaPointEncoderOptions(c, bound, codex::ErrorMeasure::kRms);
    const auto encoded = codex::EncodeTrajectory(c.channels, c.rate_hz, c.start_time_s, encoder);
    ASSERT_TRUE(encoded.within_bound);
    // Through the bytes, as a receiver would get them.
    const auto bytes = codex::EncodeViaPointStream(encoded.stream);
    const auto received = codex::DecodeViaPointStream(bytes, "posed.vpt");
    const corpus::MarkerTrack decoded = DecodeViaPointMarkers(received, c.rate_hz, &Model(), "posed.vpt");
    ASSERT_EQ(decoded.frame_count(), c.frame_count());
    ASSERT_EQ(decoded.marker_count(), 18);
    codex::ErrorSpec spec;
    const auto error = codex::MeasureTrackError(decoded.positions, c.reference_markers, spec);
    // Every marker's RMS within the bound (the model's own span: no model error to add).
    EXPECT_LE(error.per_point_rms.maxCoeff(), bound + 1e-3);
    EXPECT_LT(received.array_count(), c.frame_count() / 3);  // and it is a compression
    // animate's drive: the same markers in the model's order, head fixed.
    const FaceDrive drive = FaceDriveFromViaPoints(received, Model(), 30.0, "posed.vpt");
    EXPECT_EQ(drive.face_markers.rows(), std::lround(c.duration_s() * 30.0));
    EXPECT_EQ(drive.frames_without_markers, 0);
  }
}

}  // namespace
}  // namespace viaface::synth
