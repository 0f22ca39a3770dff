// The .mhmat reader (see mhmat.h).
#include "viaface/face/mhmat.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <string_view>
#include <system_error>
#include <vector>

#include "viaface/base/error.h"
#include "viaface/base/file_reading.h"
#include "whitespace_words.h"

namespace viaface::face {

namespace {

bool EqualsIgnoringCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  return true;
}

}  // namespace

MhMaterial ReadMhmat(const std::filesystem::path& path) {
  const std::string text = base::ReadWholeFile(path);
  MhMaterial m;
  m.file = path;
  long line_number = 0;
  auto fail = [&](const std::string& cause) -> void {
    throw InputError(path.string(), "line " + std::to_string(line_number), cause);
  };
  std::size_t begin = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    ++line_number;
    const std::vector<std::string_view> words = SplitWords(std::string_view(text).substr(begin, end - begin));
    begin = end + 1;
    if (words.empty() || words[0].starts_with("#") || words[0].starts_with("//")) continue;
    const std::string_view key = words[0];
    auto number = [&](std::size_t i) {
      if (i >= words.size()) fail("'" + std::string(key) + "' needs " + std::to_string(i) + " value(s)");
      float value = 0.0f;
      const char* first = words[i].data();
      const char* last = first + words[i].size();
      auto [ptr, ec] = std::from_chars(first, last, value);
      if (ec != std::errc() || ptr != last || !std::isfinite(value))
        fail("expected a number, got '" + std::string(words[i]) + "'");
      return value;
    };
    auto colour = [&]() {
      if (words.size() != 4) fail("'" + std::string(key) + "' needs 3 numbers (r g b)");
      return Eigen::Vector3f(number(1), number(2), number(3));
    };
    auto flag = [&]() {
      if (words.size() != 2) fail("'" + std::string(key) + "' needs True or False");
      if (EqualsIgnoringCase(words[1], "true")) return true;
      if (EqualsIgnoringCase(words[1], "false")) return false;
      fail("expected True or False, got '" + std::string(words[1]) + "'");
      return false;
    };
    if (key == "name") {
      m.name = words.size() > 1 ? std::string(words[1]) : std::string();
    } else if (key == "diffuseColor") {
      m.diffuse_color = colour();
    } else if (key == "specularColor") {
      m.specular_color = colour();
    } else if (key == "ambientColor") {
      m.ambient_color = colour();
    } else if (key == "shininess") {
      m.shininess = number(1);
    } else if (key == "opacity") {
      m.opacity = number(1);
    } else if (key == "transparent") {
      m.transparent = flag();
    } else if (key == "alphaToCoverage") {
      m.alpha_to_coverage = flag();
    } else if (key == "backfaceCull") {
      m.backface_cull = flag();
    } else if (key == "diffuseTexture") {
      if (words.size() < 2) fail("'diffuseTexture' needs a file name");
      m.diffuse_texture = path.parent_path() / std::filesystem::path(std::string(words[1])).filename();
    }
  }
  return m;
}

}  // namespace viaface::face
