#include "flow/exchange/retarget.h"

#include "flow/core/error.h"
#include "flow/exchange/resample.h"
#include "flow/io/atomic_write.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

namespace flow {
namespace {

constexpr double kCmuUnitsToMetres = 0.056444;

// Marker order as in skeleton.h; "" = synthesized.
JointMap make_map(const std::string& name, double scale, std::array<std::string, kMarkers> joints) {
  JointMap map;
  map.name = name;
  map.joints = std::move(joints);
  map.scale = scale;
  return map;
}

// flowstep's own BVH export (clip_export.h): one joint per marker, named like it, in centimetres.
std::array<std::string, kMarkers> marker_names() {
  std::array<std::string, kMarkers> names;
  for (int m = 0; m < kMarkers; ++m) names[m] = std::string(kMarkerNames[m]);
  return names;
}

const std::array<JointMap, 4>& builtin_maps() {
  static const std::array<JointMap, 4> maps = {
      make_map("bandai", 0.01,
               {"Hips",       "UpperLeg_L", "LowerLeg_L", "Foot_L",     "Toes_L",     "UpperLeg_R", "LowerLeg_R",
                "Foot_R",     "Toes_R",     "Spine",      "Chest",      "Neck",       "Head",       "UpperArm_L",
                "LowerArm_L", "Hand_L",     "",           "UpperArm_R", "LowerArm_R", "Hand_R",     ""}),
      make_map("cmu-motionbuilder", kCmuUnitsToMetres,
               {"Hips",         "LeftUpLeg", "LeftLeg",        "LeftFoot", "LeftToeBase",    "RightUpLeg",
                "RightLeg",     "RightFoot", "RightToeBase",   "Spine",    "Spine1",         "Neck1",
                "Head",         "LeftArm",   "LeftForeArm",    "LeftHand", "LeftHandIndex1", "RightArm",
                "RightForeArm", "RightHand", "RightHandIndex1"}),
      // The same 31-joint CMU hierarchy as above under the names of cgspeed's 3ds Max release.
      make_map("cmu-3dsmax", kCmuUnitsToMetres,
               {"Hips",       "LeftHip",   "LeftKnee", "LeftAnkle",     "LeftToe",    "RightHip",   "RightKnee",
                "RightAnkle", "RightToe",  "Chest",    "Chest2",        "Neck",       "Head",       "LeftShoulder",
                "LeftElbow",  "LeftWrist", "LFingers", "RightShoulder", "RightElbow", "RightWrist", "RFingers"}),
      make_map("flowstep", 0.01, marker_names()),
  };
  return maps;
}

bool is_hand_index(int marker) { return marker == LHandIndex || marker == RHandIndex; }

// The BVH joint of every mapped marker (-1 for the synthesized hand index); Error for a joint the
// file lacks.
std::array<int, kMarkers> mapped_joints(const Bvh& bvh, const JointMap& map) {
  std::array<int, kMarkers> joint_of{};
  for (int m = 0; m < kMarkers; ++m) {
    joint_of[m] = -1;
    if (map.joints[m].empty()) {
      if (!is_hand_index(m))
        throw file_error(bvh.path, 0, "joint map leaves marker " + std::string(kMarkerNames[m]) + " unmapped");
      continue;
    }
    const auto joint = find_joint(bvh, map.joints[m]);
    if (!joint)
      throw file_error(bvh.path, 0,
                       "no joint " + quote_input(map.joints[m]) + " (joint map " + quote_input(map.name) + ")");
    joint_of[m] = *joint;
  }
  return joint_of;
}

// File (x, y, z) to flowstep's Y up.
Eigen::Vector3d to_y_up(const Eigen::Vector3d& p, UpAxis up) {
  return up == UpAxis::Z ? Eigen::Vector3d(p.x(), p.z(), -p.y()) : p;
}

}  // namespace

const char* up_axis_name(UpAxis up) { return up == UpAxis::Y ? "y" : up == UpAxis::Z ? "z" : "auto"; }

std::optional<UpAxis> parse_up_axis(std::string_view name) {
  if (name == "y" || name == "Y") return UpAxis::Y;
  if (name == "z" || name == "Z") return UpAxis::Z;
  if (name == "auto") return UpAxis::Auto;
  return std::nullopt;
}

UpAxis detect_up_axis(const Bvh& bvh, const JointMap& map) {
  const std::array<int, kMarkers> joint_of = mapped_joints(bvh, map);
  // Head above the heels, summed over up to 16 frames spread over the clip (the rest pose alone can
  // be anything: some files put the figure's orientation in the root's first-frame rotation).
  Eigen::Vector3d up_sum = Eigen::Vector3d::Zero();
  LocalPose pose;
  Eigen::VectorXd world(3 * bvh.joints.size());
  const int samples = std::min(bvh.frames, 16);
  for (int k = 0; k < samples; ++k) {
    const int f = samples > 1 ? k * (bvh.frames - 1) / (samples - 1) : 0;
    local_pose(bvh, f, pose);
    forward_kinematics(bvh, pose, world);
    const Eigen::Vector3d heels = 0.5 * (world.segment<3>(3 * joint_of[LHeel]) + world.segment<3>(3 * joint_of[RHeel]));
    up_sum += world.segment<3>(3 * joint_of[Head]) - heels;
  }
  return std::abs(up_sum.z()) > std::abs(up_sum.y()) ? UpAxis::Z : UpAxis::Y;
}

JointMap builtin_joint_map(const std::string& name) {
  for (const JointMap& map : builtin_maps())
    if (map.name == name) return map;
  throw Error("unknown built-in joint map '" + name + "' (known: bandai, cmu-motionbuilder, cmu-3dsmax, flowstep)");
}

std::optional<JointMap> detect_joint_map(const Bvh& bvh) {
  for (const JointMap& map : builtin_maps()) {
    bool all = true;
    for (const std::string& joint : map.joints)
      if (!joint.empty() && !find_joint(bvh, joint)) {
        all = false;
        break;
      }
    if (all) return map;
  }
  return std::nullopt;
}

JointMap read_joint_map(const std::string& json_path) {
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(read_file(json_path));
  } catch (const nlohmann::json::exception& e) {
    throw file_error(json_path, 0, "not valid JSON: " + library_text(e.what()));
  }
  if (!json.is_object()) throw file_error(json_path, 0, "a joint map must be a JSON object");
  JointMap map;
  map.name = json_path;
  for (const auto& [key, value] : json.items()) {
    if (key == "up") {
      const auto up = value.is_string() ? parse_up_axis(value.get<std::string>()) : std::nullopt;
      if (!up) throw file_error(json_path, 0, "'up' must be \"y\", \"z\" or \"auto\"");
      map.up = *up;
      continue;
    }
    if (key == "scale" || key == "hand_index_extension_m") {
      if (!value.is_number()) throw file_error(json_path, 0, quote_input(key) + " must be a number");
      const double v = value.get<double>();
      if (key == "scale") {
        if (!(v > 0)) throw file_error(json_path, 0, "'scale' must be positive");
        map.scale = v;
      } else {
        map.hand_index_extension_m = v;
      }
      continue;
    }
    const auto marker = marker_index(key);
    if (!marker) throw file_error(json_path, 0, "unknown marker " + quote_input(key) + " (see flow/motion/skeleton.h)");
    if (!value.is_string()) throw file_error(json_path, 0, "marker " + quote_input(key) + " must map to a joint name");
    map.joints[*marker] = value.get<std::string>();
  }
  for (int m = 0; m < kMarkers; ++m)
    if (map.joints[m].empty() && !is_hand_index(m))
      throw file_error(json_path, 0, "marker '" + std::string(kMarkerNames[m]) + "' is not mapped");
  return map;
}

Clip retarget(const Bvh& bvh, const JointMap& map, double fps, UpAxis up) {
  const std::array<int, kMarkers> joint_of = mapped_joints(bvh, map);
  if (bvh.frames == 0) throw file_error(bvh.path, 0, "no frames");
  if (up == UpAxis::Auto) up = map.up;
  if (up == UpAxis::Auto) up = detect_up_axis(bvh, map);

  const double rate = fps > 0 ? fps : bvh.fps();
  const Eigen::MatrixXd world = resample_bvh_positions(bvh, rate);
  Clip clip;
  clip.fps = static_cast<float>(rate);
  clip.markers.resize(kPoseDim, world.cols());
  for (Eigen::Index t = 0; t < world.cols(); ++t) {
    for (int m = 0; m < kMarkers; ++m) {
      Eigen::Vector3d p;
      if (joint_of[m] >= 0) {
        p = to_y_up(world.block<3, 1>(3 * joint_of[m], t), up) * map.scale;
      } else {  // hand index: extend the forearm past the hand (markers m-1 = hand, m-2 = elbow)
        const Eigen::Vector3d hand = to_y_up(world.block<3, 1>(3 * joint_of[m - 1], t), up) * map.scale;
        const Eigen::Vector3d elbow = to_y_up(world.block<3, 1>(3 * joint_of[m - 2], t), up) * map.scale;
        const Eigen::Vector3d dir = hand - elbow;
        const double length = dir.norm();
        p = length > 1e-9 ? Eigen::Vector3d(hand + dir * (map.hand_index_extension_m / length)) : hand;
      }
      clip.markers.block<3, 1>(3 * m, t) = p.cast<float>();
    }
  }
  return clip;
}

}  // namespace flow
