// clip_export.h — a world-space marker clip out to other tools: BVH (rotations fitted) and CSV.
//
// BVH: one joint per marker, named like it (skeleton.h's tree), plus a zero-length LClavicle/RClavicle
// at the Neck above each shoulder, so that the head and the two shoulders each get their own rotation.
// Centimetres, Y up; every joint rotates "Zrotation Xrotation Yrotation" (R = Rz Rx Ry, degrees), the
// root ("Hip") also has Xposition Yposition Zposition; leaves end in a zero End Site. Offsets are the
// clip's mean bone lengths along a rest pose, facing +z: a T-pose (spine up, legs down, arms out
// sideways) except for the bones under Hip and Neck and the feet, which keep their mean direction in
// the body frame. Per frame, Hip (three bones of a rigid pelvis) gets the least-squares (Kabsch)
// rotation of its bones; every other joint the shortest swing from its parent's frame that aims its
// bone at the observed marker. Each bone is aimed from where its parent was actually placed, so
// errors do not add up along a chain: a marker is off only by its bone's deviation from the mean
// length (and, under Hip, by the part of a non-rigid pelvis no rotation explains). Angles are
// unwrapped over time. flowstep's own reader maps the file back (retarget.h, built-in map "flowstep").
//
// CSV: a header naming each column's unit,
// `frame,time_s,Hip_x_m,Hip_y_m,Hip_z_m,...,RHandIndex_z_m[,forward_m_per_frame,sideways_m_per_frame,
// turn_rad_per_frame]`, then one row per frame (controls, features.h's, when the clip has them; an
// unseen marker of a take with gaps is three empty cells). flow/io/csv.h reads it back.
// Both writers are atomic (atomic_write.h) and throw flow::Error naming the path.
#pragma once
#include "flow/io/bvh.h"
#include "flow/motion/clip.h"

#include <string>
#include <vector>

namespace flow {

constexpr double kBvhExportScale = 100.0;  // metres to the file's centimetres

// The fitted hierarchy and motion (file units, cm); its world_positions / 100 are the markers.
// `name` only names errors (an empty or non-finite clip).
Bvh fit_clip_bvh(const Clip& clip, const std::string& name = "clip");
std::string format_bvh(const Bvh& bvh);  // BVH text of any hierarchy that parse_bvh accepts

// A take with gaps (Clip::unseen) has no honest BVH: every joint needs a rotation on every frame.
// Without fill_gaps it is refused (naming the gaps, and the formats that keep them: CSV, NPZ);
// with it the placeholders (gaps.h: straight lines between the seen frames) are fitted, and the
// caller says so. No comment goes into the file: Blender's and assimp's BVH readers refuse one.
struct BvhExportOptions {
  bool fill_gaps = false;
};
void write_clip_bvh(const std::string& path, const Clip& clip, const BvhExportOptions& options = BvhExportOptions());
// "12 gaps, 340 marker-frames, the longest 40 frames (LElbow)"; "" for a clip without gaps.
std::string gap_summary(const Clip& clip);
void write_clip_csv(const std::string& path, const Clip& clip);
std::string clip_csv_header(bool controls);  // the CSV's first line, without the newline

// The fit's pieces, shared with rig.h's retargeting.
// The rotation R minimizing sum_k |R from_k - to_k|^2 (Kabsch without centring).
Eigen::Matrix3d kabsch_rotation(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to);
// (z, x, y) in degrees with R = Rz(z) Rx(x) Ry(y): the values of "Zrotation Xrotation Yrotation".
Eigen::Vector3d euler_zxy_degrees(const Eigen::Matrix3d& r);
// The angle plus whole turns that lies nearest `previous`, so curves do not jump by 360.
double unwrap_degrees(double degrees, double previous);

}  // namespace flow
