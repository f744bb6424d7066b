// viewer_take.cpp — writing a recorded take: NPZ (flowstep's clip layout plus the mask and the
// log-likelihood), CSV and BVH. All atomic.
#include "app/viewer/viewer.h"

#include "flow/core/error.h"
#include "flow/exchange/clip_export.h"
#include "flow/exchange/clip_io.h"
#include "flow/io/atomic_write.h"
#include "flow/io/npz.h"
#include "flow/io/output_path.h"
#include "flow/motion/foot_cleanup.h"

#include <algorithm>
#include <cmath>
#include <ostream>

namespace app {

void export_take(const Take& take, const std::string& path) {
  const std::string ext = flow::lower_extension(path);
  if (ext == ".csv")
    export_take_csv(take, path);
  else if (ext == ".bvh")
    export_take_bvh(take, path);
  else if (ext == ".npz")
    export_take_npz(take, path);
  else
    throw flow::file_error(path, 0, "unsupported take type '" + ext + "' (expected .npz, .csv or .bvh)");
}

void export_take_npz(const Take& take, const std::string& path) {
  if (take.frames < 1) throw flow::file_error(path, 0, "the take is empty (nothing was recorded)");
  const int64_t t = take.frames;
  const float fps = kModelFps;
  flow::NpzArchive archive;
  archive["markers"] = flow::npy_from_floats({t, flow::kMarkers, 3}, take.markers.data());
  archive["controls"] = flow::npy_from_floats({t, flow::kControlDim}, take.controls.data());
  archive["fps"] = flow::npy_from_floats({}, &fps);
  archive["log_likelihood"] = flow::npy_from_floats({t}, take.log_likelihood.data());
  archive["metadata"] = flow::clip_metadata(fps, {take.model, take.feet_cleaned, take.feet_locked, take.root_followed});
  flow::NpyArray missing;
  missing.dtype = "|u1";
  missing.shape = {t, flow::kMarkers};
  missing.bytes = take.missing;
  archive["missing"] = std::move(missing);
  flow::write_npz(path, archive);
}

void export_take_csv(const Take& take, const std::string& path) {
  if (take.frames < 1) throw flow::file_error(path, 0, "the take is empty (nothing was recorded)");
  flow::write_file_atomically(path, [&](std::ostream& out) {
    out << flow::clip_csv_header(true) << ",log_likelihood,missing\n";
    for (int f = 0; f < take.frames; ++f) {
      out << f << ',' << f / kModelFps;
      for (int i = 0; i < flow::kPoseDim; ++i) out << ',' << take.markers[f * flow::kPoseDim + i];
      for (int i = 0; i < 3; ++i) out << ',' << take.controls[f * 3 + i];
      const float ll = take.log_likelihood[f];
      out << ',' << (std::isfinite(ll) ? std::to_string(ll) : "") << ',';
      for (int j = 0; j < flow::kMarkers; ++j) out << (take.missing[f * flow::kMarkers + j] ? '1' : '0');
      out << '\n';
    }
  });
}

flow::Clip take_clip(const Take& take) {
  flow::Clip clip;
  clip.fps = kModelFps;
  clip.markers = Eigen::Map<const Eigen::MatrixXf>(take.markers.data(), flow::kPoseDim, take.frames);
  clip.controls = Eigen::Map<const Eigen::MatrixXf>(take.controls.data(), flow::kControlDim, take.frames);
  return clip;
}

Take clean_feet_take(const Take& take) {
  if (take.frames < 1) return take;
  Take clean = take;
  const flow::Clip cleaned = flow::clean_feet(take_clip(take));
  std::copy(cleaned.markers.data(), cleaned.markers.data() + cleaned.markers.size(), clean.markers.begin());
  clean.feet_cleaned = true;
  return clean;
}

void export_take_bvh(const Take& take, const std::string& path) {
  if (take.frames < 1) throw flow::file_error(path, 0, "the take is empty (nothing was recorded)");
  flow::write_clip_bvh(path, take_clip(take));
}

}  // namespace app
