// evaluation.cpp — the experiment: inputs, the plan of rows and work items, running, aggregation
// (see evaluation.h).
//
// Contents:  helpers · loading · scoring one clip · the work items · running · aggregation
#include "flow/eval/evaluation.h"

#include "flow/core/error.h"
#include "flow/core/parallel_for.h"
#include "flow/exchange/clip_io.h"
#include "flow/exchange/dataset.h"
#include "flow/io/atomic_write.h"
#include "flow/model/generator.h"
#include "flow/model/model_file.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <mutex>
#include <numeric>
#include <sstream>
#include <thread>

namespace fs = std::filesystem;

namespace flow {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------- helpers
double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Generation seed of (seed index, clip): distinct streams for every pair.
uint64_t stream_seed(int seed, int clip) { return (uint64_t(seed) << 32) ^ uint64_t(clip) ^ 0x5eedf10e0000ull; }

// ---------------------------------------------------------------- loading
// The split file's clips as full paths, in file order.
std::vector<std::string> read_test_split(const std::string& split_file, const std::string& data_dir) {
  std::vector<std::string> paths = read_split_file(split_file, data_dir);
  for (std::string& path : paths) path = (fs::path(data_dir) / path).string();
  if (paths.empty()) throw file_error(split_file, 0, "lists no clips");
  return paths;
}

int variant_order(Variant v) { return v == Variant::MG ? 0 : v == Variant::SMG ? 1 : 2; }

std::vector<EvalModel> load_models(const std::string& dir) {
  if (!fs::is_directory(dir)) throw file_error(dir, 0, "not a folder");
  std::vector<EvalModel> models;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file() && entry.path().extension() == ".safetensors")
      models.push_back({entry.path().stem().string(), entry.path().string(), load_model(entry.path().string())});
  if (models.empty()) throw file_error(dir, 0, "no *.safetensors models");
  std::sort(models.begin(), models.end(), [](const EvalModel& a, const EvalModel& b) {
    const int va = variant_order(a.model.variant), vb = variant_order(b.model.variant);
    return va != vb ? va < vb : a.name < b.name;
  });
  for (EvalModel& m : models) {  // named by variant unless two share it
    const int same = int(std::count_if(models.begin(), models.end(),
                                       [&](const EvalModel& o) { return o.model.variant == m.model.variant; }));
    if (same == 1) m.name = variant_name(m.model.variant);
    if (std::abs(m.model.fps - models[0].model.fps) > 1e-3f)
      throw file_error(m.path, 0,
                       "runs at " + std::to_string(m.model.fps) + " fps, " + models[0].path + " at " +
                           std::to_string(models[0].model.fps) + ": the models must share a frame rate");
  }
  return models;
}

// `count` of n items evenly spaced (all when count <= 0 or >= n).
std::vector<int> evenly_spaced(int n, int count) {
  std::vector<int> picked;
  if (count <= 0 || count >= n) count = n;
  for (int i = 0; i < count; ++i) picked.push_back(int(int64_t(i) * n / count));
  return picked;
}

// ---------------------------------------------------------------- scoring one clip
FootstepOptions literal_of(FootstepOptions o) {
  o.median_s = o.min_step_s = 0;
  return o;
}

Clip span_of(const Clip& clip, int first) {
  Clip span;
  span.fps = clip.fps;
  span.markers = clip.markers.rightCols(clip.frames() - first);
  return span;
}

// Footstep and bone statistics of a scored span against the clip's own mean bone lengths. Skating
// counts the first `live_frames` only (all when negative): a diverged sequence holds its last pose,
// still feet that never landed, so a row of such clips reads "no contacts", not the best skating.
ClipScore score_span(const Evaluation& eval, int clip, const Clip& span, int live_frames = -1) {
  ClipScore s;
  s.clip = clip;
  s.frames = span.frames();
  s.steps = footstep_stats(span, eval.options.footsteps);
  s.steps_literal = footstep_stats(span, literal_of(eval.options.footsteps));
  if (live_frames < 0 || live_frames >= span.frames()) {
    for (const int heel : {LHeel, RHeel}) add(s.skate, foot_contacts(span, heel, eval.options.contacts));
  } else if (live_frames >= 2) {
    Clip live;
    live.fps = span.fps;
    live.markers = span.markers.leftCols(live_frames);
    for (const int heel : {LHeel, RHeel}) add(s.skate, foot_contacts(live, heel, eval.options.contacts));
  }
  const Eigen::VectorXf& reference = eval.clips[size_t(clip)].bone_lengths;
  s.bones = bone_stats(span, reference);
  s.heel_speed[0] = horizontal_speed(span.markers, LHeel, span.fps);
  s.heel_speed[1] = horizontal_speed(span.markers, RHeel, span.fps);
  const Eigen::ArrayXXf error = bone_lengths(span.markers).array().colwise() - reference.array();
  const Eigen::ArrayXf per_frame = error.square().colwise().sum();
  s.squared_bone_error = double(per_frame.cast<double>().sum());
  for (int t = 0; t < s.frames; ++t) s.bone_rmse_over_time.push_back(std::sqrt(per_frame[t] / kBones));
  s.log_likelihood = s.truth_log_likelihood = kNaN;
  return s;
}

double finite_mean(const Eigen::VectorXf& v, int first) {
  double sum = 0;
  int n = 0;
  for (int i = std::max(first, 0); i < v.size(); ++i)
    if (std::isfinite(v[i])) sum += v[i], ++n;
  return n ? sum / n : kNaN;
}

void save_scored(const Evaluation& eval, const RowSpec& row, int seed, const Clip& span, ClipScore& score) {
  if (eval.options.save_clips_dir.empty()) return;
  score.saved_path = (fs::path(eval.options.save_clips_dir) / row_folder(row.id) / ("seed" + std::to_string(seed)) /
                      (eval.clips[size_t(score.clip)].name + ".npz"))
                         .string();
  save_clip_npz(score.saved_path, span);
}

// ---------------------------------------------------------------- the work items
struct WorkItem {
  int row = 0, seed = 0;
  std::vector<int> clips;  // a chunk of similar lengths
  long long cost = 0;      // frames to produce (progress and scheduling)
};

void run_ground_truth(Evaluation& eval, const WorkItem& item) {
  Row& row = eval.rows[size_t(item.row)];
  for (int c : item.clips) {
    const Clip span = span_of(eval.clips[size_t(c)].world, eval.history);
    ClipScore score = score_span(eval, c, span);
    save_scored(eval, row.spec, item.seed, span, score);
    row.seeds[size_t(item.seed)][size_t(c)] = std::move(score);
  }
}

void run_generation(Evaluation& eval, const WorkItem& item) {
  Row& row = eval.rows[size_t(item.row)];
  const FlowModel& model = eval.models[size_t(row.spec.model)].model;
  const MarkerMask& mask = eval.configs[size_t(row.spec.config)].mask;
  const int history = model.history(), first = eval.history, batch = int(item.clips.size());

  GeneratorOptions options;
  options.temperature = eval.options.temperature;
  Generator gen = make_generator(model, batch, options);
  int longest = 0;
  for (int b = 0; b < batch; ++b) {
    const Features& f = eval.clips[size_t(item.clips[size_t(b)])].features;
    // Seeded with the T_h frames just before the scored span, so every model starts at frame `first`.
    const RootState root = integrate_controls(f.start, f.controls.leftCols(first - history + 1)).back();
    set_missing(gen, b, mask);
    start(gen, b, f.poses.middleCols(first - history, history), f.controls.middleCols(first - history, history), root,
          stream_seed(item.seed, item.clips[size_t(b)]));
    longest = std::max(longest, f.frames());
  }

  std::vector<Clip> spans(static_cast<size_t>(batch));
  std::vector<double> ll_sum(size_t(batch), 0);
  std::vector<int> ll_count(size_t(batch), 0);
  for (int b = 0; b < batch; ++b) {
    spans[size_t(b)].fps = model.fps;
    spans[size_t(b)].markers.resize(kPoseDim, eval.clips[size_t(item.clips[size_t(b)])].features.frames() - first);
  }
  std::vector<FootLock> locks(eval.options.lock_feet ? size_t(batch) : 0, make_foot_lock(model.fps));
  Eigen::MatrixXf controls(kControlDim, batch);
  for (int t = first; t < longest; ++t) {
    for (int b = 0; b < batch; ++b) {  // a clip that has ended repeats its last control, unscored
      const Features& f = eval.clips[size_t(item.clips[size_t(b)])].features;
      controls.col(b) = f.controls.col(std::min(t, f.frames() - 1));
    }
    step(gen, controls, locks);
    for (int b = 0; b < batch; ++b) {
      if (t - first >= spans[size_t(b)].frames()) continue;
      spans[size_t(b)].markers.col(t - first) = gen.world.col(b);
      if (std::isfinite(gen.log_likelihood[b])) ll_sum[size_t(b)] += gen.log_likelihood[b], ++ll_count[size_t(b)];
    }
  }

  // The model's likelihood of the truth under the same history, once per row (it has no seed).
  std::vector<Eigen::VectorXf> truth;
  if (item.seed == 0) {
    std::vector<Features> chunk;
    for (int c : item.clips) chunk.push_back(eval.clips[size_t(c)].features);
    truth = score(model, chunk, mask);
  }
  for (int b = 0; b < batch; ++b) {
    const int c = item.clips[size_t(b)];
    const int diverged = gen.diverged_at[size_t(b)];
    ClipScore score = score_span(eval, c, spans[size_t(b)], diverged);
    score.log_likelihood = ll_count[size_t(b)] ? ll_sum[size_t(b)] / ll_count[size_t(b)] : kNaN;
    if (!truth.empty()) score.truth_log_likelihood = finite_mean(truth[size_t(b)], first);
    if (diverged >= 0 && diverged < spans[size_t(b)].frames()) score.diverged_at = first + diverged;
    if (item.seed == 0 && row.spec.config > 0)
      score.future =
          spans[size_t(b)].markers.leftCols(std::min(eval.options.protocol_future_frames, spans[size_t(b)].frames()));
    save_scored(eval, row.spec, item.seed, spans[size_t(b)], score);
    row.seeds[size_t(item.seed)][size_t(c)] = std::move(score);
  }
}

void run_reconstruction(Evaluation& eval, const WorkItem& item) {
  Row& row = eval.rows[size_t(item.row)];
  const FlowModel& model = eval.models[size_t(row.spec.model)].model;
  const MarkerMask& mask = eval.configs[size_t(row.spec.config)].mask;
  std::vector<Clip> clips;
  std::vector<std::vector<MarkerMask>> missing;
  for (int c : item.clips) {
    clips.push_back(eval.clips[size_t(c)].world);
    missing.push_back(missing_on_frames(mask, clips.back().frames(), 0, clips.back().frames()));
  }
  ReconstructOptions options;
  options.mode = row.spec.fill;
  options.anchor = row.spec.anchor;
  options.temperature = eval.options.fill_temperature;
  options.seed = stream_seed(item.seed, item.clips.front());
  const std::vector<Reconstruction> filled = reconstruct(model, clips, missing, options);

  for (size_t b = 0; b < item.clips.size(); ++b) {
    const int c = item.clips[b];
    const Clip& truth = clips[b];
    const Clip span = span_of(filled[b].clip, eval.history);
    ClipScore score = score_span(eval, c, span);
    score.log_likelihood = finite_mean(filled[b].log_likelihood, 0);
    score.diverged_at = filled[b].diverged_at;
    for (int t = 0; t < truth.frames(); ++t)
      for (int j = 0; j < kMarkers; ++j)
        if (mask[size_t(j)]) {
          score.fill_error_sum += (marker_at(filled[b].clip.markers, t, j) - marker_at(truth.markers, t, j)).norm();
          ++score.fill_count;
        }
    save_scored(eval, row.spec, item.seed, span, score);
    row.seeds[size_t(item.seed)][size_t(c)] = std::move(score);
  }
}

// ---------------------------------------------------------------- running
void plan_rows(Evaluation& eval) {
  eval.rows.clear();
  eval.rows.push_back({{Task::GroundTruth, -1, 0, FillMode::Reverse, false, "gt"}, {}, {}});
  for (int m = 0; m < int(eval.models.size()); ++m) {
    const std::string& model = eval.models[size_t(m)].name;
    for (int c = 0; c < int(eval.configs.size()); ++c)
      eval.rows.push_back({{Task::Generation, m, c, FillMode::Reverse, false,
                            "generation/" + model + "/" + eval.configs[size_t(c)].name},
                           {},
                           {}});
    if (eval.options.generation_only) continue;
    // The paper's fills (reverse, forward), then the product's: reverse with anchored holes.
    const std::pair<FillMode, bool> fills[] = {
        {FillMode::Reverse, false}, {FillMode::Forward, false}, {FillMode::Reverse, true}};
    for (const auto& [fill, anchor] : fills)
      for (int c = 1; c < int(eval.configs.size()); ++c)
        eval.rows.push_back({{Task::Reconstruction, m, c, fill, anchor,
                              "reconstruction/" + model + "/" + eval.configs[size_t(c)].name + "/" +
                                  fill_mode_name(fill) + (anchor ? "-anchored" : "")},
                             {},
                             {}});
  }
}

int seeds_of(const Evaluation& eval, Task task) {
  if (task == Task::Generation) return eval.options.seeds;
  if (task == Task::Reconstruction && eval.options.fill_temperature > 0) return eval.options.seeds;
  return 1;  // the ground truth, and z = 0 reconstruction, are deterministic
}

std::vector<WorkItem> plan_work(Evaluation& eval) {
  std::vector<int> order(eval.clips.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return eval.clips[size_t(a)].world.frames() < eval.clips[size_t(b)].world.frames();
  });
  const int n = int(order.size()), chunks = (n + eval.options.batch - 1) / eval.options.batch;
  std::vector<std::vector<int>> chunk_clips(static_cast<size_t>(chunks));
  for (int i = 0; i < n; ++i) chunk_clips[size_t(int64_t(i) * chunks / n)].push_back(order[size_t(i)]);

  std::vector<WorkItem> items;
  for (int r = 0; r < int(eval.rows.size()); ++r) {
    Row& row = eval.rows[size_t(r)];
    const int seeds = seeds_of(eval, row.spec.task);
    row.seeds.assign(size_t(seeds), std::vector<ClipScore>(eval.clips.size()));
    for (int s = 0; s < seeds; ++s)
      for (const std::vector<int>& clips : chunk_clips) {
        WorkItem item{r, s, clips, 0};
        for (int c : clips) item.cost += eval.clips[size_t(c)].world.frames() - eval.history;
        if (row.spec.task == Task::Reconstruction) item.cost *= 2;  // a sample and a forward per frame
        if (row.spec.task == Task::Generation && s == 0) item.cost += item.cost / 2;  // and the scoring
        if (row.spec.task == Task::GroundTruth) item.cost = 1;
        items.push_back(std::move(item));
      }
    if (!eval.options.save_clips_dir.empty())
      for (int s = 0; s < seeds; ++s)
        fs::create_directories(fs::path(eval.options.save_clips_dir) / row_folder(row.spec.id) /
                               ("seed" + std::to_string(s)));
  }
  std::stable_sort(items.begin(), items.end(), [](const WorkItem& a, const WorkItem& b) { return a.cost > b.cost; });
  return items;
}

// ---------------------------------------------------------------- aggregation
Spread spread_of(std::vector<double> per_seed) {
  Spread s;
  s.per_seed = std::move(per_seed);
  const int n = int(s.per_seed.size());
  if (n == 0) return s;
  for (double v : s.per_seed) s.mean += v;
  s.mean /= n;
  for (double v : s.per_seed) s.std += (v - s.mean) * (v - s.mean);
  s.std = n > 1 ? std::sqrt(s.std / (n - 1)) : 0.0;
  return s;
}

// NaN-aware mean over clips of a per-clip value.
template <class Get>
double mean_over(const std::vector<ClipScore>& clips, const Get& get) {
  double sum = 0;
  int n = 0;
  for (const ClipScore& c : clips)
    if (std::isfinite(get(c))) sum += get(c), ++n;
  return n ? sum / n : kNaN;
}

}  // namespace

const char* task_name(Task task) {
  return task == Task::GroundTruth ? "ground_truth" : task == Task::Generation ? "generation" : "reconstruction";
}

std::string row_folder(const std::string& id) {
  std::string out = id;
  for (char& c : out)
    if (c == ':') c = '_';
  return out;
}

Evaluation load_evaluation(const EvalOptions& options) {
  if (options.seeds < 1) throw Error("--seeds must be at least 1, got " + std::to_string(options.seeds));
  if (options.batch < 1) throw Error("--batch must be at least 1, got " + std::to_string(options.batch));
  if (options.clips < 0) throw Error("--clips must not be negative, got " + std::to_string(options.clips));
  const auto start = std::chrono::steady_clock::now();
  Evaluation eval;
  eval.options = options;
  eval.threads = options.threads > 0 ? options.threads : std::max(1, int(std::thread::hardware_concurrency()));

  eval.configs.push_back({"complete", MarkerMask{}});
  for (const std::string& text : options.missing) {
    MissingConfig config{text, parse_markers(text)};
    if (count_missing(config.mask) == 0) throw Error("--missing '" + text + "' leaves no marker missing");
    eval.configs.push_back(config);
  }
  eval.models = load_models(options.models_dir);
  eval.fps = eval.models.front().model.fps;
  for (const EvalModel& m : eval.models) eval.history = std::max(eval.history, m.model.history());

  std::vector<std::string> paths = read_test_split(options.split_file, options.data_dir);
  std::sort(paths.begin(), paths.end(),
            [](const std::string& a, const std::string& b) { return fs::path(a).filename() < fs::path(b).filename(); });
  const std::vector<int> picked = evenly_spaced(int(paths.size()), options.clips);
  eval.clips.resize(picked.size());
  LoadOptions load;
  load.fps = eval.fps;
  parallel_for(int(picked.size()), eval.threads, [&](int i) {
    const std::string& path = paths[size_t(picked[size_t(i)])];
    EvalClip& clip = eval.clips[size_t(i)];
    clip.name = fs::path(path).stem().string();
    clip.world = load_clip(path, load);
    if (clip.world.frames() < eval.history + 2)
      throw file_error(path, 0,
                       "has " + std::to_string(clip.world.frames()) + " frames at " + std::to_string(eval.fps) +
                           " fps; the evaluation needs at least " + std::to_string(eval.history + 2) + " (T_h + 2)");
    clip.features = to_features(clip.world);
    clip.world.controls = clip.features.controls;
    clip.bone_lengths = mean_bone_lengths(span_of(clip.world, eval.history));
  });
  eval.vtol.clear();
  const FootstepOptions& f = options.footsteps;
  const int sweep = static_cast<int>(std::floor((f.vtol_max - f.vtol_min) / f.vtol_step + 1e-4)) + 1;
  for (int i = 0; i < sweep; ++i) eval.vtol.push_back(double(f.vtol_min + float(i) * f.vtol_step));
  eval.load_seconds = seconds_since(start);
  return eval;
}

void run_evaluation(Evaluation& eval) {
  const auto start = std::chrono::steady_clock::now();
  plan_rows(eval);
  const std::vector<WorkItem> items = plan_work(eval);
  long long total = 0;
  for (const WorkItem& item : items) total += item.cost;
  std::atomic<long long> done{0};
  std::mutex progress_mutex;
  parallel_for(int(items.size()), eval.threads, [&](int i) {
    const WorkItem& item = items[size_t(i)];
    switch (eval.rows[size_t(item.row)].spec.task) {
      case Task::GroundTruth:
        run_ground_truth(eval, item);
        break;
      case Task::Generation:
        run_generation(eval, item);
        break;
      case Task::Reconstruction:
        run_reconstruction(eval, item);
        break;
    }
    const long long now = done += item.cost;
    if (eval.options.progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      eval.options.progress(int(1000 * now / std::max(total, 1LL)), 1000);
    }
  });
  eval.generated_frames = 0;
  for (Row& row : eval.rows) {
    row.summary = summarize_row(eval, row);
    std::vector<double> ratio;
    for (const double v : row.summary.foot_skate.per_seed) ratio.push_back(v / eval.rows[0].summary.foot_skate.mean);
    row.summary.skate_ratio = spread_of(ratio);
    if (row.spec.task != Task::GroundTruth)
      for (const auto& seed : row.seeds)
        for (const ClipScore& c : seed) eval.generated_frames += c.frames;
  }
  eval.run_seconds = seconds_since(start);
}

namespace {

// One seed's footstep numbers over its clips, as if they were one recording: the summed curve, its
// peak, the first tolerance at 95 % of it, and the durations pooled over clips at that tolerance.
struct SeedFootsteps {
  double f_est = 0, vtol95 = 0, mu = 0, sigma = 0;
  std::vector<double> curve;
};

SeedFootsteps seed_footsteps(const Evaluation& eval, const std::vector<ClipScore>& clips,
                             FootstepStats ClipScore::*steps, const FootstepOptions& options) {
  SeedFootsteps out;
  out.curve.assign(eval.vtol.size(), 0.0);
  for (const ClipScore& c : clips) {
    out.f_est += (c.*steps).f_est;
    for (size_t i = 0; i < out.curve.size() && i < (c.*steps).curve.size(); ++i)
      out.curve[i] += (c.*steps).curve[i].count;
  }
  if (out.curve.empty()) return out;
  const double peak = *std::max_element(out.curve.begin(), out.curve.end());
  const size_t at95 = size_t(
      std::find_if(out.curve.begin(), out.curve.end(), [&](double n) { return n >= 0.95 * peak; }) - out.curve.begin());
  const float row_vtol = options.vtol_min + float(at95) * options.vtol_step;  // as metrics.cpp makes it
  out.vtol95 = row_vtol;

  // Durations pooled over clips at the row's tolerance: a one-point sweep counts exactly there.
  FootstepOptions at = options;
  at.vtol_min = at.vtol_max = row_vtol;
  FootstepStats one;
  double n = 0, sum = 0, sum_sq = 0;
  for (const ClipScore& c : clips) {
    if (c.heel_speed[0].empty()) continue;
    footstep_stats_from_speeds(c.heel_speed[0].data(), c.heel_speed[1].data(), c.frames, eval.fps, at, one);
    n += one.f_est;
    sum += one.f_est * one.mu;
    sum_sq += one.f_est * (one.sigma * one.sigma + one.mu * one.mu);
  }
  out.mu = n > 0 ? sum / n : 0;
  out.sigma = n > 0 ? std::sqrt(std::max(0.0, sum_sq / n - out.mu * out.mu)) : 0;
  return out;
}

}  // namespace

RowSummary summarize_row(const Evaluation& eval, const Row& row) {
  RowSummary out;
  const FootstepOptions& options = eval.options.footsteps;
  std::vector<double> f_est, vtol95, mu, sigma, rmse, bone_sigma, diverged, ll, truth_ll, fill;
  std::vector<double> f_lit, vtol_lit, mu_lit, sigma_lit, skate, skate_mean, slide;
  out.curve.assign(eval.vtol.size(), 0.0);
  out.curve_literal.assign(eval.vtol.size(), 0.0);
  size_t longest = 0;
  for (const auto& clips : row.seeds)
    for (const ClipScore& c : clips) longest = std::max(longest, c.bone_rmse_over_time.size());
  std::vector<double> time_sq(longest, 0.0), time_n(longest, 0.0);

  for (const std::vector<ClipScore>& clips : row.seeds) {
    double squared = 0, entries = 0, fill_sum = 0, fill_n = 0, div = 0;
    SkatePool pool;
    for (const ClipScore& c : clips) {
      squared += c.squared_bone_error;
      entries += double(c.frames) * kBones;
      fill_sum += c.fill_error_sum;
      fill_n += c.fill_count;
      div += c.diverged_at >= 0;
      add(pool, c.skate);
      for (size_t t = 0; t < c.bone_rmse_over_time.size(); ++t) {
        time_sq[t] += double(c.bone_rmse_over_time[t]) * c.bone_rmse_over_time[t];
        time_n[t] += 1;
      }
    }
    const SeedFootsteps steps = seed_footsteps(eval, clips, &ClipScore::steps, options);
    const SeedFootsteps literal = seed_footsteps(eval, clips, &ClipScore::steps_literal, literal_of(options));
    f_est.push_back(steps.f_est), vtol95.push_back(steps.vtol95), mu.push_back(steps.mu), sigma.push_back(steps.sigma);
    f_lit.push_back(literal.f_est), vtol_lit.push_back(literal.vtol95), mu_lit.push_back(literal.mu);
    sigma_lit.push_back(literal.sigma);
    const SkateStats skating = finish(std::move(pool));
    skate.push_back(skating.valid() ? skating.median_mps : kNaN);
    skate_mean.push_back(skating.valid() ? skating.mean_mps : kNaN);
    slide.push_back(skating.valid() ? skating.slide_cm : kNaN);
    rmse.push_back(entries > 0 ? std::sqrt(squared / entries) : kNaN);
    bone_sigma.push_back(mean_over(clips, [](const ClipScore& c) { return c.bones.sigma; }));
    diverged.push_back(div);
    ll.push_back(mean_over(clips, [](const ClipScore& c) { return c.log_likelihood; }));
    truth_ll.push_back(mean_over(clips, [](const ClipScore& c) { return c.truth_log_likelihood; }));
    fill.push_back(fill_n > 0 ? 1000 * fill_sum / fill_n : kNaN);
    for (size_t i = 0; i < out.curve.size() && i < steps.curve.size(); ++i) {
      out.curve[i] += steps.curve[i] / double(row.seeds.size());
      out.curve_literal[i] += literal.curve[i] / double(row.seeds.size());
    }
  }
  out.f_est = spread_of(f_est);
  out.vtol95 = spread_of(vtol95);
  out.mu = spread_of(mu);
  out.sigma = spread_of(sigma);
  out.f_est_literal = spread_of(f_lit);
  out.vtol95_literal = spread_of(vtol_lit);
  out.mu_literal = spread_of(mu_lit);
  out.sigma_literal = spread_of(sigma_lit);
  out.foot_skate = spread_of(skate);
  out.foot_skate_mean = spread_of(skate_mean);
  out.slide_cm = spread_of(slide);
  out.bone_rmse = spread_of(rmse);
  out.bone_sigma = spread_of(bone_sigma);
  out.diverged = spread_of(diverged);
  out.log_likelihood = spread_of(ll);
  // The truth's likelihood is scored once per row (seed 0): no spread over seeds.
  out.truth_log_likelihood = spread_of({truth_ll.empty() ? kNaN : truth_ll.front()});
  out.fill_error_mm = spread_of(fill);

  // Over time: while at least half of the clips are still running, so the tail is not one clip.
  const double clips_per_seed = double(eval.clips.size());
  for (size_t t = 0; t < longest; ++t) {
    if (time_n[t] < 0.5 * clips_per_seed * double(row.seeds.size())) break;
    out.bone_rmse_over_time.push_back(std::sqrt(time_sq[t] / time_n[t]));
  }
  return out;
}

}  // namespace flow
