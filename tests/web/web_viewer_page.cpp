// The web tests' page fixture until `viaface say --also web` writes one: a viewer page for a glb
// and a WAV, through render::FormatViewerHtml and the bundle WebViewerBundle() finds.
//   web_viewer_page GLB WAV TITLE OUT.html
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "viaface/base/atomic_output_file.h"
#include "viaface/base/file_reading.h"
#include "viaface/render/web_viewer.h"

namespace {

std::vector<std::uint8_t> ReadBytes(const char* path) {
  const std::string text = viaface::base::ReadWholeFile(path);
  return {text.begin(), text.end()};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: web_viewer_page GLB WAV TITLE OUT.html\n");
    return 2;
  }
  try {
    const std::string bundle = viaface::base::ReadWholeFile(viaface::render::WebViewerBundle());
    const std::string html = viaface::render::FormatViewerHtml(ReadBytes(argv[1]), ReadBytes(argv[2]), argv[3], bundle);
    viaface::base::WriteFileAtomically(argv[4], html);
    std::printf("%s: %zu bytes\n", argv[4], html.size());
  } catch (const std::exception& error) {
    std::fprintf(stderr, "web_viewer_page: %s\n", error.what());
    return 1;
  }
  return 0;
}
