#include <gtest/gtest.h>

#include "viaface/base/error.h"
#include "viaface/codex/viapoint_stream.h"

namespace viaface::codex {
namespace {

TEST(ChannelBasis, NamesRoundTripAndUnknownNamesAreUsageErrors) {
  for (ChannelBasis b : {ChannelBasis::kMarkers, ChannelBasis::kFaceCoefficients})
    EXPECT_EQ(ChannelBasisFromString(ToString(b)), b);
  EXPECT_EQ(ToString(ChannelBasis::kFaceCoefficients), "coefficients");
  EXPECT_THROW(ChannelBasisFromString("pca"), UsageError);
}

}  // namespace
}  // namespace viaface::codex
