// The .mhclo reader and MakeHuman's proxy fitting (see mhclo.h for the format).
#include "viaface/face/mhclo.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string_view>
#include <system_error>

#include "viaface/base/error.h"
#include "viaface/base/file_reading.h"
#include "whitespace_words.h"

namespace viaface::face {

namespace {

std::string Join(const std::vector<std::string_view>& words, std::size_t from) {
  std::string out;
  for (std::size_t i = from; i < words.size(); ++i) {
    if (!out.empty()) out += ' ';
    out += words[i];
  }
  return out;
}

class MhcloParser {
 public:
  MhcloParser(const std::filesystem::path& path, int base_vertex_count)
      : path_(path), base_count_(base_vertex_count) {
    proxy_.file = path;
  }

  MhcloProxy Parse(std::string_view text) {
    std::vector<double> offsets;
    std::size_t begin = 0;
    while (begin < text.size()) {
      std::size_t end = text.find('\n', begin);
      if (end == std::string_view::npos) end = text.size();
      ++line_;
      Line(text.substr(begin, end - begin), offsets);
      begin = end + 1;
    }
    if (proxy_.obj_file.empty()) Fail(0, "has no obj_file line");
    if (proxy_.verts_line == 0) Fail(0, "has no verts section");
    if (proxy_.refs.empty()) Fail(proxy_.verts_line, "the verts section is empty");
    proxy_.offsets = Eigen::Map<const Eigen::Matrix3Xd>(offsets.data(), 3, static_cast<Eigen::Index>(offsets.size() / 3));
    std::sort(proxy_.delete_verts.begin(), proxy_.delete_verts.end());
    proxy_.delete_verts.erase(std::unique(proxy_.delete_verts.begin(), proxy_.delete_verts.end()),
                              proxy_.delete_verts.end());
    return std::move(proxy_);
  }

 private:
  enum class Section { kHeader, kVerts, kDeleteVerts, kSkipped };

  [[noreturn]] void Fail(long line, const std::string& cause) const {
    throw InputError(path_.string(), line > 0 ? "line " + std::to_string(line) : std::string(), cause);
  }

  template <class T>
  T Number(std::string_view word, const char* what) const {
    const char* first = word.data();
    const char* last = word.data() + word.size();
    if (first != last && *first == '+') ++first;
    T value{};
    auto [ptr, ec] = std::from_chars(first, last, value);
    if (ec != std::errc() || ptr != last)
      Fail(line_, std::string("expected ") + what + ", got '" + std::string(word) + "'");
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(value)) Fail(line_, std::string(what) + " is not finite");
    }
    return value;
  }

  int Vertex(std::string_view word) const {
    const long v = Number<long>(word, "a base vertex index");
    if (v < 0 || v >= base_count_)
      Fail(line_, "vertex " + std::to_string(v) + " out of range (" + std::to_string(base_count_) + " vertices)");
    return static_cast<int>(v);
  }

  /// "obj_file ../x/high-poly.obj" → high-poly.obj in the .mhclo's folder.
  std::filesystem::path Sibling(const std::vector<std::string_view>& words) const {
    if (words.size() < 2) Fail(line_, "'" + std::string(words[0]) + "' needs a file name");
    return path_.parent_path() / std::filesystem::path(Join(words, 1)).filename();
  }

  void Line(std::string_view line, std::vector<double>& offsets) {
    const std::vector<std::string_view> words = SplitWords(line);
    if (words.empty() || words[0].front() == '#') return;
    const std::string_view key = words[0];
    const bool numeric = (key.front() >= '0' && key.front() <= '9') || key == "-";
    if (numeric) {
      if (section_ == Section::kVerts) return VertLine(words, offsets);
      if (section_ == Section::kDeleteVerts) return DeleteLine(words);
      if (section_ == Section::kSkipped) return;
      Fail(line_, "a line of numbers outside a verts or delete_verts section");
    }
    section_ = Section::kHeader;
    if (key == "verts") {
      if (proxy_.verts_line != 0) Fail(line_, "a second verts section (the first is at line " +
                                                  std::to_string(proxy_.verts_line) + ")");
      proxy_.verts_line = static_cast<int>(line_);
      section_ = Section::kVerts;
    } else if (key == "delete_verts") {
      section_ = Section::kDeleteVerts;
      if (words.size() > 1) DeleteLine({words.begin() + 1, words.end()});
    } else if (key == "weights") {
      section_ = Section::kSkipped;  // vertex-bone weights: not needed for fitting
    } else if (key == "name") {
      proxy_.name = Join(words, 1);
    } else if (key == "uuid") {
      proxy_.uuid = Join(words, 1);
    } else if (key == "basemesh") {
      proxy_.basemesh = Join(words, 1);
    } else if (key == "tag") {
      proxy_.tags.push_back(Join(words, 1));
    } else if (key == "obj_file") {
      proxy_.obj_file = Sibling(words);
    } else if (key == "material") {
      proxy_.material = Sibling(words);
    } else if (key == "z_depth") {
      if (words.size() != 2) Fail(line_, "z_depth needs one number");
      proxy_.z_depth = Number<int>(words[1], "an integer z_depth");
    } else if (key == "x_scale" || key == "y_scale" || key == "z_scale") {
      if (words.size() != 4) Fail(line_, std::string(key) + " needs 3 fields (vA vB d), got " +
                                             std::to_string(words.size() - 1));
      MhcloScale& s = proxy_.scale[key[0] - 'x'];
      s.vertex_a = Vertex(words[1]);
      s.vertex_b = Vertex(words[2]);
      s.distance = Number<double>(words[3], "a distance");
      if (!(s.distance > 0.0)) Fail(line_, std::string(key) + " distance must be positive");
    } else if (key.starts_with("shear_") || key.starts_with("l_") || key.starts_with("r_")) {
      Fail(line_, "'" + std::string(key) + "' is not supported (only x/y/z_scale fitting)");
    }
    // Other keys (description, version, max_pole, special_pose, uvLayer, …) do not change the fit.
  }

  void VertLine(const std::vector<std::string_view>& words, std::vector<double>& offsets) {
    std::array<int, 3> refs{};
    std::array<double, 3> weights{1.0, 0.0, 0.0};
    double offset[3] = {0.0, 0.0, 0.0};
    if (words.size() == 1) {
      const int v = Vertex(words[0]);
      refs = {v, v, v};
    } else if (words.size() == 6 || words.size() == 9) {
      for (int k = 0; k < 3; ++k) refs[k] = Vertex(words[k]);
      for (int k = 0; k < 3; ++k) weights[k] = Number<double>(words[3 + k], "a weight");
      if (words.size() == 9)
        for (int k = 0; k < 3; ++k) offset[k] = Number<double>(words[6 + k], "an offset");
    } else {
      Fail(line_, "expected 1, 6 or 9 fields, got " + std::to_string(words.size()));
    }
    proxy_.refs.push_back(refs);
    proxy_.weights.push_back(weights);
    offsets.insert(offsets.end(), offset, offset + 3);
  }

  void DeleteLine(const std::vector<std::string_view>& words) {
    for (std::size_t i = 0; i < words.size(); ++i) {
      if (words[i] == "-") {
        if (i == 0 || i + 1 == words.size() || words[i + 1] == "-")
          Fail(line_, "a '-' range needs a number on each side");
        const int from = proxy_.delete_verts.back();
        const int to = Vertex(words[++i]);
        if (to < from) Fail(line_, "range " + std::to_string(from) + " - " + std::to_string(to) + " runs backwards");
        for (int v = from + 1; v <= to; ++v) proxy_.delete_verts.push_back(v);
      } else {
        proxy_.delete_verts.push_back(Vertex(words[i]));
      }
    }
  }

  const std::filesystem::path& path_;
  const int base_count_;
  MhcloProxy proxy_;
  long line_ = 0;
  Section section_ = Section::kHeader;
};

}  // namespace

MhcloProxy ReadMhclo(const std::filesystem::path& path, int base_vertex_count) {
  const std::string text = base::ReadWholeFile(path);
  return MhcloParser(path, base_vertex_count).Parse(text);
}

Eigen::Vector3d MhcloScaleOn(const MhcloProxy& proxy, const Eigen::Matrix3Xd& base, double units_to_mm) {
  Eigen::Vector3d s = Eigen::Vector3d::Ones();
  for (int axis = 0; axis < 3; ++axis) {
    const MhcloScale& line = proxy.scale[axis];
    if (line.vertex_a < 0) continue;
    s(axis) = std::abs(base(axis, line.vertex_a) - base(axis, line.vertex_b)) / (line.distance * units_to_mm);
  }
  return s;
}

Eigen::Matrix3Xd FitMhclo(const MhcloProxy& proxy, const Eigen::Matrix3Xd& base, const Eigen::Vector3d& scale,
                          double units_to_mm) {
  Eigen::Matrix3Xd out(3, proxy.vertex_count());
  for (int p = 0; p < proxy.vertex_count(); ++p) {
    Eigen::Vector3d x = scale.cwiseProduct(proxy.offsets.col(p)) * units_to_mm;
    for (int k = 0; k < 3; ++k)
      if (proxy.weights[p][k] != 0.0) x += proxy.weights[p][k] * base.col(proxy.refs[p][k]);
    out.col(p) = x;
  }
  return out;
}

ObjMesh ReadMhcloMesh(const MhcloProxy& proxy, double units_to_mm) {
  ObjMesh mesh = ReadObj(proxy.obj_file, {.scale_to_mm = units_to_mm});
  if (mesh.vertex_count() != proxy.vertex_count()) {
    throw InputError(proxy.file.string(), "line " + std::to_string(proxy.verts_line),
                     "the verts section has " + std::to_string(proxy.vertex_count()) + " lines, but " +
                         proxy.obj_file.filename().string() + " has " + std::to_string(mesh.vertex_count()) +
                         " vertices");
  }
  return mesh;
}

}  // namespace viaface::face
