// rig.cpp — see rig.h.
#include "flow/exchange/rig.h"

#include "flow/core/error.h"
#include "flow/exchange/clip_export.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <vector>

namespace flow {
namespace {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// File axes to Y up and back (retarget.h: Z up is read as (x, y, z) -> (x, z, -y)).
Mat3 axes_to_y_up(UpAxis up) {
  Mat3 c = Mat3::Identity();
  if (up == UpAxis::Z) c << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  return c;
}

struct RigTree {
  std::vector<std::vector<int>> children;
  std::vector<int> marker;              // the marker a joint is mapped to, or -1
  std::vector<std::vector<int>> below;  // per joint and child: the mapped joint nearest below through that child, or -1
};

int first_mapped_below(const RigTree& tree, int joint) {
  if (tree.marker[size_t(joint)] >= 0) return joint;
  for (int c : tree.children[size_t(joint)]) {
    const int found = first_mapped_below(tree, c);
    if (found >= 0) return found;
  }
  return -1;
}

RigTree rig_tree(const Bvh& rig, const JointMap& map) {
  RigTree tree;
  const size_t n = rig.joints.size();
  tree.children.resize(n);
  tree.marker.assign(n, -1);
  for (size_t j = 0; j < n; ++j)
    if (rig.joints[j].parent >= 0) tree.children[size_t(rig.joints[j].parent)].push_back(int(j));
  for (int m = 0; m < kMarkers; ++m) {
    if (map.joints[size_t(m)].empty()) continue;
    const auto j = find_joint(rig, map.joints[size_t(m)]);
    if (!j) throw file_error(rig.path, 0, "no joint '" + map.joints[size_t(m)] + "' (joint map " + map.name + ")");
    tree.marker[size_t(*j)] = m;
  }
  tree.below.resize(n);
  for (size_t j = 0; j < n; ++j)
    for (int c : tree.children[j]) tree.below[j].push_back(first_mapped_below(tree, c));
  return tree;
}

// The rig's length from `from` down to `to` along its hierarchy (metres), or 0 when `to` is not below.
double chain_length(const Bvh& rig, int from, int to, double scale) {
  double length = 0;
  for (int j = to; j != from; j = rig.joints[size_t(j)].parent) {
    if (j < 0) return 0;
    length += rig.joints[size_t(j)].offset.norm() * scale;
  }
  return length;
}

double take_leg(const Clip& take) {
  double sum = 0;
  for (int t = 0; t < take.frames(); ++t)
    for (const auto& chain :
         {std::array<int, 3>{LHipJoint, LKnee, LHeel}, std::array<int, 3>{RHipJoint, RKnee, RHeel}}) {
      Vec3 previous = marker_at(take.markers, t, Hip).cast<double>();
      for (int m : chain) {
        const Vec3 p = marker_at(take.markers, t, m).cast<double>();
        sum += (p - previous).norm();
        previous = p;
      }
    }
  return sum / (2.0 * std::max(1, take.frames()));
}

}  // namespace

JointMap rig_joint_map(const Bvh& rig, const std::string& joint_map) {
  if (!joint_map.empty()) return read_joint_map(joint_map);
  const std::optional<JointMap> map = detect_joint_map(rig);
  if (!map)
    throw file_error(rig.path, 0,
                     "no built-in joint map fits this rig's joint names; give one with --rig-joint-map "
                     "(assets/joint_maps/ has an example)");
  return *map;
}

Bvh retarget_onto_rig(const Clip& take, const Bvh& rig, const JointMap& map, UpAxis up, RigReport* report) {
  if (take.frames() < 1 || !take.markers.allFinite()) throw Error("the take is empty or not finite");
  if (rig.joints.empty()) throw file_error(rig.path, 0, "the rig has no joints");
  const RigTree tree = rig_tree(rig, map);
  if (up == UpAxis::Auto)
    up = map.up != UpAxis::Auto ? map.up : (rig.frames > 0 ? detect_up_axis(rig, map) : UpAxis::Y);
  const Mat3 c = axes_to_y_up(up);
  const size_t n = rig.joints.size();
  const int root = *find_joint(rig, map.joints[Hip]);
  // Joints above the hip (a ground-level root, as Bandai's files have) stay at rest; the hip moves.
  std::vector<bool> above_hip(rig.joints.size(), false);
  for (int a = rig.joints[size_t(root)].parent; a >= 0; a = rig.joints[size_t(a)].parent) above_hip[size_t(a)] = true;

  // The rig's offsets Y up, in metres.
  std::vector<Vec3> offset(n);
  for (size_t j = 0; j < n; ++j) offset[j] = c * rig.joints[j].offset * map.scale;
  const double rig_leg = 0.5 * (chain_length(rig, root, *find_joint(rig, map.joints[LHeel]), map.scale) +
                                chain_length(rig, root, *find_joint(rig, map.joints[RHeel]), map.scale));
  const double leg = take_leg(take);
  if (!(rig_leg > 1e-6 && leg > 1e-6)) throw file_error(rig.path, 0, "the rig's or the take's legs have no length");
  const double s = rig_leg / leg;
  std::vector<int> feet;
  for (int m : {LHeel, LToe, RHeel, RToe})
    if (!map.joints[size_t(m)].empty()) feet.push_back(*find_joint(rig, map.joints[size_t(m)]));

  Bvh out;
  out.path = rig.path;
  out.frames = take.frames();
  out.frame_time = 1.0 / take.fps;
  using C = BvhChannel;
  for (size_t j = 0; j < n; ++j) {
    BvhJoint joint = rig.joints[j];
    joint.channels.clear();
    if (!joint.end_site)
      joint.channels = j == size_t(root) ? std::vector<C>{C::Xposition, C::Yposition, C::Zposition,
                                                          C::Zrotation, C::Xrotation, C::Yrotation}
                                         : std::vector<C>{C::Zrotation, C::Xrotation, C::Yrotation};
    joint.first_channel = out.channels;
    out.channels += int(joint.channels.size());
    out.joints.push_back(std::move(joint));
  }
  out.motion.assign(size_t(out.frames) * size_t(out.channels), 0.0);

  std::vector<Mat3> global(n);
  std::vector<Vec3> placed(n);
  std::vector<Vec3> from, to;
  for (int t = 0; t < out.frames; ++t) {
    const Vec3 hip = marker_at(take.markers, t, Hip).cast<double>();
    auto target = [&](int joint) {
      return Vec3(placed[size_t(root)] +
                  s * (marker_at(take.markers, t, tree.marker[size_t(joint)]).cast<double>() - hip));
    };
    for (size_t j = 0; j < n; ++j) {
      const int p = rig.joints[j].parent;
      const Mat3 parent = p < 0 ? Mat3::Identity() : global[size_t(p)];
      if (above_hip[j]) {
        global[j] = Mat3::Identity();
        placed[j] = p < 0 ? offset[j] : Vec3(placed[size_t(p)] + offset[j]);
        continue;
      }
      placed[j] = j == size_t(root) ? Vec3(s * hip) : Vec3(placed[size_t(p)] + parent * offset[j]);
      from.clear();
      to.clear();
      const std::vector<int>& kids = tree.children[j];
      for (size_t k = 0; k < kids.size(); ++k) {
        const int d = tree.below[j][k];
        if (d < 0 || offset[size_t(kids[k])].norm() < 1e-9) continue;
        const Vec3 aim = target(d) - placed[j];
        if (aim.norm() < 1e-9) continue;
        from.push_back(offset[size_t(kids[k])].normalized());
        to.push_back(aim.normalized());
      }
      if (from.size() > 1)
        global[j] = kabsch_rotation(from, to);
      else if (from.size() == 1)
        global[j] = parent * Eigen::Quaterniond::FromTwoVectors(from[0], parent.transpose() * to[0]).toRotationMatrix();
      else
        global[j] = parent;
    }
    // Feet on the floor: the rig's lowest foot as high as the take's lowest foot marker, scaled.
    double take_low = 1e30, rig_low = 1e30;
    for (int m : {LHeel, LToe, RHeel, RToe}) take_low = std::min(take_low, double(take.markers(3 * m + 1, t)));
    for (int f : feet) rig_low = std::min(rig_low, placed[size_t(f)].y());
    const double lift = feet.empty() ? 0.0 : s * take_low - rig_low;

    double* row = out.motion.data() + size_t(t) * size_t(out.channels);
    const double* previous = t > 0 ? row - out.channels : nullptr;
    for (size_t j = 0; j < n; ++j) {
      if (out.joints[j].end_site) continue;
      int column = out.joints[j].first_channel;
      if (j == size_t(root)) {
        const int p = rig.joints[j].parent;  // above the hip nothing turns: its frame is the file's
        const Vec3 from_parent = placed[j] + Vec3(0, lift, 0) - (p < 0 ? Vec3::Zero() : placed[size_t(p)]);
        const Vec3 position = c.transpose() * from_parent / map.scale;
        for (int k = 0; k < 3; ++k) row[column++] = position[k];
      }
      const int p = rig.joints[j].parent;
      const Mat3 local_y_up = (p < 0 ? Mat3::Identity() : global[size_t(p)]).transpose() * global[j];
      const Vec3 angles = euler_zxy_degrees(c.transpose() * local_y_up * c);
      for (int k = 0; k < 3; ++k, ++column)
        row[column] = previous ? unwrap_degrees(angles[k], previous[column]) : angles[k];
    }
  }
  if (report) {
    report->map = map.name;
    report->scale = s;
    report->up = up;
  }
  return out;
}

}  // namespace flow
