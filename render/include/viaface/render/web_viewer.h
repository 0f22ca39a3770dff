// The browser viewer of `--also web`: one self-contained HTML page (three.js viewer script, glb and
// WAV all inline) that plays face and sound in sync from file://. The script is web/src/viewer.js,
// bundled at setup time into the build tree (web/build.mjs).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace viaface::render {

/// The viewer's bundled script: $VIAFACE_WEB_BUNDLE if set, else web/viewer.bundle.js beside the
/// executable's folder (build/tools/viaface -> build/web/), else the build tree's (compiled in).
/// Throws InputError when it is missing ("the web viewer is not installed: run `tools/setup.sh
/// web` (needs Node.js and npm)").
std::filesystem::path WebViewerBundle();

/// The page: `title` (plain text, escaped here) in <title>, the glb and the WAV base64-encoded in
/// <script type="application/octet-stream"> elements #viaface-glb and #viaface-wav, then
/// `bundle_js` (the file WebViewerBundle() names) inline. Size ≈ 4/3 (glb + wav) + bundle.
std::string FormatViewerHtml(const std::vector<std::uint8_t>& glb, const std::vector<std::uint8_t>& wav,
                             const std::string& title, const std::string& bundle_js);

/// RFC 4648 base64 (with '=' padding) of `bytes`.
std::string Base64(const std::vector<std::uint8_t>& bytes);

}  // namespace viaface::render
