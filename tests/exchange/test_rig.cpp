// test_rig.cpp — a take onto the user's own skeleton (flow/exchange/rig.h): a rig of another build
// (20 % taller, CMU's joint names and units, a clavicle the map does not name) keeps its bone lengths
// within 1 mm on every frame, its feet on the floor, and moves as the take does.
#include "flow/exchange/clip_export.h"
#include "flow/exchange/clip_io.h"
#include "flow/exchange/gltf_export.h"
#include "flow/exchange/rig.h"
#include "flow/motion/synthetic_walk.h"
#include "tests/cli_run.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <map>

namespace {

constexpr double kCmu = 0.056444;  // CMU units to metres

// flowstep's fitted skeleton of a walk, renamed to CMU's MotionBuilder joints, 1.2 x as tall, in CMU
// units, with rest clavicles of some length (they are unmapped joints the retarget must turn too).
flow::Bvh cmu_like_rig() {
  flow::WalkOptions o;
  o.seconds = 1.0f;
  flow::Bvh rig = flow::fit_clip_bvh(flow::synthetic_walk(o).clip);
  const std::map<std::string, std::string> names = {{"Hip", "Hips"},
                                                    {"LHipJoint", "LeftUpLeg"},
                                                    {"LKnee", "LeftLeg"},
                                                    {"LHeel", "LeftFoot"},
                                                    {"LToe", "LeftToeBase"},
                                                    {"RHipJoint", "RightUpLeg"},
                                                    {"RKnee", "RightLeg"},
                                                    {"RHeel", "RightFoot"},
                                                    {"RToe", "RightToeBase"},
                                                    {"LowerBack", "Spine"},
                                                    {"Spine", "Spine1"},
                                                    {"Neck", "Neck1"},
                                                    {"Head", "Head"},
                                                    {"LShoulder", "LeftArm"},
                                                    {"LElbow", "LeftForeArm"},
                                                    {"LHand", "LeftHand"},
                                                    {"LHandIndex", "LeftHandIndex1"},
                                                    {"RShoulder", "RightArm"},
                                                    {"RElbow", "RightForeArm"},
                                                    {"RHand", "RightHand"},
                                                    {"RHandIndex", "RightHandIndex1"},
                                                    {"LClavicle", "LeftShoulder"},
                                                    {"RClavicle", "RightShoulder"}};
  for (flow::BvhJoint& j : rig.joints) {
    const auto found = names.find(j.name);
    if (found != names.end()) j.name = found->second;
    j.offset *= 1.2 * 0.01 / kCmu;
    if (j.name == "LeftShoulder") j.offset = Eigen::Vector3d(2.0, 0.5, 0.0);
    if (j.name == "RightShoulder") j.offset = Eigen::Vector3d(-2.0, 0.5, 0.0);
  }
  return rig;
}

// The same rig under a ground-level root joint, as Bandai's files have one above the hips.
flow::Bvh with_ground_root(flow::Bvh rig) {
  flow::BvhJoint root;
  root.name = "Root";
  root.channels = {flow::BvhChannel::Xposition, flow::BvhChannel::Yposition, flow::BvhChannel::Zposition};
  for (flow::BvhJoint& j : rig.joints) j.parent = j.parent < 0 ? 0 : j.parent + 1, j.first_channel += 3;
  rig.joints.insert(rig.joints.begin(), root);
  std::vector<double> motion;  // each frame gains the root's three positions, at zero
  for (int f = 0; f < rig.frames; ++f) {
    motion.insert(motion.end(), 3, 0.0);
    motion.insert(motion.end(), rig.frame(f), rig.frame(f) + rig.channels);
  }
  rig.motion = motion;
  rig.channels += 3;
  rig.joints[1].offset = Eigen::Vector3d(0, 17, 0);  // the hips 1 m above the root, in CMU units
  return flow::parse_bvh(flow::format_bvh(rig), "grounded");
}

flow::Clip walk_take() {
  flow::WalkOptions o;
  o.seconds = 4.0f;
  o.turn_dps = 20.0f;
  return flow::synthetic_walk(o).clip;
}

}  // namespace

TEST_CASE("a take onto another rig keeps the rig's bones within 1 mm and its feet on the floor", "[rig]") {
  const flow::Clip take = walk_take();
  for (const flow::Bvh& rig : {cmu_like_rig(), with_ground_root(cmu_like_rig())}) {
    const flow::JointMap map = flow::rig_joint_map(rig, "");
    CHECK(map.name == "cmu-motionbuilder");
    flow::RigReport report;
    const flow::Bvh out =
        flow::parse_bvh(flow::format_bvh(flow::retarget_onto_rig(take, rig, map, flow::UpAxis::Auto, &report)), "out");
    CHECK(report.scale == Approx(1.2).epsilon(0.02));  // the rig's legs over the take's
    REQUIRE(out.frames == take.frames());
    CHECK(out.fps() == Approx(take.fps));
    REQUIRE(out.joints.size() == rig.joints.size());
    for (size_t j = 0; j < rig.joints.size(); ++j)  // end sites are named after their parent on reading
      if (!rig.joints[j].end_site) CHECK(out.joints[j].name == rig.joints[j].name);

    const Eigen::MatrixXd world = flow::world_positions(out) * kCmu;  // metres
    double worst_bone = 0, worst_floor = 0, lowest = 1e9;
    std::vector<int> feet;
    for (const char* name : {"LeftFoot", "LeftToeBase", "RightFoot", "RightToeBase"})
      feet.push_back(*flow::find_joint(out, name));
    for (int t = 0; t < out.frames; ++t) {
      for (size_t j = 0; j < out.joints.size(); ++j) {
        const int p = out.joints[j].parent;
        if (p < 0 || out.joints[j].channels.size() == 6) continue;  // the hip moves freely below a ground root
        const double length = (world.block<3, 1>(3 * j, t) - world.block<3, 1>(3 * p, t)).norm();
        worst_bone = std::max(worst_bone, std::abs(length - rig.joints[j].offset.norm() * kCmu));
      }
      double rig_low = 1e9, take_low = 1e9;
      for (int f : feet) rig_low = std::min(rig_low, world(3 * f + 1, t));
      for (int m : {flow::LHeel, flow::LToe, flow::RHeel, flow::RToe})
        take_low = std::min(take_low, double(take.markers(3 * m + 1, t)));
      worst_floor = std::max(worst_floor, std::abs(rig_low - report.scale * take_low));
      lowest = std::min(lowest, rig_low);
    }
    INFO("bones off by up to " << 1000 * worst_bone << " mm, lowest foot off by " << 1000 * worst_floor << " mm");
    CHECK(worst_bone < 0.001);
    CHECK(worst_floor < 0.001);
    CHECK(lowest > -0.001);  // never under the floor

    // It moves as the take does: the shins point where the take's do, the root travels 1.2 x as far.
    const int knee = *flow::find_joint(out, "LeftLeg"), ankle = *flow::find_joint(out, "LeftFoot");
    double worst_cos = 1;
    for (int t = 0; t < out.frames; ++t) {
      const Eigen::Vector3d rig_shin = (world.block<3, 1>(3 * ankle, t) - world.block<3, 1>(3 * knee, t)).normalized();
      const Eigen::Vector3d take_shin =
          (flow::marker_at(take.markers, t, flow::LHeel) - flow::marker_at(take.markers, t, flow::LKnee))
              .cast<double>()
              .normalized();
      worst_cos = std::min(worst_cos, rig_shin.dot(take_shin));
    }
    CHECK(worst_cos > 0.995);  // within 6 degrees: the rig's thigh places its knee a little off the scaled take's
    const int hips = *flow::find_joint(out, "Hips");
    const double rig_travel = (world.block<3, 1>(3 * hips, out.frames - 1) - world.block<3, 1>(3 * hips, 0)).norm();
    const double take_travel =
        (flow::marker_at(take.markers, take.frames() - 1, flow::Hip) - flow::marker_at(take.markers, 0, flow::Hip))
            .norm();
    CHECK(rig_travel == Approx(report.scale * take_travel).epsilon(0.02));
  }
}

TEST_CASE("flowstep export --rig writes the take onto the user's BVH rig, as BVH and GLB", "[rig][cli]") {
  const std::string dir = testdata::temp_dir() + "/rig";
  std::filesystem::create_directories(dir);
  const std::string rig = dir + "/their.bvh", take = dir + "/walk.npz";
  {
    const std::string text = flow::format_bvh(cmu_like_rig());
    std::ofstream(rig) << text;
  }
  flow::save_clip_npz(take, walk_take());
  const testcli::Run bvh = testcli::flowstep("export " + take + " --rig " + rig + " -o " + dir + "/onto.bvh");
  INFO(bvh.err);
  REQUIRE(bvh.status == 0);
  CHECK(bvh.err.find("joint map cmu-motionbuilder") != std::string::npos);
  const flow::Bvh out = flow::read_bvh(dir + "/onto.bvh");
  CHECK(flow::find_joint(out, "LeftToeBase").has_value());
  const testcli::Run glb = testcli::flowstep("export " + take + " --rig " + rig + " -o " + dir + "/onto.glb");
  INFO(glb.err);
  CHECK(glb.status == 0);
  CHECK(std::filesystem::file_size(dir + "/onto.glb") > 1000);
  // A real Bandai file as the rig: its hips sit under a ground-level root.
  if (testdata::have_shared_data()) {
    const std::string bandai = testdata::bandai_clip("dataset-2_walk_normal_002");
    const testcli::Run onto = testcli::flowstep("export " + take + " --rig " + bandai + " -o " + dir + "/bandai.bvh");
    INFO(onto.err);
    CHECK(onto.status == 0);
    CHECK(onto.err.find("joint map bandai") != std::string::npos);
  }
  // A rig whose joints no map knows: refused with the way out.
  {
    std::string text = flow::format_bvh(cmu_like_rig());
    for (size_t at; (at = text.find("LeftFoot")) != std::string::npos;) text.replace(at, 8, "Ankle_Lf");
    std::ofstream(dir + "/odd.bvh") << text;
  }
  const testcli::Run odd =
      testcli::flowstep("export " + take + " --rig " + dir + "/odd.bvh -o " + dir + "/odd_out.bvh");
  CHECK(testcli::one_line_error(odd));
  CHECK(odd.err.find("--rig-joint-map") != std::string::npos);
}
