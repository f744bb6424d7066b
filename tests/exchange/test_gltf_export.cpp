// test_gltf_export.cpp — glTF / GLB export read back by tinygltf (the joints' world positions
// through the file's own skin and animation) and by assimp (a second reader's view of the same file).
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include "flow/exchange/clip_export.h"
#include "flow/exchange/gltf_export.h"
#include "flow/motion/synthetic_walk.h"
#include "tests/assimp_client.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <cstring>
#include <filesystem>

namespace {

// A clip whose bones never change length: the markers of a fitted BVH of the synthetic walk. Its
// BVH, and so its glTF, reproduces every marker exactly.
flow::Clip rigid_walk() {
  flow::WalkOptions o;
  o.seconds = 3.0f;
  const flow::Clip walk = flow::synthetic_walk(o).clip;
  const flow::Bvh bvh = flow::fit_clip_bvh(walk);
  const Eigen::MatrixXd world = flow::world_positions(bvh) / flow::kBvhExportScale;
  flow::Clip rigid = walk;
  for (int m = 0; m < flow::kMarkers; ++m) {
    const int j = *flow::find_joint(bvh, flow::kMarkerNames[size_t(m)]);
    rigid.markers.middleRows(3 * m, 3) = world.middleRows(3 * j, 3).cast<float>();
  }
  return rigid;
}

tinygltf::Model read_back(const std::string& path) {
  tinygltf::TinyGLTF reader;
  tinygltf::Model model;
  std::string err, warn;
  const bool binary = path.size() > 4 && path.substr(path.size() - 4) == ".glb";
  const bool ok = binary ? reader.LoadBinaryFromFile(&model, &err, &warn, path)
                         : reader.LoadASCIIFromFile(&model, &err, &warn, path);
  INFO(err << warn);
  REQUIRE(ok);
  return model;
}

// Element `i` of a float accessor with `n` components.
const float* element(const tinygltf::Model& m, int accessor, size_t i, int n) {
  const tinygltf::Accessor& a = m.accessors[size_t(accessor)];
  const tinygltf::BufferView& v = m.bufferViews[size_t(a.bufferView)];
  REQUIRE(a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT);
  REQUIRE(i < a.count);
  return reinterpret_cast<const float*>(m.buffers[size_t(v.buffer)].data.data() + v.byteOffset + a.byteOffset) +
         i * size_t(n);
}

// World positions of every node at key `f` of the file's only animation.
std::vector<Eigen::Vector3d> node_positions(const tinygltf::Model& m, size_t f) {
  const size_t n = m.nodes.size();
  std::vector<Eigen::Quaterniond> rotation(n, Eigen::Quaterniond::Identity());
  std::vector<Eigen::Vector3d> translation(n), scale(n, Eigen::Vector3d::Ones());
  for (size_t i = 0; i < n; ++i)
    translation[i] =
        m.nodes[i].translation.empty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(m.nodes[i].translation.data());
  const tinygltf::Animation& anim = m.animations.at(0);
  for (const tinygltf::AnimationChannel& c : anim.channels) {
    const int out = anim.samplers[size_t(c.sampler)].output;
    if (c.target_path == "rotation") {
      const float* q = element(m, out, f, 4);
      rotation[size_t(c.target_node)] = Eigen::Quaterniond(q[3], q[0], q[1], q[2]);
    } else if (c.target_path == "translation") {
      translation[size_t(c.target_node)] = Eigen::Vector3f(element(m, out, f, 3)).cast<double>();
    }
  }
  std::vector<int> parent(n, -1);
  for (size_t i = 0; i < n; ++i)
    for (int child : m.nodes[i].children) parent[size_t(child)] = int(i);
  std::vector<Eigen::Isometry3d> world(n);
  std::vector<bool> done(n, false);
  auto solve = [&](auto& self, size_t i) -> void {
    if (done[i]) return;
    Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
    local.translate(translation[i]).rotate(rotation[i]);
    if (parent[i] >= 0) self(self, size_t(parent[i]));
    world[i] = parent[i] >= 0 ? world[size_t(parent[i])] * local : local;
    done[i] = true;
  };
  std::vector<Eigen::Vector3d> positions(n);
  for (size_t i = 0; i < n; ++i) solve(solve, i), positions[i] = world[i].translation();
  return positions;
}

int node_named(const tinygltf::Model& m, const std::string& name) {
  for (size_t i = 0; i < m.nodes.size(); ++i)
    if (m.nodes[i].name == name) return int(i);
  return -1;
}

}  // namespace

TEST_CASE("glTF and GLB export: joints within 1 mm of the markers at the clip's own rate", "[gltf]") {
  const flow::Clip clip = rigid_walk();
  for (const char* ext : {".glb", ".gltf"}) {
    const std::string path = testdata::temp_dir() + "/walk" + ext;
    flow::GltfOptions options;
    options.markers = true;
    flow::write_clip_gltf(path, clip, options);
    const tinygltf::Model m = read_back(path);
    REQUIRE(m.skins.size() == 1);
    REQUIRE(m.meshes.size() == 1);
    REQUIRE(m.animations.size() == 1);
    // Every joint is in the skin, and the mesh is bound by JOINTS_0 / WEIGHTS_0.
    CHECK(m.skins[0].joints.size() >= size_t(flow::kMarkers));
    const auto& attributes = m.meshes[0].primitives.at(0).attributes;
    CHECK(attributes.count("JOINTS_0") == 1);
    CHECK(attributes.count("WEIGHTS_0") == 1);
    // One key per frame, frame t at t / fps.
    const tinygltf::AnimationSampler& s = m.animations[0].samplers.at(0);
    CHECK(m.accessors[size_t(s.input)].count == size_t(clip.frames()));
    CHECK(*element(m, s.input, size_t(clip.frames() - 1), 1) == Approx((clip.frames() - 1) / clip.fps));

    double worst = 0, worst_marker = 0;
    for (int f = 0; f < clip.frames(); f += 7) {
      const std::vector<Eigen::Vector3d> p = node_positions(m, size_t(f));
      for (int j = 0; j < flow::kMarkers; ++j) {
        const std::string name(flow::kMarkerNames[size_t(j)]);
        const int joint = node_named(m, name), marker = node_named(m, "marker_" + name);
        REQUIRE(joint >= 0);
        REQUIRE(marker >= 0);
        const Eigen::Vector3d truth = flow::marker_at(clip.markers, f, j).cast<double>();
        worst = std::max(worst, (p[size_t(joint)] - truth).norm());
        worst_marker = std::max(worst_marker, (p[size_t(marker)] - truth).norm());
      }
    }
    INFO(ext << ": joints off by up to " << 1000 * worst << " mm");
    CHECK(worst < 0.001);
    CHECK(worst_marker < 0.001);
  }
}

TEST_CASE("assimp reads the GLB: the skinned mesh, the joints and the take", "[gltf]") {
  if (!testassimp::have_assimp()) {
    WARN("skipped: assimp (assimp-utils) is not installed");
    return;
  }
  const flow::Clip clip = rigid_walk();
  const std::string path = testdata::temp_dir() + "/assimp_walk.glb", dump = path + ".assxml";
  flow::write_clip_gltf(path, clip);
  REQUIRE(std::system(("assimp dump '" + path + "' '" + dump + "' -s > /dev/null 2>&1").c_str()) == 0);
  std::ifstream in(dump);
  std::stringstream text;
  text << in.rdbuf();
  const std::string xml = text.str();
  CHECK(testassimp::capture(xml, "<MeshList num=\"([0-9]+)\"") == 1);
  CHECK(testassimp::capture(xml, "<BoneList num=\"([0-9]+)\"") >= 20);
  CHECK(testassimp::capture(xml, "<Animation name=\"[^\"]*\" duration=\"([-+0-9.e]+)\"") > 0);
  CHECK(xml.find("<NodeAnim node=\"Hip\">") != std::string::npos);
  CHECK(xml.find("<NodeAnim node=\"LHeel\">") != std::string::npos);
}

TEST_CASE("glTF export of a clip with gaps: refused without fill, marker gaps kept with it", "[gltf]") {
  flow::Clip clip = rigid_walk();
  clip.unseen.assign(size_t(clip.frames()), {});
  for (int t = 10; t < 20; ++t) clip.unseen[size_t(t)][flow::LElbow] = true;
  const std::string path = testdata::temp_dir() + "/gaps.glb";
  std::filesystem::remove(path);
  CHECK_THROWS_WITH(flow::write_clip_gltf(path, clip), Catch::Contains("gaps") && Catch::Contains("--fill"));
  CHECK(!std::filesystem::exists(path));
  flow::GltfOptions options;
  options.markers = true;
  options.fill_gaps = true;
  flow::write_clip_gltf(path, clip, options);
  const tinygltf::Model m = read_back(path);
  const int elbow = node_named(m, "marker_LElbow");
  REQUIRE(elbow >= 0);
  // The gap is a scale of 0 on exactly its frames, held (STEP).
  bool found = false;
  for (const tinygltf::AnimationChannel& c : m.animations[0].channels) {
    if (c.target_node != elbow || c.target_path != "scale") continue;
    found = true;
    const tinygltf::AnimationSampler& s = m.animations[0].samplers[size_t(c.sampler)];
    CHECK(s.interpolation == "STEP");
    for (int t = 0; t < clip.frames(); ++t)
      CHECK(element(m, s.output, size_t(t), 3)[0] == (t >= 10 && t < 20 ? 0.0f : 1.0f));
  }
  CHECK(found);
}
