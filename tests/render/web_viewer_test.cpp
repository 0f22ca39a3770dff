#include "viaface/render/web_viewer.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <random>
#include <string>

#include "test_assets.h"
#include "viaface/base/error.h"

namespace viaface::render {
namespace {

// An independent decoder (RFC 4648 §4), to check the encoder by round trip.
std::vector<std::uint8_t> DecodeBase64(const std::string& text) {
  const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<std::uint8_t> out;
  unsigned bits = 0, count = 0;
  for (char c : text) {
    if (c == '=') break;
    const auto value = alphabet.find(c);
    EXPECT_NE(value, std::string::npos) << "not base64: '" << c << "'";
    bits = (bits << 6) | unsigned(value);
    count += 6;
    if (count >= 8) {
      count -= 8;
      out.push_back(std::uint8_t(bits >> count));
    }
  }
  return out;
}

// The text between `open` and the next `close` after it, or "" if absent.
std::string Between(const std::string& text, const std::string& open, const std::string& close) {
  const auto start = text.find(open);
  if (start == std::string::npos) return "";
  const auto end = text.find(close, start + open.size());
  return end == std::string::npos ? "" : text.substr(start + open.size(), end - start - open.size());
}

TEST(Base64, EncodesRfc4648TestVectors) {
  // RFC 4648 §10.
  const std::pair<std::string, std::string> vectors[] = {
      {"", ""}, {"f", "Zg=="}, {"fo", "Zm8="}, {"foo", "Zm9v"},
      {"foob", "Zm9vYg=="}, {"fooba", "Zm9vYmE="}, {"foobar", "Zm9vYmFy"}};
  for (const auto& [plain, encoded] : vectors) {
    EXPECT_EQ(Base64(std::vector<std::uint8_t>(plain.begin(), plain.end())), encoded) << plain;
  }
}

TEST(Base64, RoundTripsEveryByteValueAndLength) {
  std::mt19937 rng(14);
  for (std::size_t n : {1u, 2u, 3u, 255u, 256u, 257u, 100000u}) {
    std::vector<std::uint8_t> bytes(n);
    for (std::size_t i = 0; i < n; ++i) bytes[i] = n == 256 ? std::uint8_t(i) : std::uint8_t(rng());
    const std::string text = Base64(bytes);
    EXPECT_EQ(text.size(), (n + 2) / 3 * 4);
    EXPECT_EQ(DecodeBase64(text), bytes) << n << " bytes";
  }
}

TEST(FormatViewerHtml, CarriesTheGlbAndWavInlineAndTheScriptLast) {
  const std::vector<std::uint8_t> glb = {'g', 'l', 'T', 'F', 2, 0, 0, 0, 0xff, 0x00};
  const std::vector<std::uint8_t> wav = {'R', 'I', 'F', 'F', 1, 2, 3};
  const std::string html = FormatViewerHtml(glb, wav, "hello", "window.viafaceViewer = 1;");
  EXPECT_TRUE(html.starts_with("<!DOCTYPE html>"));
  EXPECT_EQ(Between(html, "<title>", "</title>"), "hello");
  EXPECT_EQ(DecodeBase64(Between(html, "<script id=\"viaface-glb\" type=\"application/octet-stream\">", "</script>")), glb);
  EXPECT_EQ(DecodeBase64(Between(html, "<script id=\"viaface-wav\" type=\"application/octet-stream\">", "</script>")), wav);
  // The viewer runs after both data elements exist.
  const auto script = html.find("window.viafaceViewer = 1;");
  ASSERT_NE(script, std::string::npos);
  EXPECT_GT(script, html.find("viaface-wav"));
  // Nothing to fetch: no src= or href= in the page.
  EXPECT_EQ(html.find("src="), std::string::npos);
  EXPECT_EQ(html.find("href="), std::string::npos);
}

TEST(FormatViewerHtml, EscapesTheTitle) {
  const std::string html = FormatViewerHtml({}, {}, "a < b & \"c\" </title><script>x()</script>", "");
  EXPECT_EQ(Between(html, "<title>", "</title>"),
            "a &lt; b &amp; &quot;c&quot; &lt;/title&gt;&lt;script&gt;x()&lt;/script&gt;");
}

TEST(FormatViewerHtml, AScriptEndTagInTheBundleCannotEndTheScript) {
  const std::string html = FormatViewerHtml({}, {}, "t", "var s = '</script><b>', r = /<\\/SCRIPT/; var u = '</scrip';");
  // The bundle's script element ends only at the page's own closing tag.
  const auto start = html.rfind("<script>");
  const std::string body = Between(html.substr(start), "<script>", "</script>");
  EXPECT_EQ(body, "\nvar s = '<\\/script><b>', r = /<\\/SCRIPT/; var u = '</scrip';\n");
  EXPECT_EQ(html.substr(start + std::string("<script>").size() + body.size()), "</script>\n</body>\n</html>\n");
}

TEST(WebViewerBundle, FollowsTheEnvironmentVariable) {
  const auto dir = viaface::testing::ScratchDir("web-bundle");
  const auto bundle = dir / "viewer.bundle.js";
  std::ofstream(bundle) << "// bundle\n";
  ::setenv("VIAFACE_WEB_BUNDLE", bundle.c_str(), 1);
  EXPECT_EQ(WebViewerBundle(), bundle);
  ::setenv("VIAFACE_WEB_BUNDLE", (dir / "missing.js").c_str(), 1);
  try {
    WebViewerBundle();
    ADD_FAILURE() << "no error for a missing VIAFACE_WEB_BUNDLE";
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), (dir / "missing.js").string());
    EXPECT_NE(error.cause().find("VIAFACE_WEB_BUNDLE"), std::string::npos) << error.what();
  }
  ::unsetenv("VIAFACE_WEB_BUNDLE");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace viaface::render
