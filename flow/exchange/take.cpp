// take.cpp — takes with provenance (see take.h).
#include "flow/exchange/take.h"

#include "flow/core/error.h"
#include "flow/io/npz.h"
#include "flow/motion/features.h"

#include <cctype>

namespace flow {
namespace {

bool is_npz(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".npz";
}

}  // namespace

nlohmann::json provenance_json(const TakeProvenance& p) {
  return {{"made_by", p.made_by},
          {"model", p.model},
          {"model_hash", p.model_hash},
          {"seed", p.seed},
          {"temperature", p.temperature},
          {"edits", p.edits.is_array() ? p.edits : nlohmann::json::array()},
          {"path", p.path}};
}

TakeProvenance provenance_from_json(const nlohmann::json& json) {
  TakeProvenance p;
  if (!json.is_object()) return p;
  const auto text = [&](const char* key) {
    const auto it = json.find(key);
    return it != json.end() && it->is_string() ? it->get<std::string>() : std::string();
  };
  p.made_by = text("made_by");
  p.model = text("model");
  p.model_hash = text("model_hash");
  if (const auto it = json.find("seed"); it != json.end() && it->is_number_unsigned()) p.seed = it->get<uint64_t>();
  if (const auto it = json.find("temperature"); it != json.end() && it->is_number()) p.temperature = it->get<float>();
  if (const auto it = json.find("edits"); it != json.end() && it->is_array()) p.edits = *it;
  if (const auto it = json.find("path"); it != json.end() && it->is_object()) p.path = *it;
  return p;
}

NpyArray take_metadata(float fps, const ClipOrigin& origin, const TakeProvenance& provenance) {
  const NpyArray base = clip_metadata(fps, origin);
  nlohmann::json meta = nlohmann::json::parse(base.bytes.begin(), base.bytes.end());
  meta["provenance"] = provenance_json(provenance);
  return npy_from_bytes(meta.dump());
}

Take load_take(const std::string& path) {
  Take take;
  LoadOptions options;
  options.fps = 0;  // the take's own rate: an edit never resamples what it keeps
  LoadNotes notes;
  take.clip = load_clip(path, options, &notes);
  take.origin = notes.origin;
  if (is_npz(path)) {
    const NpzArchive archive = read_npz(path);
    if (const auto it = archive.find("metadata"); it != archive.end()) {
      const nlohmann::json meta =
          nlohmann::json::parse(it->second.bytes.begin(), it->second.bytes.end(), nullptr, false);
      if (meta.is_object() && meta.contains("provenance")) take.provenance = provenance_from_json(meta["provenance"]);
    }
  }
  if (take.provenance.model.empty()) take.provenance.model = take.origin.model;
  return take;
}

void save_take(const std::string& path, const Take& take) {
  const Clip& clip = take.clip;
  const int frames = clip.frames();
  if (frames < 1 || clip.markers.rows() != kPoseDim) throw file_error(path, 0, "refusing to save an empty take");
  Eigen::MatrixXf controls = clip.controls;
  if (controls.rows() != kControlDim || controls.cols() != frames)
    controls = frames >= 2 ? to_features(clip).controls : Eigen::MatrixXf::Zero(kControlDim, frames);
  NpzArchive archive;
  archive["markers"] = npy_from_floats({frames, kMarkers, 3}, clip.markers.data());
  archive["controls"] = npy_from_floats({frames, kControlDim}, controls.data());
  archive["fps"] = npy_from_floats({}, &clip.fps);
  archive["metadata"] = take_metadata(clip.fps, take.origin, take.provenance);
  write_npz(path, archive);
}

}  // namespace flow
