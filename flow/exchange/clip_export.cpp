// clip_export.cpp — fitting joint rotations to markers, and writing BVH and CSV.
//   checks · Kabsch · rest pose · fitting a frame · Euler angles · fit_clip_bvh · BVH text · writers
#include "flow/exchange/clip_export.h"

#include "flow/exchange/gaps.h"

#include "flow/core/error.h"
#include "flow/io/atomic_write.h"

#include <Eigen/SVD>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

namespace flow {
namespace {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
constexpr double kTiny = 1e-9;  // metres: a shorter vector has no direction

// The BVH's joints: one per marker on skeleton.h's tree, plus a clavicle at the Neck before each
// shoulder. A joint's rotation fixes all its bones relative to each other, and the Neck's three do
// not move together (the head turns, the shoulders shrug): a Neck fitted to all three by least
// squares left up to 11 mm errors on Bandai's "active" walks. With the clavicles each bone gets its
// own rotation, and only Hip (a rigid pelvis) is a least-squares fit.
struct JointDef {
  std::string name;
  int marker = 0;   // the marker it sits on
  int parent = -1;  // joint index
};
constexpr int kJoints = kMarkers + 2;
using Joints = std::array<JointDef, kJoints>;

// In depth-first order (skeleton.h's marker order is), as a BVH file lists them.
const Joints& joint_table() {
  static const Joints table = [] {
    Joints t;
    std::array<int, kMarkers> joint_of{};
    int n = 0;
    for (int m = 0; m < kMarkers; ++m) {
      int parent = m == Hip ? -1 : joint_of[kParents[m]];
      if (m == LShoulder || m == RShoulder) {
        t[n] = {m == LShoulder ? "LClavicle" : "RClavicle", Neck, parent};
        parent = n++;
      }
      t[n] = {std::string(kMarkerNames[m]), m, parent};
      joint_of[m] = n++;
    }
    return t;
  }();
  return table;
}

using Children = std::array<std::vector<int>, kJoints>;

Children children_of(const Joints& joints) {
  Children children;
  for (int j = 1; j < kJoints; ++j) children[joints[j].parent].push_back(j);
  return children;
}

Vec3 observed(const Clip& clip, int t, int m) { return marker_at(clip.markers, t, m).cast<double>(); }

// ---------------------------------------------------------------- checks
void check_clip(const Clip& clip, const std::string& name) {
  if (clip.frames() < 1 || clip.markers.rows() != kPoseDim)
    throw file_error(name, 0, "refusing to export an empty clip");
  if (!clip.markers.allFinite()) throw file_error(name, 0, "markers contain NaN or infinity");
  if (!(std::isfinite(clip.fps) && clip.fps > 0)) throw file_error(name, 0, "the clip's fps must be positive");
}

bool has_controls(const Clip& clip) {
  return clip.controls.rows() == kControlDim && clip.controls.cols() == clip.frames();
}

// ---------------------------------------------------------------- Kabsch
// Bones turn about their joint: kabsch_rotation (clip_export.h) without centring.
Mat3 kabsch(const std::vector<Vec3>& from, const std::vector<Vec3>& to) {
  Mat3 h = Mat3::Zero();
  for (size_t k = 0; k < from.size(); ++k) h += from[k] * to[k].transpose();
  const Eigen::JacobiSVD<Mat3> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 d = Mat3::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixV() * d * svd.matrixU().transpose();
}

// ---------------------------------------------------------------- rest pose
// Columns: the character's left, up and forward in world space at frame t (as features.h: facing is
// perpendicular to the hip and shoulder lines).
Mat3 body_frame(const Clip& clip, int t) {
  Vec3 left = observed(clip, t, LHipJoint) - observed(clip, t, RHipJoint) + observed(clip, t, LShoulder) -
              observed(clip, t, RShoulder);
  left.y() = 0;
  left = left.norm() > kTiny ? Vec3(left.normalized()) : Vec3::UnitX();
  Mat3 frame;
  frame << left, Vec3::UnitY(), left.cross(Vec3::UnitY());
  return frame;
}

// The T-pose direction (x left, y up, z forward) of the bone that ends at marker m; zero for the bones
// that keep their mean direction: those under Hip and Neck (their spread is the body's build) and the feet.
Vec3 tpose_direction(int m) {
  switch (m) {
    case Spine:
    case Neck:
      return Vec3::UnitY();
    case LKnee:
    case LHeel:
    case RKnee:
    case RHeel:
      return -Vec3::UnitY();
    case LElbow:
    case LHand:
    case LHandIndex:
      return Vec3::UnitX();
    case RElbow:
    case RHand:
    case RHandIndex:
      return -Vec3::UnitX();
    default:
      return Vec3::Zero();
  }
}

// Each joint's offset from its parent (metres, in the parent's rest frame = world): the mean length of
// the bone between their markers along its rest direction; zero for the clavicles, which sit on the Neck.
// The bones of a joint that carries several (Hip) must keep their true angles to each other, which
// averaging directions does not give: they are averaged after aligning each frame's set to the mean
// direction's (one Procrustes step), which reproduces a rigid pelvis exactly.
std::array<Vec3, kJoints> rest_offsets(const Clip& clip, const Joints& joints, const Children& children) {
  std::array<double, kMarkers> length{};
  std::array<Vec3, kMarkers> mean_direction;
  mean_direction.fill(Vec3::Zero());
  for (int t = 0; t < clip.frames(); ++t) {
    const Mat3 body = body_frame(clip, t);
    for (int m = 1; m < kMarkers; ++m) {
      const Vec3 bone = observed(clip, t, m) - observed(clip, t, kParents[m]);
      length[m] += bone.norm() / clip.frames();
      if (bone.norm() > kTiny) mean_direction[m] += body.transpose() * bone.normalized();
    }
  }
  std::array<Vec3, kJoints> offset;
  for (int j = 0; j < kJoints; ++j) {
    const int m = joints[j].marker;
    offset[j] = Vec3::Zero();
    if (j == 0 || joints[joints[j].parent].marker == m) continue;
    Vec3 direction = tpose_direction(m);
    if (direction.isZero())
      direction = mean_direction[m].norm() > kTiny ? mean_direction[m].normalized() : Vec3::UnitY();
    offset[j] = length[m] * direction;
  }
  for (int j = 0; j < kJoints; ++j) {
    std::vector<int> bones;
    for (int c : children[j])
      if (!offset[c].isZero()) bones.push_back(c);
    if (bones.size() < 2) continue;
    std::vector<Vec3> from, to(bones.size()), sum(bones.size(), Vec3::Zero());
    for (int c : bones) from.push_back(offset[c]);
    for (int t = 0; t < clip.frames(); ++t) {
      for (size_t k = 0; k < bones.size(); ++k)
        to[k] = observed(clip, t, joints[bones[k]].marker) - observed(clip, t, joints[j].marker);
      const Mat3 align = kabsch(from, to).transpose();
      for (size_t k = 0; k < bones.size(); ++k) sum[k] += align * to[k];
    }
    for (size_t k = 0; k < bones.size(); ++k)
      if (sum[k].norm() > kTiny) offset[bones[k]] = sum[k].normalized() * from[k].norm();
  }
  return offset;
}

// ---------------------------------------------------------------- fitting a frame
// Local rotation (relative to the parent) of every joint at frame t. Each joint is placed where its
// parent's rotation puts it, and aimed from there at the observed markers of its children, so errors
// do not add up along a chain.
void fit_frame(const Clip& clip, int t, const Joints& joints, const Children& children,
               const std::array<Vec3, kJoints>& offset, std::array<Mat3, kJoints>& local) {
  std::array<Mat3, kJoints> global;
  std::array<Vec3, kJoints> placed;
  std::vector<Vec3> from, to;
  for (int j = 0; j < kJoints; ++j) {
    const int p = joints[j].parent;
    const Mat3 parent = p < 0 ? Mat3::Identity() : global[p];
    placed[j] = p < 0 ? observed(clip, t, joints[j].marker) : Vec3(placed[p] + parent * offset[j]);
    from.clear();
    to.clear();
    for (int c : children[j]) {
      const Vec3 target = observed(clip, t, joints[c].marker) - placed[j];
      if (offset[c].norm() > kTiny && target.norm() > kTiny) {  // bones of no length point nowhere
        from.push_back(offset[c]);
        to.push_back(target);
      }
    }
    if (from.size() > 1)  // Hip: the one rotation that best explains all its bones
      global[j] = kabsch(from, to);
    else if (from.size() == 1)  // the shortest swing from the parent's frame: no twist of its own
      global[j] = parent * Eigen::Quaterniond::FromTwoVectors(from[0], parent.transpose() * to[0]).toRotationMatrix();
    else
      global[j] = parent;
    local[j] = parent.transpose() * global[j];
  }
}

// ---------------------------------------------------------------- Euler angles
// euler_zxy_degrees and unwrap_degrees (clip_export.h).
Vec3 euler_zxy(const Mat3& r) {
  const double sx = std::clamp(r(2, 1), -1.0, 1.0);
  const double x = std::asin(sx);
  double z = 0, y = 0;
  if (std::abs(sx) < 1.0 - 1e-12) {
    z = std::atan2(-r(0, 1), r(1, 1));
    y = std::atan2(-r(2, 0), r(2, 2));
  } else {  // gimbal lock: only z + y (or z - y) is defined; put it all in z
    z = std::atan2(r(1, 0), r(0, 0));
  }
  return Vec3(z, x, y) * kRadToDeg;
}

// The angle plus whole turns that lies nearest the previous frame's, so curves do not jump by 360.
double unwrap(double degrees, double previous) { return degrees + 360.0 * std::round((previous - degrees) / 360.0); }

}  // namespace

Eigen::Matrix3d kabsch_rotation(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to) {
  return kabsch(from, to);
}
Eigen::Vector3d euler_zxy_degrees(const Eigen::Matrix3d& r) { return euler_zxy(r); }
double unwrap_degrees(double degrees, double previous) { return unwrap(degrees, previous); }

// ---------------------------------------------------------------- fit_clip_bvh
Bvh fit_clip_bvh(const Clip& clip, const std::string& name) {
  check_clip(clip, name);
  const Joints& joints = joint_table();
  const Children children = children_of(joints);
  const std::array<Vec3, kJoints> offset = rest_offsets(clip, joints, children);
  using C = BvhChannel;

  Bvh bvh;
  bvh.path = name;
  bvh.frames = clip.frames();
  bvh.frame_time = 1.0 / clip.fps;
  // Each leaf's End Site goes right after it, which keeps the joints in file order, as parse_bvh numbers them.
  std::array<int, kJoints> bvh_index{};
  for (int j = 0; j < kJoints; ++j) {
    BvhJoint joint;
    joint.name = joints[j].name;
    joint.parent = j == 0 ? -1 : bvh_index[joints[j].parent];
    joint.offset = offset[j] * kBvhExportScale;
    joint.channels =
        j == 0 ? std::vector<C>{C::Xposition, C::Yposition, C::Zposition, C::Zrotation, C::Xrotation, C::Yrotation}
               : std::vector<C>{C::Zrotation, C::Xrotation, C::Yrotation};
    joint.first_channel = bvh.channels;
    bvh.channels += static_cast<int>(joint.channels.size());
    bvh_index[j] = static_cast<int>(bvh.joints.size());
    bvh.joints.push_back(std::move(joint));
    if (children[j].empty()) {
      BvhJoint end;
      end.name = joints[j].name + "_End";
      end.parent = bvh_index[j];
      end.first_channel = bvh.channels;
      end.end_site = true;
      bvh.joints.push_back(std::move(end));
    }
  }

  bvh.motion.resize(static_cast<size_t>(bvh.frames) * bvh.channels);
  std::array<Mat3, kJoints> local;
  for (int t = 0; t < bvh.frames; ++t) {
    fit_frame(clip, t, joints, children, offset, local);
    double* row = bvh.motion.data() + static_cast<size_t>(t) * bvh.channels;
    const double* previous = t > 0 ? row - bvh.channels : nullptr;
    for (int j = 0; j < kJoints; ++j) {
      int column = bvh.joints[bvh_index[j]].first_channel;
      if (j == 0)
        for (int k = 0; k < 3; ++k) row[column++] = observed(clip, t, Hip)[k] * kBvhExportScale;
      const Vec3 angles = euler_zxy(local[j]);
      for (int k = 0; k < 3; ++k, ++column) row[column] = previous ? unwrap(angles[k], previous[column]) : angles[k];
    }
  }
  return bvh;
}

// ---------------------------------------------------------------- BVH text
std::string format_bvh(const Bvh& bvh) {
  constexpr const char* kChannelNames[] = {"Xposition", "Yposition", "Zposition",
                                           "Xrotation", "Yrotation", "Zrotation"};
  std::vector<std::vector<int>> children(bvh.joints.size());
  for (size_t j = 0; j < bvh.joints.size(); ++j)
    if (bvh.joints[j].parent >= 0) children[bvh.joints[j].parent].push_back(static_cast<int>(j));

  std::string out = "HIERARCHY\n";
  std::vector<int> written;  // joints in file order: the order of the channel values in each frame
  char number[64];
  auto write_joint = [&](auto& self, int j, int depth) -> void {
    const BvhJoint& joint = bvh.joints[j];
    const std::string indent(2 * depth, ' ');
    out += indent + (joint.end_site ? "End Site" : (joint.parent < 0 ? "ROOT " : "JOINT ") + joint.name) + "\n";
    out += indent + "{\n";
    const Eigen::Vector3d offset = joint.offset + Eigen::Vector3d::Zero();  // + 0 turns -0 into 0
    std::snprintf(number, sizeof number, "%.6f %.6f %.6f", offset.x(), offset.y(), offset.z());
    out += indent + "  OFFSET " + number + "\n";
    if (!joint.end_site) {
      out += indent + "  CHANNELS " + std::to_string(joint.channels.size());
      for (BvhChannel c : joint.channels) out += std::string(" ") + kChannelNames[static_cast<int>(c)];
      out += "\n";
    }
    written.push_back(j);
    for (int c : children[j]) self(self, c, depth + 1);
    out += indent + "}\n";
  };
  for (size_t j = 0; j < bvh.joints.size(); ++j)
    if (bvh.joints[j].parent < 0) write_joint(write_joint, static_cast<int>(j), 0);

  std::snprintf(number, sizeof number, "%.9g", bvh.frame_time);
  out += "MOTION\nFrames: " + std::to_string(bvh.frames) + "\nFrame Time: " + number + "\n";
  for (int f = 0; f < bvh.frames; ++f) {
    const double* values = bvh.frame(f);
    bool first = true;
    for (int j : written)
      for (size_t c = 0; c < bvh.joints[j].channels.size(); ++c) {
        std::snprintf(number, sizeof number, first ? "%.6f" : " %.6f", values[bvh.joints[j].first_channel + c]);
        out += number;
        first = false;
      }
    out += "\n";
  }
  return out;
}

// ---------------------------------------------------------------- writers
std::string gap_summary(const Clip& clip) {
  if (!clip.has_gaps()) return "";
  const GapStats g = gap_stats(clip);
  return std::to_string(g.gaps) + " gaps, " + std::to_string(g.unseen_values) + " marker-frames, the longest " +
         std::to_string(g.longest_frames) + " frames (" + std::string(kMarkerNames[size_t(g.longest_marker)]) + ")";
}

void write_clip_bvh(const std::string& path, const Clip& clip, const BvhExportOptions& options) {
  if (clip.has_gaps() && !options.fill_gaps)
    throw file_error(path, 0,
                     "the clip has gaps (" + gap_summary(clip) +
                         ") and BVH cannot leave a joint out; export .csv or .npz to keep them as gaps, "
                         "or --fill to write straight lines between the seen frames");
  const std::string text = format_bvh(fit_clip_bvh(clip, path));
  write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

std::string clip_csv_header(bool controls) {
  std::string header = "frame,time_s";
  for (std::string_view name : kMarkerNames)
    for (const char* axis : {"_x_m", "_y_m", "_z_m"}) header += ',' + std::string(name) + axis;
  if (controls) header += ",forward_m_per_frame,sideways_m_per_frame,turn_rad_per_frame";
  return header;
}

void write_clip_csv(const std::string& path, const Clip& clip) {
  check_clip(clip, path);
  const bool controls = has_controls(clip);
  write_file_atomically(path, [&](std::ostream& out) {
    out << clip_csv_header(controls) << '\n';
    char number[32];
    for (int t = 0; t < clip.frames(); ++t) {
      std::snprintf(number, sizeof number, "%d,%.6f", t, t / static_cast<double>(clip.fps));
      out << number;
      // %.9g: every float comes back bit for bit.
      auto put = [&](float value) {
        std::snprintf(number, sizeof number, ",%.9g", value);
        out << number;
      };
      const bool gaps = t < static_cast<int>(clip.unseen.size());
      for (int r = 0; r < kPoseDim; ++r) {
        if (gaps && clip.unseen[t][r / 3])
          out << ',';  // not seen: an empty cell, as mocap tools write it
        else
          put(clip.markers(r, t));
      }
      if (controls)
        for (int r = 0; r < kControlDim; ++r) put(clip.controls(r, t));
      out << '\n';
    }
  });
}

}  // namespace flow
