// The render library's exception: OSMesa, FFmpeg and image-file failures the caller cannot prevent.
// what() names the file, the place (frame, time, byte offset) and the cause.
#pragma once

#include <stdexcept>

namespace viaface::render {

class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace viaface::render
