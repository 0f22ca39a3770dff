// Every shape, articulation and appearance parameter of the built-in generated head, in one
// place so it can be tuned. Lengths in mm, angles in degrees, colours linear RGB in [0, 1].
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace viaface::face {

/// One horizontal section of the lofted skull-and-face base surface (before features).
/// The section is a superellipse: half-width `half_width_mm` in x, `front_mm` ahead of the
/// head centre in z, `back_mm` behind it.
struct HeadSection {
  double y_mm = 0.0;
  double half_width_mm = 70.0;
  double front_mm = 85.0;
  double back_mm = 100.0;
};

/// Head coordinates: origin at the head centre, y up, face along +z, +x to the subject's left.
struct BuiltinHeadShapeParams {
  double crown_y_mm = 125.0;        // top of the skull (chin-to-crown ≈ 230 mm)
  double dome_start_y_mm = 40.0;    // above this the head is an elliptic dome
  // Sections from the dome start down to the chin, top to bottom; interpolated by monotone
  // cubic (Fritsch–Carlson) in y.
  std::vector<HeadSection> sections = {
      {40.0, 72.0, 85.0, 100.0},  {15.0, 73.5, 85.0, 102.0},  {-5.0, 72.0, 86.0, 99.0},
      {-30.0, 67.0, 87.0, 90.0},  {-50.0, 62.0, 88.0, 78.0},  {-65.0, 58.0, 88.0, 68.0},
      {-80.0, 53.0, 86.0, 58.0},  {-92.0, 43.0, 83.0, 50.0},  {-100.0, 31.0, 78.0, 45.0},
  };
  double front_exponent = 2.6;      // superellipse exponent ahead of the centre (2 = ellipse; larger = flatter face)
  double back_exponent = 2.2;       // behind the centre
  // Under the chin the sections shrink towards the neck: (y, scale) pairs after the last section.
  std::vector<Eigen::Vector2d> under_chin = {
      {-104.0, 0.93}, {-107.0, 0.82}, {-109.5, 0.66}, {-111.0, 0.47}, {-112.0, 0.25}};
  double bottom_pole_y_mm = -112.5;  // closes the head inside the neck

  // Neck: an elliptic tube from inside the head down to the bottom edge of the picture.
  double neck_top_y_mm = -45.0;
  double neck_bottom_y_mm = -175.0;
  double neck_half_width_mm = 55.0;
  double neck_centre_z_mm = -18.0;
  double neck_half_depth_mm = 52.0;
  double neck_flare_mm = 14.0;       // extra half-width at the bottom (towards the shoulders)

  // Ears: flattened ellipsoids with a hollowed outer face (concha), tilted back.
  bool ears = true;
  double ear_centre_y_mm = -8.0;
  double ear_centre_z_mm = -12.0;
  double ear_height_mm = 60.0;
  double ear_length_mm = 32.0;       // front-to-back
  double ear_thickness_mm = 9.0;
  double ear_flare_deg = 18.0;       // how far the ear stands out from the head
  double ear_tilt_deg = 15.0;        // backward tilt of the long axis
  double ear_concha_depth_mm = 4.0;
};

/// Facial features: smooth displacement fields added along +z on the front of the head.
struct BuiltinHeadFeatureParams {
  // Key heights.
  double brow_y_mm = 30.0;
  double eye_y_mm = 14.0;
  double nose_tip_y_mm = -26.0;
  double subnasale_y_mm = -38.0;
  double stomion_y_mm = -60.0;       // where the lips meet
  double chin_y_mm = -95.0;          // chin boss

  // Forehead and brow ridge.
  double brow_ridge_mm = 4.5;        // height of the ridge above the base surface
  double brow_ridge_sigma_mm = 6.0;  // vertical spread
  double brow_ridge_half_width_mm = 50.0;

  // Eyes and sockets.
  double eye_spacing_mm = 32.0;        // eye centre to midline
  double eyeball_radius_mm = 12.5;
  double eyeball_recess_mm = 4.0;      // eyeball front behind the base surface
  double lid_thickness_mm = 1.6;       // lids stand this far off the eyeball
  double fissure_half_width_mm = 12.0; // half the palpebral fissure (eye opening) width
  double upper_lid_mm = 5.0;           // opening above the eye centre
  double lower_lid_mm = 4.2;           // opening below the eye centre
  double upper_lid_peak = -0.15;       // where along the fissure (−1 medial … 1 lateral) the upper lid peaks
  double canthus_tilt_mm = 1.5;        // lateral corner higher than the medial one
  double socket_inner_mm = 11.0;       // lids hug the eyeball out to this radius
  double socket_outer_mm = 22.0;       // … and blend into the face by this radius
  double iris_angle_deg = 28.0;        // angular radius of the iris on the eyeball
  double pupil_angle_deg = 11.0;

  // Nose.
  double nasion_y_mm = 18.0;
  double nose_bridge_height_mm = 5.0;   // dorsum height above the base at the nasion
  double nose_tip_height_mm = 24.0;     // at the tip
  double nose_bridge_half_width_mm = 7.0;
  double nose_tip_half_width_mm = 10.0;
  double ala_half_spacing_mm = 13.5;    // alar wings either side of the midline
  double ala_height_mm = 8.0;
  double ala_radius_mm = 6.5;
  double nostril_depth_mm = 4.0;
  double nostril_radius_mm = 3.0;

  // Cheeks, folds, mouth region, chin.
  double cheekbone_mm = 6.0;
  double cheekbone_x_mm = 46.0;
  double cheekbone_y_mm = -2.0;
  double cheekbone_sigma_mm = 14.0;
  double cheek_mm = 3.0;                // fleshy mid-cheek
  double nasolabial_fold_mm = 2.2;      // step from cheek down to lip skin along the fold
  double muzzle_mm = 7.0;               // forward bulge of the upper and lower lip skin over the teeth
  double muzzle_radius_x_mm = 36.0;
  double muzzle_radius_y_mm = 26.0;
  double philtrum_mm = 1.0;             // depth of the groove between the philtral ridges
  double mentolabial_depth_mm = 3.0;    // sulcus between lower lip and chin
  double mentolabial_y_mm = -76.0;
  double chin_mm = 6.0;
  double chin_sigma_mm = 10.0;
};

/// The lips at rest (relaxed, just touching) and the lip mesh of the paper.
struct BuiltinHeadLipParams {
  double mouth_half_width_mm = 24.0;     // stomion to mouth corner
  double upper_lip_height_mm = 9.0;      // vermilion border above the stomion, at the midline
  double lower_lip_height_mm = 10.0;     // below
  double cupid_bow = 0.18;               // relative rise of the bow's peaks
  double upper_fullness_mm = 3.5;        // how far the mid contour bulges ahead of the skin line
  double lower_fullness_mm = 4.5;
  double inner_corner_inset_mm = 2.0;    // inner corners medial of the outer corners
  double inner_forward_mm = 1.5;         // contact line ahead of the skin line
  double mouth_line_smile_mm = 0.6;      // corners above the stomion
};

/// Grid density of the skin surface.
struct BuiltinHeadMeshParams {
  double mouth_column_mm = 2.4;          // column spacing across the mouth (fixed: 20 per lip)
  double face_column_mm = 2.4;           // near the eyes and nose sides
  double cheek_column_mm = 6.0;          // out to the side of the face
  int back_columns = 16;                 // columns around the back of the head
  double face_row_mm = 2.6;              // rows from the brow to the chin
  double eye_row_mm = 1.8;               // rows through the eyes
  int dome_rows = 12;
  int eyeball_rings = 14;
  int eyeball_segments = 24;
};

/// One key posture of the articulatory model.
struct ArticulatoryPosture {
  std::string name;
  double jaw_deg = 0.0;          // jaw opening about the hinge axis
  double aperture_mm = 0.0;      // extra lip separation (negative: lips close over an open jaw)
  double upper_lip_raise_mm = 0.0;
  double rounding = 0.0;         // 0…1: corners inward
  double protrusion = 0.0;       // 0…1: lips forward
  double spreading = 0.0;        // 0…1: corners outward, back and up
  double closure = 0.0;          // 0…1: inner contours brought together
  double press = 0.0;            // 0…1: lips pressed and thinned, chin raised
};

/// The articulatory deformation model that makes the key postures.
struct BuiltinHeadArticulationParams {
  // Jaw: rotation about the axis through both temporomandibular joints (in front of the ears),
  // with a forward condylar glide so the chin does not swing back too far.
  double hinge_y_mm = -8.0;
  double hinge_z_mm = 6.0;
  double glide_mm_per_deg = 0.35;
  double jaw_fade_mm = 3.0;        // mandible mask transition half-width at the mouth
  double jaw_corner_fade_mm = 16.0;  // … extra half-width at the corners (so the opening is an oval)
  double jaw_fade_growth = 0.55;   // … widening per mm lateral of the mouth corner
  double jaw_line_rise = 0.75;     // how fast the mandible boundary rises lateral of the corners (mm/mm)
  double jaw_back_z_mm = -5.0;     // behind this depth nothing moves with the jaw
  // Lips.
  double perioral_falloff_mm = 32.0;  // lip gestures fade to zero this far beyond the lips
  double rounding_mm = 11.0;          // corner travel inward at full rounding
  double protrusion_mm = 9.0;
  double spreading_mm = 6.0;          // corner travel outward at full spreading
  double spreading_back_mm = 3.0;
  double spreading_up_mm = 2.0;
  double spread_thinning_mm = 2.0;    // mid contour flattening at full spreading
  double press_back_mm = 2.5;         // mid contour pushed back at full press
  double press_thinning_mm = 2.0;     // vermilion border pulled towards the lip line
  double chin_raise_mm = 2.5;         // mentalis: chin skin up at full press
  double rounding_aperture = 0.55;    // rounded lips: share of the opening that turns round (corners close)

  std::vector<ArticulatoryPosture> postures = {
      // name     jaw  aper  raise round prot spread close press
      {"a",        12.0, 1.0, 2.0, 0.0, 0.0, 0.15, 0.0, 0.0},
      {"i",         4.0, 3.5, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0},
      {"u",         5.0, -2.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0},
      {"e",         8.0, 2.5, 1.0, 0.0, 0.0, 0.55, 0.0, 0.0},
      {"o",        10.0, 1.0, 0.5, 0.6, 0.5, 0.0, 0.0, 0.0},
      {"open",     24.0, 3.0, 3.0, 0.0, 0.0, 0.1, 0.0, 0.0},
      {"relaxed",   1.5, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0},
      {"clenched",  0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0},
  };
};

struct BuiltinHeadMaterialParams {
  Eigen::Vector3f skin{0.68f, 0.40f, 0.30f};
  float skin_wrap = 0.4f, skin_specular = 0.06f, skin_shininess = 14.0f;
  Eigen::Vector3f lips{0.52f, 0.17f, 0.15f};
  float lips_specular = 0.18f, lips_shininess = 30.0f;
  Eigen::Vector3f teeth{0.82f, 0.78f, 0.68f};
  Eigen::Vector3f gums{0.55f, 0.16f, 0.17f};
  Eigen::Vector3f tongue{0.50f, 0.17f, 0.17f};
  Eigen::Vector3f mouth{0.05f, 0.012f, 0.012f};
  Eigen::Vector3f eye_white{0.78f, 0.76f, 0.72f};
  Eigen::Vector3f iris{0.16f, 0.08f, 0.035f};
  Eigen::Vector3f pupil{0.01f, 0.008f, 0.008f};
  Eigen::Vector3f eyelash{0.03f, 0.02f, 0.015f};
  Eigen::Vector3f eyebrow{0.10f, 0.06f, 0.035f};
};

struct BuiltinHeadParams {
  BuiltinHeadShapeParams shape;
  BuiltinHeadFeatureParams features;
  BuiltinHeadLipParams lips;
  BuiltinHeadMeshParams mesh;
  BuiltinHeadArticulationParams articulation;
  BuiltinHeadMaterialParams materials;
};

}  // namespace viaface::face
