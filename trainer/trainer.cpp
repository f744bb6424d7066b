// trainer.cpp — the training loop.
//   schedule · CSV log · progress line · validation · checkpoint contents · the run: setup, one
//   optimizer step, a log row, checkpoint · train()
#include "trainer/trainer.h"

#include "flow/core/error.h"
#include "flow/io/atomic_write.h"
#include "flow/model/control_range.h"
#include "trainer/checkpoint.h"
#include "trainer/contact_loss.h"
#include "trainer/import.h"
#include "trainer/recorded_path.h"

#include <malloc.h>
#include <unistd.h>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

namespace flow::train {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// An exponential running mean over the last ~20 steps; NaN until the first value.
void running_mean(double& mean, double value) { mean = std::isfinite(mean) ? 0.95 * mean + 0.05 * value : value; }

// The CSV log: rows kept in memory and the whole file rewritten atomically, so a crash never
// leaves a torn line. On resume the rows up to the checkpoint's step are kept (a log from before the
// val_planted_cm column keeps its six-column rows under the new header).
struct CsvLog {
  std::string path;
  std::vector<std::string> rows;

  static constexpr const char* kHeader = "step,elapsed_s,lr,train_nll,val_nll,frames_per_s,val_planted_cm";

  void load(int64_t up_to_step) {
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line))
      if (!line.empty() && std::isdigit(static_cast<unsigned char>(line[0])) && std::stoll(line) <= up_to_step)
        rows.push_back(line);
  }
  void add(int64_t step, double elapsed, double lr, double train_nll, double val_nll, double fps, double planted_cm) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%lld,%.1f,%.6g,%.5f,%.5f,%.1f,%.3f", static_cast<long long>(step), elapsed, lr,
                  train_nll, val_nll, fps, planted_cm);
    rows.push_back(buf);
    write_file_atomically(path, [&](std::ostream& out) {
      out << kHeader << '\n';
      for (const auto& r : rows) out << r << '\n';
    });
  }
};

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%02ld:%02ld", s / 60, s % 60);
  return buf;
}

void print_progress(int64_t step, int64_t train_steps, double nll, double val, double fps, double eta, bool tty) {
  const int width = 24;
  const int filled = static_cast<int>(width * std::min(1.0, static_cast<double>(step) / train_steps));
  std::string bar(filled, '#');
  bar.resize(width, '-');
  std::fprintf(stderr, "%s[%s] step %lld/%lld  nll %.3f  val %.3f  %.0f frames/s  ETA %s%s", tty ? "\r" : "",
               bar.c_str(), static_cast<long long>(step), static_cast<long long>(train_steps), nll, val, fps,
               format_duration(eta).c_str(), tty ? "" : "\n");
  std::fflush(stderr);
}

torch::Tensor frame_nll(FlowNetImpl& model, const Batch& batch) {
  return -(log_likelihood(model.forward(batch.x, batch.context)) * batch.weight).sum() / batch.weight.sum();
}

struct Validation {
  double nll = std::nan("");         // mean NLL per real frame
  double planted_cm = std::nan("");  // rms distance of the mode's planted foot markers to the data (contact_loss.h)
};

// Over a fixed set of validation windows, without augmentation (the history clean, as the engine's).
// The planted-foot error of the mode costs one inverse pass: foot contact, seen at every log row.
Validation validate(FlowNetImpl& model, const TrainingData& data, const std::vector<Window>& windows,
                    const WindowShape& shape, int64_t batch_size, double tolerance_m, torch::Device device) {
  Validation v;
  if (windows.empty()) return v;
  torch::NoGradGuard no_grad;
  double total = 0, frames = 0, squared_cm = 0, planted = 0;
  for (size_t i = 0; i < windows.size(); i += batch_size) {
    std::vector<Window> part(windows.begin() + i, windows.begin() + std::min(windows.size(), i + batch_size));
    Batch b = make_batch(data, data.validation, part, shape, nullptr, device);
    const double n = b.weight.sum().item<double>();
    total += frame_nll(model, b).item<double>() * n;
    frames += n;
    const ContactLoss contact = contact_loss(model, b, {tolerance_m});
    squared_cm += contact.loss.item<double>() * contact.planted;
    planted += contact.planted;
  }
  v.nll = total / frames;
  if (planted > 0) v.planted_cm = std::sqrt(squared_cm / planted);
  return v;
}

torch::Device parse_device(const std::string& name) {
  if (name == "cpu") return torch::kCPU;
  if (name == "cuda") {
    if (!torch::cuda::is_available()) throw Error("--device cuda: this libtorch has no usable CUDA device");
    return torch::kCUDA;
  }
  throw Error("--device must be cpu or cuda, not '" + name + "'");
}

// A model trained further must see its data standardized as before, or its weights mean nothing. A cache
// rebuilt from the same data can differ in the last digits (another host's libm), so the earlier
// model's statistics are kept where they are close to the cache's (means within 5 % of a standard
// deviation, deviations within 5 %); far from them, it is other data, and that is an error unless
// `other_data` says so (a model trained further on more clips).
void keep_normalization(const Checkpoint& model, TrainingData& data, const std::string& where, bool other_data) {
  struct Statistics {
    const char *mean_name, *std_name;
    const torch::Tensor &ours_mean, &ours_std;
  };
  for (const Statistics& s :
       {Statistics{"norm.pose_mean", "norm.pose_std", data.pose_mean, data.pose_std},
        Statistics{"norm.control_mean", "norm.control_std", data.control_mean, data.control_std}}) {
    const torch::Tensor &mean = model.tensors.at(s.mean_name), &std = model.tensors.at(s.std_name);
    if (mean.sizes() != s.ours_mean.sizes() || std.sizes() != s.ours_std.sizes())
      throw Error(where + ": its " + s.mean_name + " has another shape than the cache's (" + data.path + ")");
    const double offset = ((mean - s.ours_mean).abs() / s.ours_std).max().item<double>();
    const double ratio = (std / s.ours_std - 1).abs().max().item<double>();
    if (!other_data && !(offset <= 0.05 && ratio <= 0.05))
      throw Error(where + ": its " + s.mean_name + " / " + s.std_name + " differ from the cache's (" + data.path +
                  ") by up to " + std::to_string(offset) + " standard deviations / " + std::to_string(100 * ratio) +
                  " %: it was trained on differently standardized data (--other-data keeps its standardization)");
  }
  restandardize(data, model.tensors.at("norm.pose_mean"), model.tensors.at("norm.pose_std"),
                model.tensors.at("norm.control_mean"), model.tensors.at("norm.control_std"));
}

// A model option's value in `config`, spelt as on the command line.
std::string option_value(const FlowConfig& config, const std::string& option) {
  if (option == "--variant") return variant_name(config.variant);
  if (option == "--encoder") return encoder_name(history_encoder(config.variant, config.hyper));
  for (const SizeOption& size : kSizeOptions)
    if (option == size.name) return std::to_string(config.hyper.*size.field);
  throw Error("internal: " + option + " is not a model option");
}

// A continued run keeps its model's sizes (TrainOptions::sizes_asked): one asked for otherwise is refused.
void check_sizes_asked(const TrainOptions& o, const FlowConfig& continued, const std::string& where) {
  for (const std::string& option : o.sizes_asked) {
    const std::string has = option_value(continued, option), asked = option_value(o.model, option);
    if (has != asked)
      throw Error(where + " has " + option + " " + has + ", not the " + asked +
                  " asked for; a continued run keeps its model's sizes (drop the option, or train a new checkpoint)");
  }
}

// The commands the model is trained on (flow/model/control_range.h), from the training split's raw
// controls; a time warp plays windows faster, so its largest rate widens the range with it.
nlohmann::json training_control_range(const TrainOptions& o, const TrainingData& data) {
  const torch::Tensor raw =
      (data.controls * data.control_std + data.control_mean).to(torch::kCPU, torch::kFloat).contiguous();
  const Eigen::Map<const Eigen::MatrixXf> controls(raw.data_ptr<float>(), kControlDim, raw.size(0));
  nlohmann::json range = control_range_json(controls, float(data.fps));
  if (range.is_object() && o.augment.time_warped() && o.augment.time_warp_max > 1.0) {
    for (const char* axis : {"forward_m_s", "sideways_m_s", "turn_rad_s"})
      for (int end = 0; end < 2; ++end) range[axis][end] = range[axis][end].get<double>() * o.augment.time_warp_max;
    range["source"] = "training controls, 0.1 to 99.9 percentile, times the largest time warp";
  }
  return range;
}

Checkpoint checkpoint_contents(const TrainOptions& o, const FlowConfig& config, const TrainingData& data) {
  Checkpoint c;
  nlohmann::json source = nlohmann::json::object();
  for (const char* key : {"data_dir", "split_file", "license", "citation", "feature_options"})
    if (data.meta.contains(key)) source[key] = data.meta[key];
  for (const char* key : {"data_dir", "split_file"})  // as the cache names them, never absolute
    if (source.contains(key) && source[key].is_string()) source[key] = recorded_path(source[key].get<std::string>());
  c.info = {{"variant", variant_name(config.variant)},
            {"hyperparameters", hyperparameters_json(config.variant, config.hyper)},
            {"fps", data.fps},
            {"cache", recorded_path(data.path)},
            {"data", source},
            {"seed_clip", data.seed_name},
            {"command", o.command},
            {"options",
             {{"batch", o.batch},
              {"window", o.window.frames},
              {"train_steps", o.train_steps},
              {"lr", o.lr},
              {"lr_final_fraction", o.lr_final_fraction},
              {"warmup", o.warmup},
              {"clip_norm", o.clip_norm},
              {"frame_dropout", o.augment.frame_dropout},
              {"marker_dropout", o.augment.marker_dropout},
              {"max_markers", o.augment.max_markers},
              {"limb_dropout", o.augment.limb_dropout},
              {"noise", o.augment.noise},
              {"seed", o.seed}}}};
  if (config.hyper.predictor > 0) c.info["options"]["predictor_lr"] = o.predictor_lr;
  c.info["control_range"] = training_control_range(o, data);
  if (o.augment.time_warped())
    c.info["options"]["time_warp"] = {{"min", o.augment.time_warp_min}, {"max", o.augment.time_warp_max}};
  if (o.augment.drift > 0) c.info["options"]["drift"] = {{"std", o.augment.drift}, {"frames", o.augment.drift_frames}};
  if (o.contact_weight > 0) {
    c.info["options"]["contact_loss"] = {
        {"weight", o.contact_weight}, {"tolerance_m", o.contact.tolerance_m}, {"temperature", o.contact.temperature}};
    if (o.contact.unobserved) c.info["options"]["contact_loss"]["unobserved"] = true;
  }
  if (o.rollout_weight > 0) {
    c.info["options"]["rollout_loss"] = {{"weight", o.rollout_weight},
                                         {"frames", o.rollout.frames},
                                         {"temperature", o.rollout.temperature},
                                         {"tolerance_m", o.contact.tolerance_m}};
    if (o.rollout.commanded > 0) {
      c.info["options"]["rollout_loss"]["commanded"] = o.rollout.commanded;
      c.info["options"]["rollout_loss"]["commanded_tolerance_m"] = o.rollout.commanded_tolerance_m;
    }
  }
  c.tensors = {{"norm.pose_mean", data.pose_mean},       {"norm.pose_std", data.pose_std},
               {"norm.control_mean", data.control_mean}, {"norm.control_std", data.control_std},
               {"seed.poses", data.seed_poses},          {"seed.controls", data.seed_controls},
               {"bone_lengths", data.bone_lengths}};
  return c;
}

}  // namespace

void keep_freed_memory() {
  mallopt(M_MMAP_MAX, 0);              // every block from the heap, which is reused
  mallopt(M_TRIM_THRESHOLD, 1 << 30);  // give the heap's top back only when over 1 GiB of it is free
  mallopt(M_TOP_PAD, 256 << 20);       // and grow it in steps of 256 MiB
}

double learning_rate(const TrainOptions& o, int64_t step) {
  if (step < o.warmup) return o.lr * (step + 1) / static_cast<double>(o.warmup);
  const double span = std::max<int64_t>(1, o.train_steps - o.warmup);
  const double progress = std::min(1.0, (step - o.warmup) / span);
  const double floor = o.lr * o.lr_final_fraction;
  return floor + (o.lr - floor) * 0.5 * (1.0 + std::cos(M_PI * progress));
}

namespace {

// A training run's state: made by start_run, moved on by each optimizer step, read by validation
// and the checkpoints.
struct Run {
  Run(const TrainOptions& options, torch::Device on, TrainingData training_data)
      : o(options), device(on), data(std::move(training_data)) {}
  const TrainOptions& o;
  torch::Device device;
  TrainingData data;
  FlowConfig config;
  FlowNet model{nullptr};
  std::unique_ptr<torch::optim::Adam> optimizer;
  int64_t step = 0, first_step = 0;  // the optimizer steps taken, and where this run began
  double elapsed_before = 0;         // seconds of the runs before (resume)
  std::mt19937_64 rng;
  WindowShape shape;
  std::vector<Window> val_windows;
  CsvLog log;
  Checkpoint contents;  // all but the figures save() adds
  torch::Tensor masked_pose;
  RolloutRule rollout_rule;
  TrainSummary summary;
  Clock::time_point start, last_checkpoint, last_print;
  // Since the start, and since the last log row (an interval).
  double train_seconds = 0, total_frames = 0, interval_loss = 0, interval_frames = 0;
  int64_t interval_steps = 0, bad_steps = 0;
  bool first_interval = true;
  // Running means for the log's lines: the NLL, and the contact and rollout terms in cm².
  double recent_nll = std::nan(""), recent_contact = std::nan(""), recent_rollout = std::nan("");
};

bool out_of_time(const Run& run) { return run.o.minutes > 0 && seconds_since(run.start) >= run.o.minutes * 60; }

// The model (fresh, from --init or from the checkpoint), its optimizer, the data and the log: the
// run as it stood at its checkpoint, or new.
Run start_run(const TrainOptions& o) {
  if (o.threads > 0) torch::set_num_threads(o.threads);
  if (o.batch < 1 || o.window.frames < 1) throw Error("--batch and --window must be at least 1");
  const torch::Device device = parse_device(o.device);
  Run run(o, device, load_training_data(o.cache));
  TrainingData& data = run.data;
  const bool resuming = o.resume && std::filesystem::exists(o.checkpoint);
  run.config = o.model;
  Checkpoint saved;
  if (resuming) {
    saved = read_checkpoint(o.checkpoint);
    run.config = checkpoint_config(saved);
    run.step = saved.info.value("step", int64_t{0});
    run.elapsed_before = saved.info.value("elapsed_s", 0.0);
    keep_normalization(saved, data, o.checkpoint, o.other_data);
    check_sizes_asked(o, run.config, o.checkpoint + ": the checkpoint");
  }
  torch::manual_seed(o.seed);  // the initialization is a function of the seed alone
  const bool initializing = !resuming && !o.init.empty();
  nlohmann::json init_record;  // where the weights came from, when not from the seed
  if (initializing) {
    ImportedModel imported = import_model(o.init);
    keep_normalization(imported.checkpoint, data, o.init, o.other_data);
    run.config = checkpoint_config(imported.checkpoint);  // the file's variant and sizes win
    run.model = imported.net;
    if (o.sizes_asked.count("--predictor") && o.model.hyper.predictor > 0 && run.config.hyper.predictor == 0) {
      run.model = add_predictor(run.model, o.model.hyper.predictor);  // the one change a file may take
      run.config = run.model->config;
    }
    check_sizes_asked(o, run.config, o.init + ": the model file");
    const auto& prior = imported.checkpoint.info;
    init_record = {{"model", recorded_path(o.init)},
                   {"step", prior.value("step", int64_t{0})},
                   {"elapsed_s", prior.value("elapsed_s", 0.0)},
                   {"val_nll", prior.value("val_nll", nlohmann::json())},
                   {"command", recorded_command(prior.value("command", std::string()))}};
  } else {
    run.model = FlowNet(run.config);
  }
  FlowNetImpl& model = *run.model;
  if (resuming) {
    load_weights(o.checkpoint, model);
    init_record = saved.info.value("init", nlohmann::json());
  }
  model.to(device);
  model.set_normalization(
      {data.pose_mean.to(device), data.pose_std.to(device), data.control_mean.to(device), data.control_std.to(device)});
  // The pose predictor has a group of its own, at --predictor-lr of the rate: added to a trained model,
  // it moves the flow's input under it, and at the full rate it did so faster than the flow could follow.
  std::vector<torch::optim::OptimizerParamGroup> groups;
  groups.emplace_back(std::vector<torch::Tensor>{});
  for (auto& p : model.named_parameters())
    if (p.key().rfind("predictor.", 0) != 0) groups.back().params().push_back(p.value());
  if (model.predictor) groups.emplace_back(model.predictor->parameters());
  run.optimizer = std::make_unique<torch::optim::Adam>(groups, torch::optim::AdamOptions(o.lr));
  if (resuming)
    load_optimizer(o.checkpoint, *run.optimizer);
  else if (!initializing)
    model.request_actnorm_init();

  // Data order depends on (seed, step) so a resumed run continues with fresh, reproducible windows.
  torch::manual_seed(o.seed * 7919 + run.step);
  run.rng.seed(o.seed * 1000003 + run.step);
  run.shape = {run.config.hyper.history, o.window.frames};
  run.val_windows = tiled_windows(data.validation, run.shape, o.val_windows);

  run.log.path = o.log_csv.empty() ? std::filesystem::path(o.checkpoint).replace_extension(".csv").string() : o.log_csv;
  if (resuming) run.log.load(run.step);
  run.contents = checkpoint_contents(o, run.config, data);
  if (!init_record.is_null()) run.contents.info["init"] = init_record;
  run.summary.val_nll = std::nan("");
  run.summary.val_planted_cm = std::nan("");
  run.start = Clock::now();
  run.last_checkpoint = run.start;
  run.last_print = run.start;
  run.first_step = run.step;
  run.masked_pose = data.masked_pose.to(device);
  run.rollout_rule = o.rollout;
  run.rollout_rule.tolerance_m = o.contact.tolerance_m;  // one rule for planted, both losses
  return run;
}

// One optimizer step at learning rate `lr` on a fresh batch: the NLL and the losses asked for.
// False when a loss was not finite: the batch is skipped, and 20 in a row are an error.
bool optimizer_step(Run& run, double lr) {
  const TrainOptions& o = run.o;
  FlowNetImpl& model = *run.model;
  const auto t0 = Clock::now();
  auto& groups = run.optimizer->param_groups();
  for (size_t g = 0; g < groups.size(); ++g) {
    auto& options = static_cast<torch::optim::AdamOptions&>(groups[g].options());
    options.lr(g == 0 ? lr : lr * o.predictor_lr);  // group 1: the predictor
  }
  Batch batch = make_batch(run.data, run.data.train, sample_windows(run.data.train, run.shape, o.batch, run.rng),
                           run.shape, &o.augment, run.device);
  auto loss = frame_nll(model, batch);
  const double value = loss.item<double>();  // logged: the NLL alone
  double contact_cm2 = 0;
  if (o.contact_weight > 0 && std::isfinite(value)) {
    const ContactLoss contact = contact_loss(model, batch, o.contact);
    contact_cm2 = contact.loss.item<double>();
    loss = loss + o.contact_weight * contact.loss;
  }
  double rollout_cm2 = 0;
  if (o.rollout_weight > 0 && std::isfinite(value)) {
    const RolloutLoss rollout = rollout_contact_loss(model, batch, run.masked_pose, run.rollout_rule);
    rollout_cm2 = rollout.loss.item<double>();
    loss = loss + o.rollout_weight * rollout.loss;
  }
  run.optimizer->zero_grad();
  // A non-finite loss skips the batch; a run that keeps producing them has diverged.
  if (!std::isfinite(value) || !std::isfinite(contact_cm2) || !std::isfinite(rollout_cm2)) {
    if (++run.bad_steps >= 20)
      throw Error("training diverged: 20 consecutive non-finite losses at step " + std::to_string(run.step));
    return false;
  }
  run.bad_steps = 0;
  loss.backward();
  torch::nn::utils::clip_grad_norm_(model.parameters(), o.clip_norm);
  run.optimizer->step();
  ++run.step;

  const double frames = batch.weight.sum().item<double>();
  run.train_seconds += seconds_since(t0);
  run.total_frames += frames;
  run.interval_loss += value * frames;
  run.interval_frames += frames;
  ++run.interval_steps;
  run.summary.frames_per_s = run.total_frames / run.train_seconds;
  running_mean(run.recent_nll, value);
  if (o.contact_weight > 0) running_mean(run.recent_contact, contact_cm2);
  if (o.rollout_weight > 0) running_mean(run.recent_rollout, rollout_cm2);
  return true;
}

// A log row: the interval's training NLL, and the validation's NLL and planted-foot error.
void validate_and_log(Run& run, double lr) {
  const TrainOptions& o = run.o;
  TrainSummary& summary = run.summary;
  summary.train_nll = run.interval_loss / run.interval_frames;
  if (run.first_interval) summary.first_nll = summary.train_nll;
  run.first_interval = false;
  run.model->eval();
  const Validation v =
      validate(*run.model, run.data, run.val_windows, run.shape, o.batch, o.contact.tolerance_m, run.device);
  summary.val_nll = v.nll;
  summary.val_planted_cm = v.planted_cm;
  run.model->train();
  run.log.add(run.step, run.elapsed_before + seconds_since(run.start), lr, summary.train_nll, summary.val_nll,
              summary.frames_per_s, summary.val_planted_cm);
  if (o.contact_weight > 0)
    std::fprintf(stderr, "step %lld: planted-foot error of the contact loss %.2f cm (rms, running mean)\n",
                 static_cast<long long>(run.step), std::sqrt(run.recent_contact));
  if (o.rollout_weight > 0)
    std::fprintf(stderr, "step %lld: planted-foot slide of the rollout loss %.2f cm a frame (rms, running mean)\n",
                 static_cast<long long>(run.step), std::sqrt(run.recent_rollout));
  run.interval_loss = 0;
  run.interval_frames = 0;
  run.interval_steps = 0;
}

void save(Run& run) {
  nlohmann::json& info = run.contents.info;
  const TrainSummary& summary = run.summary;
  info["step"] = run.step;
  info["elapsed_s"] = run.elapsed_before + seconds_since(run.start);
  info["train_nll"] = summary.train_nll;
  info["val_nll"] = std::isfinite(summary.val_nll) ? nlohmann::json(summary.val_nll) : nlohmann::json();
  info["val_planted_cm"] =
      std::isfinite(summary.val_planted_cm) ? nlohmann::json(summary.val_planted_cm) : nlohmann::json();
  info["frames_per_s"] = summary.frames_per_s;
  save_checkpoint(run.o.checkpoint, *run.model, run.optimizer.get(), run.contents);
  run.last_checkpoint = Clock::now();
}

void show_progress(Run& run, bool tty) {
  const TrainOptions& o = run.o;
  double eta = (o.train_steps - run.step) * run.train_seconds / static_cast<double>(run.step - run.first_step);
  if (o.minutes > 0) eta = std::min(eta, o.minutes * 60 - seconds_since(run.start));
  print_progress(run.step, o.train_steps, run.recent_nll, run.summary.val_nll, run.summary.frames_per_s, eta, tty);
  run.last_print = Clock::now();
}

}  // namespace

TrainSummary train(const TrainOptions& o) {
  Run run = start_run(o);
  const bool tty = isatty(fileno(stderr));
  run.model->train();
  while (run.step < o.train_steps && !out_of_time(run)) {
    const double lr = learning_rate(o, run.step);
    if (!optimizer_step(run, lr)) continue;
    const bool last = run.step >= o.train_steps || out_of_time(run);
    if (run.step % o.val_every == 0 || last) validate_and_log(run, lr);
    if (seconds_since(run.last_checkpoint) >= o.checkpoint_minutes * 60) save(run);
    if (o.progress && (seconds_since(run.last_print) >= (tty ? 0.5 : 30.0) || last)) show_progress(run, tty);
  }
  if (run.interval_steps > 0 || run.step == 0)  // stopped by the time budget between log rows
    run.summary.train_nll = run.interval_frames > 0 ? run.interval_loss / run.interval_frames : std::nan("");
  save(run);
  if (o.progress && tty) std::fputc('\n', stderr);
  run.summary.train_steps = run.step;
  run.summary.seconds = seconds_since(run.start);
  return run.summary;
}

}  // namespace flow::train
