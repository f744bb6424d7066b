// gltf_export.cpp — see gltf_export.h. The one translation unit that compiles tinygltf's
// implementation (its header is the whole library); without images, so without stb.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include "flow/exchange/gltf_export.h"

#include "flow/core/error.h"
#include "flow/exchange/clip_export.h"
#include "flow/io/atomic_write.h"
#include "flow/io/output_path.h"

#include <cmath>
#include <cstring>
#include <sstream>

namespace flow {
namespace {

constexpr int kRingSegments = 10;  // vertices around a capsule
constexpr int kCapRings = 3;       // latitude rings per hemisphere

struct Builder {
  tinygltf::Model model;
  std::vector<unsigned char>& bytes() { return model.buffers[0].data; }

  // A buffer view and accessor over `count` elements of `components` values of `type` bytes each.
  int add(const void* data, size_t count, int gltf_type, int component_type, size_t component_bytes, int components,
          int target = 0) {
    std::vector<unsigned char>& b = bytes();
    while (b.size() % 4 != 0) b.push_back(0);
    const size_t length = count * components * component_bytes;
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = b.size();
    view.byteLength = length;
    view.target = target;
    b.insert(b.end(), static_cast<const unsigned char*>(data), static_cast<const unsigned char*>(data) + length);
    model.bufferViews.push_back(view);
    tinygltf::Accessor accessor;
    accessor.bufferView = int(model.bufferViews.size()) - 1;
    accessor.componentType = component_type;
    accessor.count = count;
    accessor.type = gltf_type;
    model.accessors.push_back(accessor);
    return int(model.accessors.size()) - 1;
  }
  int add_floats(const std::vector<float>& v, int components, int gltf_type, int target = 0) {
    return add(v.data(), v.size() / size_t(components), gltf_type, TINYGLTF_COMPONENT_TYPE_FLOAT, 4, components,
               target);
  }
  // Accessors of POSITION and of an animation's input must carry their bounds.
  void set_bounds(int accessor, const std::vector<float>& v, int components) {
    std::vector<double> lo(static_cast<size_t>(components), 1e300), hi(static_cast<size_t>(components), -1e300);
    for (size_t i = 0; i < v.size(); ++i) {
      lo[i % size_t(components)] = std::min(lo[i % size_t(components)], double(v[i]));
      hi[i % size_t(components)] = std::max(hi[i % size_t(components)], double(v[i]));
    }
    model.accessors[size_t(accessor)].minValues = lo;
    model.accessors[size_t(accessor)].maxValues = hi;
  }
};

struct Mesh {
  std::vector<float> positions, normals, weights;
  std::vector<uint16_t> joints;
  std::vector<uint32_t> indices;
};

// A capsule from a to b (metres, bind pose), radius r, bound to `joint`.
void add_capsule(Mesh& mesh, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, int joint) {
  const Eigen::Vector3d axis = (b - a).normalized();
  const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
  const uint32_t first = uint32_t(mesh.positions.size() / 3);
  const int rings = 2 * (kCapRings + 1);
  for (int i = 0; i < rings; ++i) {
    const bool top = i > kCapRings;
    const double phi = top ? M_PI / 2 * (i - kCapRings - 1) / kCapRings : -M_PI / 2 + M_PI / 2 * i / kCapRings;
    const Eigen::Vector3d& centre = top ? b : a;
    for (int s = 0; s < kRingSegments; ++s) {
      const double theta = 2 * M_PI * s / kRingSegments;
      const Eigen::Vector3d n = std::cos(phi) * (std::cos(theta) * u + std::sin(theta) * v) + std::sin(phi) * axis;
      const Eigen::Vector3d p = centre + r * n;
      for (int k = 0; k < 3; ++k) mesh.positions.push_back(float(p[k])), mesh.normals.push_back(float(n[k]));
      mesh.joints.insert(mesh.joints.end(), {uint16_t(joint), 0, 0, 0});
      mesh.weights.insert(mesh.weights.end(), {1.0f, 0.0f, 0.0f, 0.0f});
    }
  }
  for (int i = 0; i + 1 < rings; ++i)
    for (int s = 0; s < kRingSegments; ++s) {
      const uint32_t p0 = first + uint32_t(i * kRingSegments + s),
                     p1 = first + uint32_t(i * kRingSegments + (s + 1) % kRingSegments);
      const uint32_t q0 = p0 + kRingSegments, q1 = p1 + kRingSegments;
      mesh.indices.insert(mesh.indices.end(), {p0, p1, q1, p0, q1, q0});
    }
}

void add_channel(tinygltf::Animation& animation, int sampler_input, int output, int node, const char* path,
                 const char* interpolation = "LINEAR") {
  tinygltf::AnimationSampler sampler;
  sampler.input = sampler_input;
  sampler.output = output;
  sampler.interpolation = interpolation;
  animation.samplers.push_back(sampler);
  tinygltf::AnimationChannel channel;
  channel.sampler = int(animation.samplers.size()) - 1;
  channel.target_node = node;
  channel.target_path = path;
  animation.channels.push_back(channel);
}

void save(const std::string& path, const tinygltf::Model& model) {
  const bool binary = lower_extension(path) == ".glb";
  write_file_atomically(path, [&](std::ostream& out) {
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&model, out, !binary, binary))
      throw file_error(path, 0, "tinygltf could not write the file");
  });
}

}  // namespace

void write_bvh_gltf(const std::string& path, const Bvh& bvh, double metres_per_unit, const Clip* clip,
                    const GltfOptions& options) {
  const std::string ext = lower_extension(path);
  if (ext != ".glb" && ext != ".gltf") throw file_error(path, 0, "expected a .glb or .gltf path");
  if (bvh.joints.empty() || bvh.frames < 1 || !(bvh.frame_time > 0))
    throw file_error(path, 0, "nothing to write: an empty skeleton or take");
  const int joints = int(bvh.joints.size()), frames = bvh.frames;
  Builder b;
  b.model.asset.version = "2.0";
  b.model.asset.generator = "flowstep";
  b.model.buffers.resize(1);

  // Rest pose: every joint at its offset, unrotated (the fitted BVH's T-pose).
  std::vector<Eigen::Vector3d> rest(static_cast<size_t>(joints));
  for (int j = 0; j < joints; ++j) {
    const BvhJoint& joint = bvh.joints[size_t(j)];
    rest[size_t(j)] =
        joint.offset * metres_per_unit + (joint.parent >= 0 ? rest[size_t(joint.parent)] : Eigen::Vector3d::Zero());
  }
  tinygltf::Scene scene;
  for (int j = 0; j < joints; ++j) {
    const BvhJoint& joint = bvh.joints[size_t(j)];
    tinygltf::Node node;
    node.name = joint.name;
    const Eigen::Vector3d t = joint.offset * metres_per_unit;
    node.translation = {t.x(), t.y(), t.z()};
    b.model.nodes.push_back(node);
    if (joint.parent >= 0)
      b.model.nodes[size_t(joint.parent)].children.push_back(j);
    else
      scene.nodes.push_back(j);
  }

  // Inverse bind matrices (column-major): a translation by minus the rest position.
  std::vector<float> inverse_bind;
  for (int j = 0; j < joints; ++j) {
    const Eigen::Vector3d& p = rest[size_t(j)];
    const float m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, float(-p.x()), float(-p.y()), float(-p.z()), 1};
    inverse_bind.insert(inverse_bind.end(), m, m + 16);
  }
  tinygltf::Skin skin;
  skin.name = "skeleton";
  skin.inverseBindMatrices = b.add_floats(inverse_bind, 16, TINYGLTF_TYPE_MAT4);
  skin.skeleton = scene.nodes.front();
  for (int j = 0; j < joints; ++j) skin.joints.push_back(j);
  b.model.skins.push_back(skin);

  // The capsule figure.
  Mesh mesh;
  for (int j = 0; j < joints; ++j) {
    const int parent = bvh.joints[size_t(j)].parent;
    if (parent < 0) continue;
    const double length = (rest[size_t(j)] - rest[size_t(parent)]).norm();
    if (length < 1e-3) continue;  // the zero-length clavicles and end sites
    add_capsule(mesh, rest[size_t(parent)], rest[size_t(j)], std::min(0.035, 0.3 * length), parent);
  }
  if (!mesh.indices.empty()) {
    tinygltf::Primitive primitive;
    primitive.mode = TINYGLTF_MODE_TRIANGLES;
    const int position = b.add_floats(mesh.positions, 3, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
    b.set_bounds(position, mesh.positions, 3);
    primitive.attributes["POSITION"] = position;
    primitive.attributes["NORMAL"] = b.add_floats(mesh.normals, 3, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
    primitive.attributes["JOINTS_0"] =
        b.add(mesh.joints.data(), mesh.joints.size() / 4, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, 2,
              4, TINYGLTF_TARGET_ARRAY_BUFFER);
    primitive.attributes["WEIGHTS_0"] = b.add_floats(mesh.weights, 4, TINYGLTF_TYPE_VEC4, TINYGLTF_TARGET_ARRAY_BUFFER);
    primitive.indices = b.add(mesh.indices.data(), mesh.indices.size(), TINYGLTF_TYPE_SCALAR,
                              TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, 4, 1, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    tinygltf::Mesh figure;
    figure.name = "figure";
    figure.primitives.push_back(primitive);
    b.model.meshes.push_back(figure);
    tinygltf::Node node;
    node.name = "figure";
    node.mesh = 0;
    node.skin = 0;
    b.model.nodes.push_back(node);
    scene.nodes.push_back(int(b.model.nodes.size()) - 1);
  }

  // The take: one key per frame at the file's own rate.
  std::vector<float> times(static_cast<size_t>(frames));
  for (int f = 0; f < frames; ++f) times[size_t(f)] = float(f * bvh.frame_time);
  tinygltf::Animation animation;
  animation.name = "take";
  const int input = b.add_floats(times, 1, TINYGLTF_TYPE_SCALAR);
  b.set_bounds(input, times, 1);
  std::vector<std::vector<float>> rotations(static_cast<size_t>(joints)), translations(static_cast<size_t>(joints));
  LocalPose pose;
  for (int f = 0; f < frames; ++f) {
    local_pose(bvh, f, pose);
    for (int j = 0; j < joints; ++j) {
      const Eigen::Quaterniond q = pose.rotation[size_t(j)].normalized();
      rotations[size_t(j)].insert(rotations[size_t(j)].end(), {float(q.x()), float(q.y()), float(q.z()), float(q.w())});
      const Eigen::Vector3d t = pose.translation[size_t(j)] * metres_per_unit;
      translations[size_t(j)].insert(translations[size_t(j)].end(), {float(t.x()), float(t.y()), float(t.z())});
    }
  }
  for (int j = 0; j < joints; ++j) {
    const BvhJoint& joint = bvh.joints[size_t(j)];
    if (joint.end_site) continue;
    add_channel(animation, input, b.add_floats(rotations[size_t(j)], 4, TINYGLTF_TYPE_VEC4), j, "rotation");
    bool moves = false;
    for (BvhChannel c : joint.channels) moves = moves || c <= BvhChannel::Zposition;
    if (moves)
      add_channel(animation, input, b.add_floats(translations[size_t(j)], 3, TINYGLTF_TYPE_VEC3), j, "translation");
  }

  if (options.markers && clip != nullptr && clip->frames() == frames) {
    for (int m = 0; m < kMarkers; ++m) {
      tinygltf::Node node;
      node.name = "marker_" + std::string(kMarkerNames[size_t(m)]);
      std::vector<float> position, scale;
      for (int f = 0; f < frames; ++f) {
        const Eigen::Vector3f p = marker_at(clip->markers, f, m);
        const bool unseen = clip->has_gaps() && clip->unseen[size_t(f)][size_t(m)];
        position.insert(position.end(), {p.x(), p.y(), p.z()});
        scale.insert(scale.end(), 3, unseen ? 0.0f : 1.0f);
      }
      node.translation = {position[0], position[1], position[2]};
      b.model.nodes.push_back(node);
      const int index = int(b.model.nodes.size()) - 1;
      scene.nodes.push_back(index);
      add_channel(animation, input, b.add_floats(position, 3, TINYGLTF_TYPE_VEC3), index, "translation");
      if (clip->has_gaps())
        add_channel(animation, input, b.add_floats(scale, 3, TINYGLTF_TYPE_VEC3), index, "scale", "STEP");
    }
  }
  b.model.animations.push_back(animation);
  b.model.scenes.push_back(scene);
  b.model.defaultScene = 0;
  save(path, b.model);
}

void write_clip_gltf(const std::string& path, const Clip& clip, const GltfOptions& options) {
  if (clip.has_gaps() && !options.fill_gaps)
    throw file_error(path, 0,
                     "the clip has gaps (" + gap_summary(clip) +
                         ") and a skeleton cannot leave a joint out; export .csv or .npz to keep them as gaps, "
                         "or --fill to animate the joints along straight lines between the seen frames");
  write_bvh_gltf(path, fit_clip_bvh(clip, path), 1.0 / kBvhExportScale, &clip, options);
}

}  // namespace flow
