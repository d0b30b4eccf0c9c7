#pragma once
// Artifact names shared by the stereo stages (rectify → disparity → background → trimap).

namespace easel::pipeline::stages::artifacts {

inline constexpr const char* kLeft = "left.png";
inline constexpr const char* kRight = "right.png";
inline constexpr const char* kBackgroundLeft = "background_left.png";
inline constexpr const char* kBackgroundRight = "background_right.png";
inline constexpr const char* kCalibration = "calibration.yml";

inline constexpr const char* kView = "view.png";
inline constexpr const char* kRectifiedRight = "rectified_right.png";
inline constexpr const char* kBackgroundView = "background_view.png";
inline constexpr const char* kBackgroundRectifiedRight = "background_rectified_right.png";

inline constexpr const char* kDisparity = "disparity.png";
inline constexpr const char* kDisparityRaw = "disparity_raw.png";
inline constexpr const char* kBackgroundDisparityRaw = "background_disparity_raw.png";

inline constexpr const char* kRoughMask = "rough_mask.png";
/// Where the scene's disparity agrees with the empty scene's (255), for the trimap.
inline constexpr const char* kBackgroundDepth = "background_depth.png";
/// Where the scene's disparity says "in front of the empty scene" (255), for the trimap.
inline constexpr const char* kForegroundDepth = "foreground_depth.png";
/// Without an empty scene: the support planes found in the scene disparity, and the mask (picture).
inline constexpr const char* kSupportPlanes = "support_planes.png";
inline constexpr const char* kTrimap = "trimap.png";

// A person's guidance (JobInputs::guidance), written by the ingest stage when given.
/// {"box": [x, y, width, height]} (pixels of the view).
inline constexpr const char* kGuidanceBox = "guidance_box.json";
inline constexpr const char* kGuidanceScribbles = "guidance_scribbles.png";  ///< trimap values
inline constexpr const char* kGuidanceTrimap = "guidance_trimap.png";        ///< trimap values
inline constexpr const char* kGuidanceMask = "guidance_mask.png";            ///< 0 / 255

}  // namespace easel::pipeline::stages::artifacts
