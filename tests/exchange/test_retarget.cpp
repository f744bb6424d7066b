// test_retarget.cpp — joint maps (built-in detection, user JSON), marker placement, and the real
// skeletons: near-rigid bones and plausible walking speeds at 20 fps.
#include "flow/core/error.h"
#include "flow/exchange/retarget.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <fstream>

namespace {

// A skeleton with the 19 named markers of the Bandai map in a straight chain, 1 cm apart along x.
std::string chain_bvh(const std::vector<std::string>& names) {
  std::string text = "HIERARCHY\n";
  for (size_t k = 0; k < names.size(); ++k)
    text += std::string(k ? "JOINT " : "ROOT ") + names[k] + "\n{\nOFFSET " + (k ? "1" : "0") + " 0 0\n" +
            (k ? "" : "CHANNELS 3 Xposition Yposition Zposition\n");
  for (size_t k = 0; k < names.size(); ++k) text += "}\n";
  return text + "MOTION\nFrames: 2\nFrame Time: 0.05\n0 0 0\n1 0 0\n";
}

const std::vector<std::string> kBandaiNames = {"Hips",       "UpperLeg_L", "LowerLeg_L", "Foot_L",     "Toes_L",
                                               "UpperLeg_R", "LowerLeg_R", "Foot_R",     "Toes_R",     "Spine",
                                               "Chest",      "Neck",       "Head",       "UpperArm_L", "LowerArm_L",
                                               "Hand_L",     "UpperArm_R", "LowerArm_R", "Hand_R"};

struct BoneStats {
  double sigma_mm = 0;   // per-bone standard deviation over time, averaged over the 20 bones
  double speed_mps = 0;  // mean horizontal Hip speed
};

BoneStats bone_stats(const flow::Clip& clip) {
  BoneStats s;
  for (int b = 0; b < flow::kBones; ++b) {
    Eigen::VectorXd length(clip.frames());
    for (int t = 0; t < clip.frames(); ++t)
      length[t] = (flow::marker_at(clip.markers, t, flow::bone_child(b)) -
                   flow::marker_at(clip.markers, t, flow::bone_parent(b)))
                      .norm();
    s.sigma_mm += 1000 * std::sqrt((length.array() - length.mean()).square().mean()) / flow::kBones;
  }
  double path = 0;
  for (int t = 1; t < clip.frames(); ++t) {
    Eigen::Vector3f step =
        flow::marker_at(clip.markers, t, flow::Hip) - flow::marker_at(clip.markers, t - 1, flow::Hip);
    step.y() = 0;
    path += step.norm();
  }
  s.speed_mps = path * clip.fps / (clip.frames() - 1);
  return s;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = testdata::temp_dir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

}  // namespace

TEST_CASE("retarget: built-in maps are detected by joint names", "[retarget]") {
  const flow::Bvh bandai = flow::parse_bvh(chain_bvh(kBandaiNames), "chain.bvh");
  const auto map = flow::detect_joint_map(bandai);
  REQUIRE(map);
  CHECK(map->name == "bandai");
  CHECK(map->scale == Approx(0.01));
  CHECK_FALSE(flow::detect_joint_map(flow::parse_bvh(chain_bvh({"Hips", "Foo"}), "other.bvh")));
  CHECK(flow::builtin_joint_map("cmu-3dsmax").joints[flow::LHeel] == "LeftAnkle");
  CHECK_THROWS_WITH(flow::builtin_joint_map("maya"), Catch::Contains("unknown built-in joint map 'maya'"));
}

TEST_CASE("retarget: markers land on their joints, scaled; hand index extends the forearm", "[retarget]") {
  const flow::Bvh bvh = flow::parse_bvh(chain_bvh(kBandaiNames), "chain.bvh");
  const flow::Clip clip = flow::retarget(bvh, *flow::detect_joint_map(bvh), 0);
  REQUIRE(clip.frames() == 2);
  CHECK(clip.fps == Approx(20));
  CHECK(clip.controls.size() == 0);
  // Joint k of the chain sits at x = k cm (+1 cm root translation in frame 1).
  CHECK(flow::marker_at(clip.markers, 0, flow::Head).isApprox(Eigen::Vector3f(0.12f, 0, 0)));
  CHECK(flow::marker_at(clip.markers, 1, flow::Head).isApprox(Eigen::Vector3f(0.13f, 0, 0)));
  // LHand at 15 cm, elbow at 14 cm: the index is 8 cm further along +x.
  CHECK(flow::marker_at(clip.markers, 0, flow::LHandIndex).isApprox(Eigen::Vector3f(0.23f, 0, 0)));
  CHECK(flow::marker_at(clip.markers, 0, flow::RHandIndex).isApprox(Eigen::Vector3f(0.26f, 0, 0)));
}

TEST_CASE("retarget: user JSON joint maps", "[retarget]") {
  nlohmann::json json;
  for (int m = 0; m < flow::kMarkers; ++m)
    if (m != flow::LHandIndex && m != flow::RHandIndex)
      json[std::string(flow::kMarkerNames[m])] = "j" + std::to_string(m);
  json["scale"] = 2.0;
  json["hand_index_extension_m"] = 0.5;
  const flow::JointMap map = flow::read_joint_map(write_temp("map.json", json.dump()));
  CHECK(map.joints[flow::LKnee] == "j2");
  CHECK(map.joints[flow::LHandIndex].empty());
  CHECK(map.scale == 2.0);
  CHECK(map.hand_index_extension_m == 0.5);

  std::vector<std::string> names;
  for (int m = 0; m < flow::kMarkers; ++m)
    if (m != flow::LHandIndex && m != flow::RHandIndex) names.push_back("j" + std::to_string(m));
  const flow::Clip clip = flow::retarget(flow::parse_bvh(chain_bvh(names), "custom.bvh"), map, 0);
  CHECK(flow::marker_at(clip.markers, 0, flow::LHand).x() == Approx(2 * 15));
  CHECK(flow::marker_at(clip.markers, 0, flow::LHandIndex).x() == Approx(2 * 15 + 0.5));

  auto error_of = [&](nlohmann::json j) {
    try {
      flow::read_joint_map(write_temp("bad.json", j.dump()));
    } catch (const flow::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  nlohmann::json typo = json;
  typo["LKnees"] = "x";
  CHECK_THAT(error_of(typo), Catch::Contains("bad.json: unknown marker 'LKnees'"));
  nlohmann::json missing = json;
  missing.erase("Head");
  CHECK_THAT(error_of(missing), Catch::Contains("marker 'Head' is not mapped"));
  nlohmann::json bad_scale = json;
  bad_scale["scale"] = -1;
  CHECK_THAT(error_of(bad_scale), Catch::Contains("'scale' must be positive"));
  CHECK_THAT(error_of(nlohmann::json::array()), Catch::Contains("must be a JSON object"));
  CHECK_THROWS_WITH(flow::read_joint_map(write_temp("broken.json", "{\"Hip\": ")), Catch::Contains("not valid JSON"));
  CHECK_THROWS_WITH(flow::retarget(flow::parse_bvh(chain_bvh({"Hips"}), "tiny.bvh"), map, 0),
                    Catch::Contains("tiny.bvh: no joint 'j0'"));
}

TEST_CASE("retarget: real skeletons give rigid bones and walking speeds at 20 fps", "[retarget][data]") {
  REQUIRE_SHARED_DATA();
  struct Expect {
    std::string path, map;
  };
  const std::vector<Expect> clips = {
      {testdata::cmu_clip("02_01"), "cmu-motionbuilder"},
      {testdata::bandai_clip("dataset-2_walk_normal_001"), "bandai"},
      {testdata::bandai_clip("dataset-2_walk_masculine_005"), "bandai"},
      {testdata::bandai_clip("dataset-2_walk_youthful_010"), "bandai"},
  };
  for (const Expect& e : clips) {
    const flow::Bvh bvh = flow::read_bvh(e.path);
    const auto map = flow::detect_joint_map(bvh);
    REQUIRE(map);
    CHECK(map->name == e.map);
    const flow::Clip clip = flow::retarget(bvh, *map, 20);
    const BoneStats s = bone_stats(clip);
    INFO(e.path << ": bone sigma " << s.sigma_mm << " mm, speed " << s.speed_mps << " m/s");
    CHECK(s.sigma_mm < 3.0);
    CHECK(s.speed_mps > 1.0);
    CHECK(s.speed_mps < 1.6);
    // Metres, Y up: the hip about a metre above the floor, the head above it.
    const Eigen::Vector3f hip = flow::marker_at(clip.markers, 0, flow::Hip);
    CHECK(hip.y() > 0.8f);
    CHECK(hip.y() < 1.1f);
    CHECK(flow::marker_at(clip.markers, 0, flow::Head).y() > hip.y() + 0.3f);
  }
  const flow::Bvh max = flow::read_bvh(testdata::cmu_clip("131_01"));
  const auto map = flow::detect_joint_map(max);
  REQUIRE(map);
  CHECK(map->name == "cmu-3dsmax");
  CHECK(bone_stats(flow::retarget(max, *map, 20)).sigma_mm < 3.0);
}

TEST_CASE("retarget: the example JSON map reproduces the built-in CMU map", "[retarget][data]") {
  REQUIRE_SHARED_DATA();
  const flow::JointMap user =
      flow::read_joint_map(std::string(FLOWSTEP_SOURCE_DIR) + "/assets/joint_maps/cmu_motionbuilder.json");
  const flow::Bvh bvh = flow::read_bvh(testdata::cmu_clip("02_01"));
  const flow::Clip a = flow::retarget(bvh, user, 20);
  const flow::Clip b = flow::retarget(bvh, flow::builtin_joint_map("cmu-motionbuilder"), 20);
  REQUIRE(a.frames() == b.frames());
  // Identical but for the hand index, which the example synthesizes instead of reading LeftHandIndex1.
  for (int m = 0; m < flow::kMarkers; ++m) {
    if (m == flow::LHandIndex || m == flow::RHandIndex) continue;
    CHECK(a.markers.middleRows(3 * m, 3) == b.markers.middleRows(3 * m, 3));
  }
  const double gap = (a.markers.middleRows(3 * flow::LHandIndex, 3) - b.markers.middleRows(3 * flow::LHandIndex, 3))
                         .colwise()
                         .norm()
                         .maxCoeff();
  CHECK(gap < 0.15);
}
