// protocol.cpp — the paper's reconstruction protocol (see protocol.h).
#include "flow/eval/protocol.h"
#include "flow/eval/report_format.h"

#include "flow/core/error.h"
#include "flow/core/parallel_for.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace flow {
using namespace report_format;

ProtocolStudy run_protocol(const Evaluation& eval) {
  const auto start = std::chrono::steady_clock::now();
  ProtocolStudy study;
  study.past_frames = eval.history;
  study.future_frames = eval.options.protocol_future_frames;
  std::vector<const Row*> rows;
  for (const Row& row : eval.rows)
    if (row.spec.task == Task::Generation && row.spec.config > 0) {
      rows.push_back(&row);
      study.results.push_back({row.spec.model, row.spec.config, 0, 0, 0, 0, 0});
    }
  parallel_for(int(rows.size()), eval.threads, [&](int i) {
    const Row& row = *rows[size_t(i)];
    const MarkerMask& mask = eval.configs[size_t(row.spec.config)].mask;
    const int past = study.past_frames;
    std::vector<Clip> sequences;
    std::vector<std::vector<MarkerMask>> missing;
    for (const ClipScore& score : row.seeds.at(0)) {
      if (score.future.cols() == 0) throw Error("protocol: " + row.spec.id + " kept no generated future");
      const Clip& truth = eval.clips[size_t(score.clip)].world;
      const int future = int(score.future.cols());
      Clip sequence;
      sequence.fps = truth.fps;
      sequence.markers.resize(kPoseDim, past + future);
      sequence.markers << truth.markers.leftCols(past), score.future;
      sequence.controls = truth.controls.leftCols(past + future);
      sequences.push_back(std::move(sequence));
      missing.push_back(missing_on_frames(mask, past + future, 0, past));
    }
    ReconstructOptions options;
    options.anchor = false;  // the paper's procedure
    const std::vector<Reconstruction> filled =
        reconstruct(eval.models[size_t(row.spec.model)].model, sequences, missing, options);
    ProtocolResult& r = study.results[size_t(i)];
    double error = 0, squared = 0, sigma = 0;
    long long markers = 0, entries = 0;
    for (size_t k = 0; k < filled.size(); ++k) {
      const int c = row.seeds[0][k].clip;
      const Clip& truth = eval.clips[size_t(c)].world;
      Clip filled_past;
      filled_past.fps = truth.fps;
      filled_past.markers = filled[k].clip.markers.leftCols(past);
      for (int t = 0; t < past; ++t)
        for (int j = 0; j < kMarkers; ++j)
          if (mask[size_t(j)])
            error += (marker_at(filled_past.markers, t, j) - marker_at(truth.markers, t, j)).norm(), ++markers;
      const BoneStats bones = bone_stats(filled_past, eval.clips[size_t(c)].bone_lengths);
      squared += bones.rmse * bones.rmse * past * kBones;
      entries += past * kBones;
      sigma += bones.sigma;
      r.diverged += filled[k].diverged_at >= 0;
      ++r.clips;
    }
    r.fill_error_mm = markers ? 1000 * error / double(markers) : NAN;
    r.bone_rmse = entries ? std::sqrt(squared / double(entries)) : NAN;
    r.bone_sigma = r.clips ? sigma / r.clips : NAN;
  });
  study.run_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return study;
}

std::string protocol_markdown(const Evaluation& eval, const ProtocolStudy& study) {
  std::string md = "## Table V — the paper's reconstruction protocol\n\n";
  md += "The configuration's markers missing from the first " + std::to_string(study.past_frames) +
        " frames (the history); the future generated from that past (the generation row, seed 0; first " +
        std::to_string(study.future_frames) +
        " frames); that sequence and its controls reversed and the model run over it to fill the missing past. "
        "Scored on the filled past: filled-marker error against the truth and bone lengths against the clip's own.\n\n"
        "| missing | model | filled-past error (mm) | bone RMSE (mm) | bone σ (mm) | diverged "
        "|\n|---|---|--:|--:|--:|--:|\n";
  for (int c = 1; c < int(eval.configs.size()); ++c) {
    double best_error = INFINITY, best_rmse = INFINITY, best_sigma = INFINITY;
    for (const ProtocolResult& r : study.results)
      if (r.config == c) {
        best_error = std::min(best_error, std::round(r.fill_error_mm * 10) / 10);
        best_rmse = std::min(best_rmse, std::round(r.bone_rmse * 1e5) / 100);
        best_sigma = std::min(best_sigma, std::round(r.bone_sigma * 1e5) / 100);
      }
    bool first = true;
    for (const ProtocolResult& r : study.results) {
      if (r.config != c) continue;
      const double error = std::round(r.fill_error_mm * 10) / 10, rmse = std::round(r.bone_rmse * 1e5) / 100,
                   sigma = std::round(r.bone_sigma * 1e5) / 100;
      const auto bold = [](double v, double best, int decimals) {
        return v <= best ? "**" + fixed(v, decimals) + "**" : fixed(v, decimals);
      };
      md += "| " + (first ? eval.configs[size_t(c)].name : std::string()) + " | " + eval.models[size_t(r.model)].name +
            " | " + bold(error, best_error, 1) + " | " + bold(rmse, best_rmse, 2) + " | " + bold(sigma, best_sigma, 2) +
            " | " + std::to_string(r.diverged) + " |\n";
      first = false;
    }
  }
  return md + "\n";
}

nlohmann::json protocol_json(const Evaluation& eval, const ProtocolStudy& study) {
  nlohmann::json results = nlohmann::json::array();
  for (const ProtocolResult& r : study.results)
    results.push_back({{"model", eval.models[size_t(r.model)].name},
                       {"config", eval.configs[size_t(r.config)].name},
                       {"fill_error_mm", r.fill_error_mm},
                       {"bone_rmse", r.bone_rmse},
                       {"bone_sigma", r.bone_sigma},
                       {"clips", r.clips},
                       {"diverged", r.diverged}});
  return {{"past_frames", study.past_frames},
          {"future_frames", study.future_frames},
          {"run_s", study.run_seconds},
          {"results", results}};
}

}  // namespace flow
