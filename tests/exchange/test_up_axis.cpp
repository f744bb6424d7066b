// test_up_axis.cpp — a Z-up BVH as Blender's exporter writes it (Z up, 6 channels per joint) imports
// upright at its true speed and height; --up and the joint map's "up" key; import at the source rate
// keeps every frame.
#include "flow/core/error.h"
#include "flow/exchange/clip_export.h"
#include "flow/exchange/clip_io.h"
#include "flow/exchange/retarget.h"
#include "flow/io/bvh.h"
#include "flow/motion/features.h"
#include "tests/assimp_client.h"
#include "tests/test_data.h"

#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

namespace {

constexpr double kDegrees = 180.0 / M_PI;

// The same motion in a Z-up world, the way Blender writes it: every joint's offset and position
// turned by C = Rx(+90 deg) (Y up -> Z up), every local rotation conjugated (C R C^T), and each
// joint given 6 channels "Xposition Yposition Zposition Xrotation Yrotation Zrotation".
flow::Bvh blender_z_up(const flow::Bvh& bvh) {
  const Eigen::Matrix3d c = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  flow::Bvh out = bvh;
  out.channels = 0;
  for (flow::BvhJoint& joint : out.joints) {
    joint.offset = c * joint.offset;
    joint.first_channel = out.channels;
    if (joint.end_site) continue;
    joint.channels = {flow::BvhChannel::Xposition, flow::BvhChannel::Yposition, flow::BvhChannel::Zposition,
                      flow::BvhChannel::Xrotation, flow::BvhChannel::Yrotation, flow::BvhChannel::Zrotation};
    out.channels += 6;
  }
  out.motion.assign(size_t(out.frames) * out.channels, 0.0);
  flow::LocalPose pose;
  for (int f = 0; f < bvh.frames; ++f) {
    flow::local_pose(bvh, f, pose);
    double* values = out.motion.data() + size_t(f) * out.channels;
    for (size_t j = 0; j < out.joints.size(); ++j) {
      if (out.joints[j].end_site) continue;
      const Eigen::Vector3d position = c * pose.translation[j];
      const Eigen::Matrix3d rotation = c * pose.rotation[j].toRotationMatrix() * c.transpose();
      const Eigen::Vector3d euler = rotation.eulerAngles(0, 1, 2) * kDegrees;  // R = Rx Ry Rz, as the channels say
      double* v = values + out.joints[j].first_channel;
      for (int k = 0; k < 3; ++k) v[k] = position[k], v[3 + k] = euler[k];
    }
  }
  return out;
}

std::string write_bvh(const std::string& name, const flow::Bvh& bvh) {
  const std::string path = testdata::temp_dir() + "/" + name;
  std::ofstream(path) << flow::format_bvh(bvh);
  return path;
}

// Mean horizontal root speed, m/s: the controls' forward and sideways steps (features.h).
double root_speed(const flow::Clip& clip) {
  const flow::Features f = flow::to_features(clip);
  return f.controls.topRows(2).colwise().norm().mean() * f.fps;
}

double head_height(const flow::Clip& clip) { return clip.markers.row(3 * flow::Head + 1).mean(); }

}  // namespace

TEST_CASE("up axis: a Blender-style Z-up BVH imports upright at its true speed and height", "[up_axis][data]") {
  REQUIRE_SHARED_DATA();
  const std::string source = testdata::bandai_clip("dataset-2_walk_normal_001");
  const flow::Clip truth = flow::load_clip(source);
  const std::string path = write_bvh("blender_z_up.bvh", blender_z_up(flow::read_bvh(source)));
  testassimp::check_bvh(path);

  flow::LoadNotes notes;
  const flow::Clip clip = flow::load_clip(path, {}, &notes);
  CHECK(notes.up == "z");
  CHECK(notes.warnings.empty());
  REQUIRE(clip.frames() == truth.frames());
  CHECK((clip.markers - truth.markers).cwiseAbs().maxCoeff() < 1e-3f);  // the file's 6 decimals, in cm
  INFO("speed " << root_speed(clip) << " m/s, head at " << head_height(clip) << " m");
  CHECK(root_speed(clip) == Approx(root_speed(truth)).epsilon(1e-3));
  CHECK(head_height(clip) == Approx(head_height(truth)).margin(1e-3));
  CHECK(head_height(clip) > 1.3);

  // Forced to Y up it lies on its side, and says so.
  flow::LoadOptions as_y;
  as_y.up = flow::UpAxis::Y;
  flow::LoadNotes lying;
  const flow::Clip side = flow::load_clip(path, as_y, &lying);
  CHECK(head_height(side) < 0.6 * head_height(truth));
  REQUIRE(lying.warnings.size() == 1);
  CHECK_THAT(lying.warnings[0], Catch::Contains("blender_z_up.bvh: warning: the figure is not upright"));
  CHECK_THAT(lying.warnings[0], Catch::Contains("--up"));
  // The original stays Y up under detection.
  flow::LoadNotes original;
  flow::load_clip(source, {}, &original);
  CHECK(original.up == "y");
  CHECK(original.warnings.empty());
}

TEST_CASE("up axis: a joint map may name the up axis; anything else is refused", "[up_axis][retarget]") {
  const std::string dir = testdata::temp_dir();
  const flow::JointMap bandai = flow::builtin_joint_map("bandai");
  nlohmann::json json;
  for (int m = 0; m < flow::kMarkers; ++m)
    if (!bandai.joints[m].empty()) json[std::string(flow::kMarkerNames[m])] = bandai.joints[m];
  json["scale"] = 0.01;
  json["up"] = "z";
  std::ofstream(dir + "/z.json") << json.dump();
  CHECK(flow::read_joint_map(dir + "/z.json").up == flow::UpAxis::Z);
  json["up"] = "x";
  std::ofstream(dir + "/x.json") << json.dump();
  CHECK_THROWS_WITH(flow::read_joint_map(dir + "/x.json"),
                    Catch::Contains("x.json: 'up' must be \"y\", \"z\" or \"auto\""));
  CHECK(flow::parse_up_axis("z") == flow::UpAxis::Z);
  CHECK_FALSE(flow::parse_up_axis("up"));
}

TEST_CASE("import at the source rate keeps every frame", "[up_axis][resample][data]") {
  REQUIRE_SHARED_DATA();
  // "Frame Time: 0.0333333" is 30.0003 fps; at --fps 30 no frame may be lost to rounding.
  for (const char* name : {"dataset-2_walk_normal_001", "dataset-2_run_active_001"}) {
    const flow::Bvh bvh = flow::read_bvh(testdata::bandai_clip(name));
    flow::LoadOptions at30;
    at30.fps = 30;
    const flow::Clip clip = flow::load_clip(testdata::bandai_clip(name), at30);
    INFO(name << ": " << bvh.frames << " frames in the file");
    CHECK(clip.frames() == bvh.frames);
    // The last frame is the file's last frame.
    flow::LoadOptions native;
    native.fps = 0;
    const flow::Clip own = flow::load_clip(testdata::bandai_clip(name), native);
    CHECK((clip.markers.col(clip.frames() - 1) - own.markers.col(own.frames() - 1)).cwiseAbs().maxCoeff() < 1e-3f);
  }
}
