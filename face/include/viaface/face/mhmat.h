// MakeHuman material files (.mhmat): the keys a Blinn–Phong renderer can use.
//
// Format (makehuman/lib/material.py @ a8bc2d54, fromFile): UTF-8 text, `key values…` per line,
// split on whitespace; lines whose first word starts with `#` or `//` are comments. Colours are
// three numbers in [0, 1], shininess in [0, 1] (MakeHuman's, not a Phong exponent), booleans
// `True`/`False` (any case). Keys not listed below (shader, shaderParam, shaderConfig,
// litsphere, sss…, tags) are MakeHuman shader settings and are read past.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>

namespace viaface::face {

struct MhMaterial {
  std::filesystem::path file;
  std::string name;
  Eigen::Vector3f diffuse_color{1.0f, 1.0f, 1.0f};   // multiplies the diffuse texture
  Eigen::Vector3f specular_color{1.0f, 1.0f, 1.0f};
  Eigen::Vector3f ambient_color{0.0f, 0.0f, 0.0f};
  float shininess = 1.0f;       // MakeHuman's [0, 1]
  float opacity = 1.0f;
  bool transparent = false;     // the texture's alpha is used
  bool alpha_to_coverage = false;
  bool backface_cull = true;    // false: the surface is seen from both sides (cards)
  /// diffuseTexture resolved by FILE NAME in the .mhmat's folder (upstream writes paths such as
  /// `../textures/x.png` that the kit's layout does not keep); empty when there is none.
  std::filesystem::path diffuse_texture;
};

/// Reads a .mhmat. Throws InputError naming the file and line for a malformed colour, number or
/// boolean; a missing file is InputError naming it.
MhMaterial ReadMhmat(const std::filesystem::path& path);

}  // namespace viaface::face
