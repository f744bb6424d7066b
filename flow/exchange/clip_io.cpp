// clip_io.cpp — load_clip for .bvh, .npz (flowstep and Edinburgh/MoGlow) and .csv; save_clip_npz.
//   helpers · flowstep NPZ · Edinburgh NPZ · CSV · checks · load_clip · saving and metadata
#include "flow/exchange/clip_io.h"

#include "flow/core/error.h"
#include "flow/core/version.h"
#include "flow/exchange/gaps.h"
#include "flow/exchange/resample.h"
#include "flow/io/atomic_write.h"
#include "flow/io/bvh.h"
#include "flow/io/csv.h"
#include "flow/io/limits.h"
#include "flow/io/npz.h"
#include "flow/motion/features.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>

namespace flow {
namespace {

constexpr float kEdinburghFps = 60.0f;

std::string lower_extension(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  const size_t slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

std::string shape_text(const NpyArray& a) {
  std::string s = "(";
  for (size_t k = 0; k < a.shape.size(); ++k) s += (k ? ", " : "") + std::to_string(a.shape[k]);
  return s + ")";
}

float read_fps(const NpzArchive& archive, const std::string& path, float fallback) {
  const auto it = archive.find("fps");
  if (it == archive.end()) {
    if (fallback > 0) return fallback;
    throw file_error(path, 0, "missing array 'fps'");
  }
  const std::string& dtype = it->second.dtype;
  if (dtype == "|b1" || dtype == "|u1")  // a bool is no frame rate (True would read as 1 fps)
    throw file_error(path, 0, "'fps' has dtype " + quote_input(dtype) + ", expected a number");
  const std::vector<float> v = npy_to_floats(it->second, path + ": fps");
  if (v.size() != 1 || !(v[0] >= limits::kMinFps && v[0] <= limits::kMaxFps))
    throw file_error(path, 0,
                     "'fps' must be one number in [" + number_text(limits::kMinFps) + ", " +
                         number_text(limits::kMaxFps) + "], got " +
                         (v.size() == 1 ? number_text(v[0]) : std::to_string(v.size()) + " numbers"));
  return v[0];
}

// Motion arrays hold coordinates: float dtypes only (a bool or uint8 array is no clip), and at
// most limits::kMaxClipFrames frames.
void check_motion_array(const NpyArray& a, const std::string& name, int64_t frames, const std::string& path) {
  if (a.dtype != "<f4" && a.dtype != "<f8")
    throw file_error(path, 0, "'" + name + "' has dtype " + quote_input(a.dtype) + ", expected <f4 or <f8");
  if (frames > limits::kMaxClipFrames)
    throw file_error(path, 0,
                     "'" + name + "' has " + std::to_string(frames) + " frames, over the limit of " +
                         std::to_string(limits::kMaxClipFrames) + " (10 h at 240 fps)");
}

// Resampling to `to_fps` must not make a clip longer than the limit (frames are counted in double:
// the int would overflow first).
void check_resampled_length(int64_t frames, double from_fps, double to_fps, const std::string& path) {
  const double count = frames <= 1 ? frames : std::floor((frames - 1) / from_fps * to_fps) + 1;
  if (count > double(limits::kMaxClipFrames))
    throw file_error(path, 0,
                     "resampling " + std::to_string(frames) + " frames to " + number_text(to_fps) + " fps gives " +
                         std::to_string(int64_t(std::min(count, 9e18))) + ", over the limit of " +
                         std::to_string(limits::kMaxClipFrames) + " frames");
}

// Column-major kPoseDim x T from a C-order (T, 63) block of floats.
Eigen::MatrixXf columns_from(const float* data, int rows, int frames) {
  return Eigen::Map<const Eigen::MatrixXf>(data, rows, frames);
}

Clip load_flowstep_npz(const NpzArchive& archive, const std::string& path) {
  const NpyArray& markers = npz_get(archive, "markers", path);
  const bool ok = (markers.shape.size() == 3 && markers.shape[1] == kMarkers && markers.shape[2] == 3) ||
                  (markers.shape.size() == 2 && markers.shape[1] == kPoseDim);
  if (!ok || markers.shape[0] < 1)
    throw file_error(path, 0, "'markers' must be (T, 21, 3) or (T, 63) with T >= 1, got " + shape_text(markers));
  check_motion_array(markers, "markers", markers.shape[0], path);
  const int frames = static_cast<int>(markers.shape[0]);
  Clip clip;
  clip.fps = read_fps(archive, path, 0);
  const std::vector<float> m = npy_to_floats(markers, path + ": markers");
  clip.markers = columns_from(m.data(), kPoseDim, frames);
  if (const auto it = archive.find("controls"); it != archive.end()) {
    const NpyArray& c = it->second;
    if (c.shape.size() != 2 || c.shape[0] != frames || c.shape[1] != kControlDim)
      throw file_error(path, 0, "'controls' must be (" + std::to_string(frames) + ", 3), got " + shape_text(c));
    check_motion_array(c, "controls", frames, path);
    const std::vector<float> v = npy_to_floats(c, path + ": controls");
    clip.controls = columns_from(v.data(), kControlDim, frames);
  }
  return clip;
}

// Edinburgh clips hold root-relative markers and per-frame root velocities. They are placed in the
// world as Holden's animation_plot does: rotate by the accumulated heading, add the accumulated root
// translation, then turn by -rvel and step by the rotated (xvel, 0, zvel).
Clip load_edinburgh_npz(const NpzArchive& archive, const std::string& path, int index) {
  const NpyArray& clips = npz_get(archive, "clips", path);
  if (clips.shape.size() != 3 || clips.shape[2] != kPoseDim + 3 || clips.shape[1] < 1)
    throw file_error(path, 0, "'clips' must be (N, T, 66), got " + shape_text(clips));
  if (index < 0 || index >= clips.shape[0])
    throw file_error(
        path, 0,
        "clip index " + std::to_string(index) + " out of range (file has " + std::to_string(clips.shape[0]) + ")");
  check_motion_array(clips, "clips", clips.shape[1], path);
  const int frames = static_cast<int>(clips.shape[1]);
  const std::vector<float> all = npy_to_floats(clips, path + ": clips");
  const float* data = all.data() + static_cast<size_t>(index) * frames * (kPoseDim + 3);
  Clip clip;
  clip.fps = read_fps(archive, path, kEdinburghFps);
  clip.markers.resize(kPoseDim, frames);
  double heading = 0, tx = 0, tz = 0;
  for (int t = 0; t < frames; ++t) {
    const float* row = data + static_cast<size_t>(t) * (kPoseDim + 3);
    const double c = std::cos(heading), s = std::sin(heading);
    for (int j = 0; j < kMarkers; ++j) {
      const double x = row[3 * j], y = row[3 * j + 1], z = row[3 * j + 2];
      clip.markers(3 * j, t) = static_cast<float>(c * x + s * z + tx);
      clip.markers(3 * j + 1, t) = static_cast<float>(y);
      clip.markers(3 * j + 2, t) = static_cast<float>(-s * x + c * z + tz);
    }
    heading -= row[kPoseDim + 2];
    const double xv = row[kPoseDim], zv = row[kPoseDim + 1];
    const double c2 = std::cos(heading), s2 = std::sin(heading);
    tx += c2 * xv + s2 * zv;
    tz += -s2 * xv + c2 * zv;
  }
  return clip;  // its controls follow another convention: features.h recomputes ours
}

// The CSV's frame rate from its time column: rows must be evenly spaced (within 1 % of a step), at
// a rate within limits::kMinFps and kMaxFps like every other reader's.
float csv_fps(const CsvClip& csv, const std::string& path) {
  if (csv.time.empty()) throw file_error(path, 0, "no 'time' column: the frame rate is unknown");
  if (csv.frames < 2) throw file_error(path, 0, "one row: the frame rate is unknown (need two or more)");
  const double step = (csv.time.back() - csv.time.front()) / (csv.frames - 1);
  if (!(step > 0)) throw file_error(path, 0, "the time column does not increase");
  if (!(1 / step >= limits::kMinFps && 1 / step <= limits::kMaxFps))
    throw file_error(path, 0,
                     "the time step of " + number_text(step) + " s is a frame rate of " + number_text(1 / step) +
                         " fps, outside [" + number_text(limits::kMinFps) + ", " + number_text(limits::kMaxFps) + "]");
  for (int r = 1; r < csv.frames; ++r)
    if (std::abs(csv.time[r] - csv.time[r - 1] - step) > 0.01 * step)
      throw file_error(path, 0,
                       "data row " + std::to_string(r + 1) + " (time " + std::to_string(csv.time[r]) +
                           " s) breaks the even spacing of " + std::to_string(step) + " s");
  const double fps = 1.0 / step;  // times are written to 6 decimals: snap to a whole rate nearby
  return static_cast<float>(std::abs(fps - std::round(fps)) < 1e-3 * fps ? std::round(fps) : fps);
}

Clip load_csv(const std::string& path) {
  const CsvClip csv = parse_clip_csv(read_file(path, limits::kMaxCsvFileBytes), path);
  std::array<int, kMarkers> column_of;
  column_of.fill(-1);
  for (size_t k = 0; k < csv.marker_names.size(); ++k)
    if (const auto m = marker_index(csv.marker_names[k])) column_of[*m] = static_cast<int>(k);
  for (int m = 0; m < kMarkers; ++m)
    if (column_of[m] < 0)
      throw file_error(path, 1,
                       "no columns for marker " + std::string(kMarkerNames[m]) + " (" + std::string(kMarkerNames[m]) +
                           "_x, _y, _z)");
  Clip clip;
  clip.fps = csv_fps(csv, path);
  clip.markers.resize(kPoseDim, csv.frames);
  const size_t stride = 3 * csv.marker_names.size();
  for (int t = 0; t < csv.frames; ++t)
    for (int m = 0; m < kMarkers; ++m)
      for (int a = 0; a < 3; ++a) clip.markers(3 * m + a, t) = csv.markers[t * stride + 3 * column_of[m] + a];
  if (!csv.controls.empty()) clip.controls = columns_from(csv.controls.data(), kControlDim, csv.frames);
  return clip;
}

// Controls must be finite; markers may hold NaN (gaps), never infinity; neither may be larger than
// limits::kMaxClipValue (metres, or metres and radians per frame), the bound BVH values have too.
// (NaN in markers is a gap; infinity is mark_gaps_from_nan's to refuse.)
void check_values(Clip& clip, const std::string& path) {
  for (Eigen::Index t = 0; t < clip.controls.cols(); ++t)
    for (int k = 0; k < kControlDim; ++k)
      if (!(std::abs(clip.controls(k, t)) <= limits::kMaxClipValue))
        throw file_error(path, 0,
                         "controls[" + std::to_string(t) + ", " + std::to_string(k) +
                             "] = " + number_text(clip.controls(k, t)) + " is not finite or over " +
                             number_text(limits::kMaxClipValue) + " in size");
  for (Eigen::Index t = 0; t < clip.markers.cols(); ++t)
    for (int k = 0; k < kPoseDim; ++k)
      if (std::isfinite(clip.markers(k, t)) && std::abs(clip.markers(k, t)) > limits::kMaxClipValue)
        throw file_error(path, 0,
                         "markers[" + std::to_string(t) + ", " + std::to_string(k) +
                             "] = " + number_text(clip.markers(k, t)) + " is over " +
                             number_text(limits::kMaxClipValue) + " in size");
  mark_gaps_from_nan(clip, path);
}

// The origin a flowstep NPZ's metadata states; metadata that does not parse states nothing (it
// labels a clip and never changes its motion).
ClipOrigin read_origin(const NpzArchive& archive) {
  ClipOrigin origin;
  const auto it = archive.find("metadata");
  if (it == archive.end()) return origin;
  const nlohmann::json meta = nlohmann::json::parse(it->second.bytes.begin(), it->second.bytes.end(), nullptr, false);
  if (!meta.is_object()) return origin;
  if (auto m = meta.find("model"); m != meta.end() && m->is_string()) origin.model = m->get<std::string>();
  if (auto r = meta.find("root"); r != meta.end() && r->is_string())
    origin.root_followed = r->get<std::string>() == "follows the feet";
  if (auto f = meta.find("feet"); f != meta.end() && f->is_string()) {  // "raw", "locked", "cleaned", "locked, cleaned"
    const std::string feet = f->get<std::string>();
    origin.feet_cleaned = feet.find("cleaned") != std::string::npos;
    origin.feet_locked = feet.find("locked") != std::string::npos;
  }
  return origin;
}

}  // namespace

std::string upright_warning(const Clip& clip, const std::string& where) {
  Eigen::Vector3f up = Eigen::Vector3f::Zero();
  for (int t = 0; t < clip.frames(); ++t)
    up += marker_at(clip.markers, t, Head) -
          0.5f * (marker_at(clip.markers, t, LHeel) + marker_at(clip.markers, t, RHeel));
  if (up.norm() > 0 && up.y() > 0.8f * up.norm()) return "";
  up /= std::max(up.norm(), 1e-9f);
  char text[256];
  std::snprintf(text, sizeof text,
                "%s: warning: the figure is not upright (head above the heels along "
                "(%.2f, %.2f, %.2f), not +y); for a BVH, try --up y or --up z",
                where.c_str(), up.x(), up.y(), up.z());
  return text;
}

Clip load_clip(const std::string& path, const LoadOptions& options, LoadNotes* notes) {
  // The rate asked for (every --fps option ends here) is held to the readers' own bounds.
  if (options.fps > 0 && !(options.fps >= limits::kMinFps && options.fps <= limits::kMaxFps))
    throw file_error(path, 0,
                     "cannot resample to " + number_text(options.fps) + " fps: the rate must be in [" +
                         number_text(limits::kMinFps) + ", " + number_text(limits::kMaxFps) + "]");
  const std::string ext = lower_extension(path);
  Clip clip;
  LoadNotes local_notes;
  LoadNotes& note = notes ? *notes : local_notes;
  if (ext == ".bvh") {
    const Bvh bvh = read_bvh(path);
    JointMap map;
    if (!options.joint_map.empty()) {
      map = read_joint_map(options.joint_map);
    } else if (auto detected = detect_joint_map(bvh)) {
      map = *detected;
    } else {
      throw file_error(path, 0,
                       "unrecognized skeleton (root " + quote_input(bvh.joints[0].name) +
                           "): pass a JSON joint map (--joint-map), see flow/exchange/retarget.h");
    }
    const UpAxis up = options.up != UpAxis::Auto ? options.up
                      : map.up != UpAxis::Auto   ? map.up
                                                 : detect_up_axis(bvh, map);
    note.up = up_axis_name(up);
    if (options.fps > 0) check_resampled_length(bvh.frames, bvh.fps(), options.fps, path);
    clip = retarget(bvh, map, options.fps, up);
  } else if (ext == ".npz" || ext == ".csv") {
    if (ext == ".csv") {
      clip = load_csv(path);
    } else {
      const NpzArchive archive = read_npz(path);
      if (archive.count("clips"))
        clip = load_edinburgh_npz(archive, path, options.clip_index);
      else if (archive.count("markers")) {
        clip = load_flowstep_npz(archive, path);
        note.origin = read_origin(archive);
      } else
        throw file_error(path, 0, "neither 'markers' (flowstep clip) nor 'clips' (Edinburgh) in the archive");
    }
    check_values(clip, path);
    if (options.fps > 0 && std::abs(options.fps - clip.fps) > 1e-3f * clip.fps) {
      check_resampled_length(clip.frames(), clip.fps, options.fps, path);
      clip.markers = resample_linear(clip.markers, clip.fps, options.fps);
      clip.unseen = resample_unseen(clip.unseen, clip.fps, options.fps);
      clip.controls.resize(0, 0);  // per-frame units change with the rate: recomputed on demand
      clip.fps = options.fps;
    }
  } else {
    throw file_error(path, 0, "unsupported file type '" + ext + "' (expected .bvh, .npz or .csv)");
  }
  if (std::string warning = upright_warning(clip, path); !warning.empty()) note.warnings.push_back(std::move(warning));
  return clip;
}

// ---------------------------------------------------------------- saving and metadata
NpyArray clip_metadata(float fps, const ClipOrigin& origin) {
  nlohmann::json meta = {
      {"format", "flowstep-clip"},
      {"flowstep_version", kFlowstepVersion},
      {"markers_unit", "m"},
      {"up", "y"},
      {"fps", fps},
      {"controls", {"forward m/frame", "sideways m/frame", "turn rad/frame"}},
      {"model", origin.model},
      {"feet", origin.feet_locked && origin.feet_cleaned ? "locked, cleaned"
               : origin.feet_locked                      ? "locked"
               : origin.feet_cleaned                     ? "cleaned"
                                                         : "raw"},
  };
  if (!origin.model.empty()) meta["root"] = origin.root_followed ? "follows the feet" : "integrates the controls";
  return npy_from_bytes(meta.dump());
}

void save_clip_npz(const std::string& path, const Clip& clip, const ClipOrigin& origin) {
  const int frames = clip.frames();
  if (frames < 1 || clip.markers.rows() != kPoseDim) throw file_error(path, 0, "refusing to save an empty clip");
  Eigen::MatrixXf controls = clip.controls;
  if (controls.rows() != kControlDim || controls.cols() != frames) controls = to_features(clip).controls;
  Eigen::MatrixXf markers = clip.markers;
  for (size_t t = 0; t < clip.unseen.size() && t < size_t(frames); ++t)  // gaps go back out as NaN
    for (int m = 0; m < kMarkers; ++m)
      if (clip.unseen[t][m]) markers.block<3, 1>(3 * m, t).setConstant(std::numeric_limits<float>::quiet_NaN());
  NpzArchive archive;
  archive["markers"] = npy_from_floats({frames, kMarkers, 3}, markers.data());
  archive["controls"] = npy_from_floats({frames, kControlDim}, controls.data());
  archive["fps"] = npy_from_floats({}, &clip.fps);
  archive["metadata"] = clip_metadata(clip.fps, origin);
  write_npz(path, archive);
}

}  // namespace flow
