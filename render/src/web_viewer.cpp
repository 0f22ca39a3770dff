#include "viaface/render/web_viewer.h"

#include <cctype>
#include <cstdlib>
#include <limits>
#include <system_error>

#include "viaface/base/error.h"
#include "markup_escape.h"
#include "viaface/base/project_data.h"

extern "C" {
#include <libavutil/base64.h>
}

namespace viaface::render {
namespace {

bool IsFile(const std::filesystem::path& path) {
  std::error_code error;
  return std::filesystem::is_regular_file(path, error);
}

// A script inside <script>…</script> ends at the first "</script" in any case (HTML's
// script-data state). In a bundle that can only sit in a string or a regular expression, where
// "<\/" means the same characters, so escaping the slash keeps the script's meaning.
std::string EscapeScript(const std::string& js) {
  std::string out;
  out.reserve(js.size());
  for (std::size_t i = 0; i < js.size(); ++i) {
    out += js[i];
    if (js[i] == '<' && i + 1 < js.size() && js[i + 1] == '/' && js.size() - i >= 8) {
      std::string word = js.substr(i + 2, 6);
      for (char& c : word) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (word == "script") out += '\\';
    }
  }
  return out;
}

}  // namespace

std::filesystem::path WebViewerBundle() {
  if (const char* env = std::getenv("VIAFACE_WEB_BUNDLE"); env != nullptr && *env != '\0') {
    if (IsFile(env)) return env;
    throw InputError(env, "", "no such file (named by VIAFACE_WEB_BUNDLE, the web viewer's bundle)");
  }
  const auto beside = (base::ExecutableDir() / ".." / "web" / "viewer.bundle.js").lexically_normal();
  if (IsFile(beside)) return beside;
  const std::filesystem::path built = VIAFACE_WEB_BUNDLE_BUILT;
  if (IsFile(built)) return built;
  throw InputError(built.string(), "",
                   "the web viewer is not installed: run `tools/setup.sh web` (needs Node.js and npm)");
}

// libavutil's encoder: render already links libavutil for the movies, so no second copy of a
// well-tested routine is written here. It takes int sizes; bigger inputs are refused.
std::string Base64(const std::vector<std::uint8_t>& bytes) {
  constexpr std::size_t kLargest = (std::numeric_limits<int>::max() - 1) / 4 * 3;
  if (bytes.size() > kLargest) {
    throw InputError("", "", "cannot inline " + std::to_string(bytes.size()) + " bytes in a page (over 1.5 GB)");
  }
  std::string text(AV_BASE64_SIZE(bytes.size()), '\0');
  av_base64_encode(text.data(), static_cast<int>(text.size()), bytes.data(), static_cast<int>(bytes.size()));
  text.pop_back();  // the encoder's terminating NUL
  return text;
}

std::string FormatViewerHtml(const std::vector<std::uint8_t>& glb, const std::vector<std::uint8_t>& wav,
                             const std::string& title, const std::string& bundle_js) {
  std::string html;
  html.reserve(bundle_js.size() + (glb.size() + wav.size()) / 3 * 4 + 1024);
  html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  html += "<meta name=\"generator\" content=\"viaface\">\n";
  html += "<title>" + EscapeMarkup(title) + "</title>\n</head>\n<body>\n";
  // Data blocks: a script of an unknown type is neither run nor shown, and base64 has no '<'.
  html += "<script id=\"viaface-glb\" type=\"application/octet-stream\">" + Base64(glb) + "</script>\n";
  html += "<script id=\"viaface-wav\" type=\"application/octet-stream\">" + Base64(wav) + "</script>\n";
  html += "<script>\n" + EscapeScript(bundle_js) + "\n</script>\n</body>\n</html>\n";
  return html;
}

}  // namespace viaface::render
