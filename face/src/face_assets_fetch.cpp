// Downloading the asset sets from their pinned upstream commits (libcurl), checked by sha256.
#include <algorithm>
#include <map>
#include <memory>

#include "viaface/base/atomic_output_file.h"
#include "viaface/base/checksum.h"
#include "viaface/base/error.h"
#include "viaface/face/face_assets.h"

#if __has_include(<curl/curl.h>)
#include <curl/curl.h>
#define VIAFACE_HAVE_CURL 1
#else
#define VIAFACE_HAVE_CURL 0
#endif

namespace viaface::face {

namespace {

const char* const kOfflineHint =
    "copy the files from a machine that has them with `viaface assets import DIR` "
    "(DIR laid out like ict-facekit/, makehuman/, talkinghead-targets/, makehuman-kit/, mocha-timit-sample/)";

#if VIAFACE_HAVE_CURL

std::size_t Append(char* data, std::size_t size, std::size_t count, void* user) {
  static_cast<std::string*>(user)->append(data, size * count);
  return size * count;
}

std::string Download(const std::string& url, const FetchOptions& options) {
  std::unique_ptr<CURL, void (*)(CURL*)> curl(curl_easy_init(), &curl_easy_cleanup);
  if (!curl) throw InputError(url, "", "cannot initialise libcurl");
  std::string body;
  char error[CURL_ERROR_SIZE] = "";
  curl_easy_setopt(curl.get(), CURLOPT_URL, url.c_str());
  curl_easy_setopt(curl.get(), CURLOPT_FOLLOWLOCATION, 1L);
  curl_easy_setopt(curl.get(), CURLOPT_FAILONERROR, 1L);
  curl_easy_setopt(curl.get(), CURLOPT_CONNECTTIMEOUT, options.connect_timeout_s);
  curl_easy_setopt(curl.get(), CURLOPT_TIMEOUT, options.timeout_s);
  curl_easy_setopt(curl.get(), CURLOPT_NOSIGNAL, 1L);
  curl_easy_setopt(curl.get(), CURLOPT_ERRORBUFFER, error);
  curl_easy_setopt(curl.get(), CURLOPT_WRITEFUNCTION, &Append);
  curl_easy_setopt(curl.get(), CURLOPT_WRITEDATA, &body);
  const CURLcode code = curl_easy_perform(curl.get());
  if (code == CURLE_COULDNT_RESOLVE_HOST || code == CURLE_COULDNT_CONNECT || code == CURLE_OPERATION_TIMEDOUT ||
      code == CURLE_COULDNT_RESOLVE_PROXY) {
    throw InputError(url, "", std::string("no network (") + (*error ? error : curl_easy_strerror(code)) + "); " + kOfflineHint);
  }
  if (code != CURLE_OK) throw InputError(url, "", std::string("download failed: ") + (*error ? error : curl_easy_strerror(code)));
  return body;
}

#endif

}  // namespace

void FetchAssets(const std::filesystem::path& to, const std::vector<std::string>& sets, const FetchOptions& options) {
  const AssetManifest manifest = LoadAssetManifest();
  const auto known = manifest.sets();
  for (const auto& set : sets)
    if (std::find(known.begin(), known.end(), set) == known.end())
      throw InputError("", "asset set '" + set + "'", "unknown");
#if VIAFACE_HAVE_CURL
  std::map<std::string, std::string> zips;  // url → bytes, each zip downloaded once
  for (const auto& file : manifest.files) {
    if (!sets.empty() && std::find(sets.begin(), sets.end(), file.set) == sets.end()) continue;
    const std::string url = file.source.Url();
    std::string bytes;
    if (file.source.zip_member.empty()) {
      bytes = Download(url, options);
    } else {
      auto it = zips.find(url);
      if (it == zips.end()) it = zips.emplace(url, Download(url, options)).first;
      bytes = ExtractZipMember(it->second, file.source.zip_member, url);
    }
    const std::string actual = base::Sha256Hex(bytes);
    if (actual != file.sha256)
      throw InputError(url, file.source.zip_member, "sha256 mismatch: expected " + file.sha256 + ", got " + actual);
    const auto target = to / file.relative_path;
    std::error_code error;
    std::filesystem::create_directories(target.parent_path(), error);
    if (error) throw InputError(target.parent_path().string(), "", "cannot create folder: " + error.message());
    base::WriteFileAtomically(target, bytes);
  }
#else
  (void)to;
  (void)options;
  throw InputError("", "", std::string("this build has no libcurl (build with libcurl4-openssl-dev), so it cannot "
                                       "download; ") + kOfflineHint);
#endif
}

}  // namespace viaface::face
