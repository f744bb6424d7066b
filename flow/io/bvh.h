// bvh.h — Biovision hierarchy files: parsing, local poses and forward kinematics (double precision).
//
// Any channel order per joint, position channels on any joint, End Sites (kept as channel-less joints
// named "<parent>_End"). Position channels REPLACE the matching OFFSET component (the Bandai Namco
// files give every joint 6 channels whose positions repeat the offsets; adding them would double
// every bone). Rotations compose in the listed order: R = R(c1) * R(c2) * R(c3), angles in degrees.
// Malformed input throws flow::Error "file:line: problem"; sizes are checked against the bytes
// actually present before anything is allocated.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace flow {

enum class BvhChannel : int8_t { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

struct BvhJoint {
  std::string name;
  int parent = -1;  // index into Bvh::joints; -1 for a root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::vector<BvhChannel> channels;
  int first_channel = 0;  // column of channels[0] within a frame
  bool end_site = false;
};

struct Bvh {
  std::string path;
  std::vector<BvhJoint> joints;  // parents come before their children
  int channels = 0;              // values per frame
  int frames = 0;
  double frame_time = 0;       // seconds
  std::vector<double> motion;  // frames x channels, row-major
  double fps() const { return 1.0 / frame_time; }
  const double* frame(int f) const { return motion.data() + static_cast<size_t>(f) * channels; }
};

Bvh parse_bvh(std::string_view text, const std::string& path);  // path only names errors
Bvh read_bvh(const std::string& path);
std::optional<int> find_joint(const Bvh& bvh, std::string_view name);

// Each joint's transform relative to its parent at one frame.
struct LocalPose {
  std::vector<Eigen::Quaterniond> rotation;
  std::vector<Eigen::Vector3d> translation;
};

void local_pose(const Bvh& bvh, int frame, LocalPose& out);
// World positions of every joint, joint-major (joint j at [3j, 3j+3)), in the file's units.
void forward_kinematics(const Bvh& bvh, const LocalPose& pose, Eigen::Ref<Eigen::VectorXd> world);
Eigen::MatrixXd world_positions(const Bvh& bvh);  // 3J x frames, at the file's own rate

}  // namespace flow
