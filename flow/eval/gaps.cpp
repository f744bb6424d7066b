// gaps.cpp — one window of missing markers, filled by the models and by interpolation (see gaps.h).
//
// Contents:  interpolation · the clips and slices · running
#include "flow/eval/gaps.h"
#include "flow/eval/report_format.h"

#include "flow/core/error.h"
#include "flow/core/parallel_for.h"

#include <unsupported/Eigen/Splines>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace flow {
using namespace report_format;

const char* gap_fill_name(GapFill fill) {
  switch (fill) {
    case GapFill::Linear:
      return "linear";
    case GapFill::Spline:
      return "spline";
    case GapFill::ModelReverse:
      return "reverse";
    case GapFill::ModelForward:
      return "forward";
  }
  return "?";
}

// ---------------------------------------------------------------- interpolation
Eigen::MatrixXf interpolate_gap(const Eigen::MatrixXf& markers, const MarkerMask& mask, int first, int last,
                                GapFill fill, int spline_context) {
  const int n = int(markers.cols());
  if (first < 1 || last >= n || first >= last) throw Error("gap fill: the gap needs a complete frame on each side");
  Eigen::MatrixXf out = markers;
  // The observed frames the fill rests on: one each side (linear), or up to spline_context.
  const int context = fill == GapFill::Spline ? std::max(2, spline_context) : 1;
  std::vector<int> known;
  for (int t = std::max(0, first - context); t < first; ++t) known.push_back(t);
  for (int t = last; t < std::min(n, last + context); ++t) known.push_back(t);
  const double t0 = known.front(), span = known.back() - t0;
  for (int j = 0; j < kMarkers; ++j) {
    if (!mask[size_t(j)]) continue;
    if (fill == GapFill::Spline && known.size() > 3) {
      Eigen::MatrixXd points(3, Eigen::Index(known.size()));
      Eigen::RowVectorXd at(Eigen::Index(known.size()));
      for (size_t k = 0; k < known.size(); ++k) {
        points.col(Eigen::Index(k)) = marker_at(markers, known[k], j).cast<double>();
        at[Eigen::Index(k)] = (known[k] - t0) / span;
      }
      const auto spline = Eigen::SplineFitting<Eigen::Spline<double, 3>>::Interpolate(points, 3, at);
      for (int t = first; t < last; ++t) out.block<3, 1>(3 * j, t) = spline((t - t0) / span).cast<float>();
    } else {
      const Eigen::Vector3f a = marker_at(markers, first - 1, j), b = marker_at(markers, last, j);
      for (int t = first; t < last; ++t) {
        const float u = float(t - first + 1) / float(last - first + 1);
        out.block<3, 1>(3 * j, t) = (1 - u) * a + u * b;
      }
    }
  }
  return out;
}

namespace {

// ---------------------------------------------------------------- the clips and slices
struct Slice {
  int clip = 0, begin = 0, gap_first = 0, gap_last = 0;  // clip frames; the slice is [begin, gap_last + T_h)
};

Slice slice_for(const Evaluation& eval, int clip, int gap, int history) {
  const int frames = eval.clips[size_t(clip)].world.frames();
  Slice s;
  s.clip = clip;
  s.gap_first = (frames - gap) / 2;
  s.gap_last = s.gap_first + gap;
  s.begin = s.gap_first - history;
  return s;
}

double fill_error(const Eigen::MatrixXf& filled, const Eigen::MatrixXf& truth, const MarkerMask& mask, int first,
                  int last, int offset) {
  double sum = 0;
  int n = 0;
  for (int t = first; t < last; ++t)
    for (int j = 0; j < kMarkers; ++j)
      if (mask[size_t(j)]) sum += (marker_at(filled, t - offset, j) - marker_at(truth, t, j)).norm(), ++n;
  return n ? sum / n : 0;
}

}  // namespace

// ---------------------------------------------------------------- running
GapStudy run_gaps(const Evaluation& eval, const GapOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  GapStudy study;
  study.options = options;
  for (const std::string& text : options.missing) {
    MissingConfig config{text, parse_markers(text)};
    if (count_missing(config.mask) == 0) throw Error("gaps: '" + text + "' leaves no marker missing");
    study.configs.push_back(config);
  }
  std::vector<int> gaps;
  for (const float s : options.seconds) {
    const int frames = int(std::lround(s * eval.fps));
    if (frames < 1) throw Error("gaps: a gap of " + std::to_string(s) + " s is under one frame");
    gaps.push_back(frames);
  }
  // Gap lengths that no clip can hold (a gap, T_h frames and a frame each side) are left out.
  const int history = eval.history;
  int longest_clip = 0;
  for (const EvalClip& c : eval.clips) longest_clip = std::max(longest_clip, c.world.frames());
  gaps.erase(std::remove_if(gaps.begin(), gaps.end(), [&](int g) { return g + 2 * history + 2 > longest_clip; }),
             gaps.end());
  if (gaps.empty() || study.configs.empty()) return study;
  const int longest = *std::max_element(gaps.begin(), gaps.end());
  std::vector<int> long_enough;
  for (int c = 0; c < int(eval.clips.size()); ++c)
    if (eval.clips[size_t(c)].world.frames() >= longest + 2 * history + 2) long_enough.push_back(c);
  const int count = options.clips > 0 ? std::min(options.clips, int(long_enough.size())) : int(long_enough.size());
  for (int i = 0; i < count; ++i) study.clips.push_back(long_enough[size_t(int64_t(i) * long_enough.size() / count)]);

  // Results in order; each (config, gap, model, mode) is one batched reconstruction.
  struct Job {
    size_t result;
    int config, gap, model;
    FillMode mode;
  };
  std::vector<Job> jobs;
  for (int c = 0; c < int(study.configs.size()); ++c)
    for (const int gap : gaps) {
      for (const GapFill fill : {GapFill::Linear, GapFill::Spline}) {
        GapResult r{c, gap, fill, -1, 0, 0, 0};
        double sum = 0;
        for (const int clip : study.clips) {
          const Slice s = slice_for(eval, clip, gap, history);
          const Eigen::MatrixXf& truth = eval.clips[size_t(clip)].world.markers;
          const Eigen::MatrixXf filled = interpolate_gap(truth, study.configs[size_t(c)].mask, s.gap_first, s.gap_last,
                                                         fill, options.spline_context);
          const double e = fill_error(filled, truth, study.configs[size_t(c)].mask, s.gap_first, s.gap_last, 0);
          sum += e;
          r.max_mm = std::max(r.max_mm, 1000 * e);
        }
        r.error_mm = 1000 * sum / double(study.clips.size());
        study.results.push_back(r);
      }
      for (int m = 0; m < int(eval.models.size()); ++m)
        for (const FillMode mode : {FillMode::Reverse, FillMode::Forward}) {
          jobs.push_back({study.results.size(), c, gap, m, mode});
          study.results.push_back(
              {c, gap, mode == FillMode::Reverse ? GapFill::ModelReverse : GapFill::ModelForward, m, 0, 0, 0});
        }
    }

  parallel_for(int(jobs.size()), eval.threads, [&](int i) {
    const Job& job = jobs[size_t(i)];
    const MarkerMask& mask = study.configs[size_t(job.config)].mask;
    std::vector<Clip> slices;
    std::vector<std::vector<MarkerMask>> missing;
    std::vector<Slice> where;
    for (const int clip : study.clips) {
      const Slice s = slice_for(eval, clip, job.gap, history);
      where.push_back(s);
      slices.push_back(clip_span(eval.clips[size_t(clip)].world, s.begin, s.gap_last + history));
      missing.push_back(missing_on_frames(mask, slices.back().frames(), s.gap_first - s.begin, s.gap_last - s.begin));
    }
    ReconstructOptions options;
    options.mode = job.mode;
    options.anchor = false;  // the paper's fills
    const std::vector<Reconstruction> filled =
        reconstruct(eval.models[size_t(job.model)].model, slices, missing, options);
    GapResult& r = study.results[job.result];
    double sum = 0;
    for (size_t k = 0; k < filled.size(); ++k) {
      const Slice& s = where[k];
      const double e = fill_error(filled[k].clip.markers, eval.clips[size_t(s.clip)].world.markers, mask, s.gap_first,
                                  s.gap_last, s.begin);
      sum += e;
      r.max_mm = std::max(r.max_mm, 1000 * e);
      r.diverged += filled[k].diverged_at >= 0;
    }
    r.error_mm = 1000 * sum / double(filled.size());
  });
  for (const Job& job : jobs) study.filled_frames += (long long)(job.gap + 2 * history) * (long long)study.clips.size();
  study.run_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return study;
}

// ---------------------------------------------------------------- report
namespace {

const GapResult* find_result(const GapStudy& study, int config, int gap, GapFill fill, int model) {
  for (const GapResult& r : study.results)
    if (r.config == config && r.gap_frames == gap && r.fill == fill && r.model == model) return &r;
  return nullptr;
}

}  // namespace

std::string gaps_markdown(const Evaluation& eval, const GapStudy& study) {
  std::string md = "## Real gaps — one window of missing markers, models against interpolation\n\n";
  if (study.clips.empty()) return md + "Not run.\n";
  std::vector<int> gaps;
  for (const GapResult& r : study.results)
    if (std::find(gaps.begin(), gaps.end(), r.gap_frames) == gaps.end()) gaps.push_back(r.gap_frames);
  md += "The markers go missing on one window in the middle of each of " + std::to_string(study.clips.size()) +
        " test clips (every clip long enough for the longest gap, the same clips for every length), complete frames "
        "on both sides. Mean distance of the filled markers to the truth over the gap (mm); linear: straight lines "
        "between the frames either side; spline: a cubic B-spline through " +
        std::to_string(study.options.spline_context) +
        " frames on each side (Eigen SplineFitting); the models fill a slice of T_h frames, the gap and T_h frames, "
        "over the reversed slice (reverse, the paper's) or forward. Best per line in **bold**. " +
        fixed(study.run_seconds, 1) + " s.\n\n";
  for (int c = 0; c < int(study.configs.size()); ++c) {
    md += "**" + study.configs[size_t(c)].name + "** (" + format_markers(study.configs[size_t(c)].mask) +
          ")\n\n| gap | frames | linear | spline |";
    for (const EvalModel& m : eval.models) md += " " + m.name + " reverse | " + m.name + " forward |";
    md += "\n|---|--:|--:|--:|";
    for (size_t m = 0; m < eval.models.size(); ++m) md += "--:|--:|";
    md += "\n";
    int crossover = -1;
    for (const int gap : gaps) {
      std::vector<const GapResult*> line = {find_result(study, c, gap, GapFill::Linear, -1),
                                            find_result(study, c, gap, GapFill::Spline, -1)};
      for (int m = 0; m < int(eval.models.size()); ++m)
        for (const GapFill fill : {GapFill::ModelReverse, GapFill::ModelForward})
          line.push_back(find_result(study, c, gap, fill, m));
      double best = INFINITY, best_model = INFINITY;
      for (size_t k = 0; k < line.size(); ++k)
        if (line[k]) {
          best = std::min(best, std::round(line[k]->error_mm * 10) / 10);
          if (k >= 2) best_model = std::min(best_model, line[k]->error_mm);
        }
      const double best_baseline = std::min(line[0]->error_mm, line[1]->error_mm);
      if (crossover < 0 && best_model < best_baseline) crossover = gap;
      md += "| " + fixed(gap / eval.fps, 1) + " s | " + std::to_string(gap) + " |";
      for (const GapResult* r : line) {
        const std::string text =
            r ? fixed(r->error_mm, 1) + (r->diverged ? " (" + std::to_string(r->diverged) + " div.)" : "") : "—";
        md += " " + (r && std::round(r->error_mm * 10) / 10 <= best ? "**" + text + "**" : text) + " |";
      }
      md += "\n";
    }
    md += "\n" +
          (crossover < 0 ? std::string("Interpolation is the better fill at every gap length measured here.")
                         : "The best model beats both interpolations from a gap of " + fixed(crossover / eval.fps, 1) +
                               " s (" + std::to_string(crossover) + " frames at " + fixed(eval.fps, 1) + " fps) on.") +
          "\n\n";
  }
  return md;
}

nlohmann::json gaps_json(const Evaluation& eval, const GapStudy& study) {
  nlohmann::json clips = nlohmann::json::array(), configs = nlohmann::json::array(), results = nlohmann::json::array();
  for (const int c : study.clips) clips.push_back(eval.clips[size_t(c)].name);
  for (const MissingConfig& c : study.configs)
    configs.push_back({{"name", c.name}, {"markers", format_markers(c.mask)}});
  for (const GapResult& r : study.results)
    results.push_back(
        {{"config", study.configs[size_t(r.config)].name},
         {"gap_frames", r.gap_frames},
         {"gap_s", r.gap_frames / eval.fps},
         {"fill", gap_fill_name(r.fill)},
         {"model", r.model >= 0 ? nlohmann::json(eval.models[size_t(r.model)].name) : nlohmann::json(nullptr)},
         {"error_mm", r.error_mm},
         {"max_clip_mm", r.max_mm},
         {"diverged", r.diverged}});
  return {{"clips", clips},
          {"configs", configs},
          {"spline_context", study.options.spline_context},
          {"run_s", study.run_seconds},
          {"results", results}};
}

}  // namespace flow
