// Names of the channel bases, as written in .vpt headers and on the command line.
#include <string>

#include "viaface/base/error.h"
#include "viaface/codex/viapoint_stream.h"

namespace viaface::codex {

std::string_view ToString(ChannelBasis basis) {
  return basis == ChannelBasis::kMarkers ? "markers" : "coefficients";
}

ChannelBasis ChannelBasisFromString(std::string_view text) {
  if (text == "markers") return ChannelBasis::kMarkers;
  if (text == "coefficients") return ChannelBasis::kFaceCoefficients;
  throw UsageError("unknown channel basis '" + std::string(text) + "' (expected markers or coefficients)");
}

}  // namespace viaface::codex
