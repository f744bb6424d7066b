// test_train.cpp — the libtorch trainer: the flow's invertibility and exact log-determinant for each
// variant, the model file's tensor names against docs/model.md, the training windows, and a smoke
// test that trains tiny models on a synthetic cache, resumes, and exports.
#include "flow/io/safetensors.h"
#include "flow/model/marker_set.h"
#include "flow/model/model_file.h"
#include "tests/test_data.h"
#include "tests/trainer/train_cache.h"
#include "trainer/checkpoint.h"
#include "trainer/export.h"
#include "trainer/recorded_path.h"
#include "trainer/trainer.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>

using namespace flow::train;
using testdata::tiny_config;
using testdata::tiny_training;

namespace {

// Random weights everywhere (a fresh model's couplings are the identity, which tests nothing),
// scaled by 1/sqrt(fan-in) so that MG's 63x63 LU factors stay well conditioned.
void perturb(FlowNetImpl& model, double scale = 0.2) {
  torch::NoGradGuard no_grad;
  for (auto& p : model.parameters())
    p.add_(scale / std::sqrt(p.dim() > 1 ? static_cast<double>(p.size(-1)) : 1.0) * torch::randn_like(p));
}

Context random_context(int64_t frames, int64_t batch, int64_t history, torch::Dtype dtype = torch::kFloat32) {
  const int64_t rows = frames * batch;
  return {torch::randn({rows, history, 63}, dtype), torch::randn({rows, 3 * (history + 1)}, dtype), frames, {}, {}};
}

Context frame_context(const Context& ctx, int64_t t, int64_t batch) {
  return {ctx.history.narrow(0, t * batch, batch), ctx.controls.narrow(0, t * batch, batch), 1, {}, {}};
}

double max_abs(const torch::Tensor& t) { return t.abs().max().item<double>(); }

const flow::Variant kVariants[] = {flow::Variant::MG, flow::Variant::SMG, flow::Variant::STMG};

// The tensor names docs/model.md gives a variant, written out independently of the modules.
std::set<std::string> contract_names(const FlowConfig& c) {
  std::set<std::string> names;
  const auto& h = c.hyper;
  auto gconv = [&](const std::string& p) {
    for (const char* n : {"weight", "bias", "importance"}) names.insert(p + n);
  };
  for (int k = 0; k < h.flow_steps; ++k) {
    const std::string s = "steps." + std::to_string(k) + ".";
    for (const char* n : {"actnorm.bias", "actnorm.logs", "invconv.P", "invconv.L", "invconv.U", "invconv.log_s",
                          "invconv.sign_s", "cond.lstm.weight_ih_l0", "cond.lstm.weight_hh_l0", "cond.lstm.bias_ih_l0",
                          "cond.lstm.bias_hh_l0", "cond.out.weight", "cond.out.bias"})
      names.insert(s + n);
    if (c.variant != flow::Variant::MG)
      for (int l = 0; l < h.sgcn_layers; ++l) gconv(s + "cond.sgcn." + std::to_string(l) + ".");
  }
  // The history encoder: the model's one ("encoder.") or, in format-1 STMG, one per step.
  auto history_net = [&](const std::string& p) {
    for (int l = 0; l < h.stgcn_layers; ++l) {
      const std::string b = p + std::to_string(l) + ".";
      gconv(b + "gcn.");
      names.insert({b + "tcn.weight", b + "tcn.bias"});
      if ((l == 0 ? 3 : h.stgcn_channels) != h.stgcn_channels) names.insert({b + "res.weight", b + "res.bias"});
    }
    names.insert({p + "readout.weight", p + "readout.bias"});
  };
  const flow::HistoryEncoder encoder = flow::history_encoder(c.variant, h);
  if (encoder == flow::HistoryEncoder::Shared) history_net("encoder.");
  if (encoder == flow::HistoryEncoder::PerStep)
    for (int k = 0; k < h.flow_steps; ++k) history_net("steps." + std::to_string(k) + ".cond.stgcn.");
  for (const char* n :
       {"norm.pose_mean", "norm.pose_std", "norm.control_mean", "norm.control_std", "seed.poses", "seed.controls"})
    names.insert(n);
  return names;
}

std::vector<std::vector<double>> read_csv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    size_t pos = 0;
    while (pos <= line.size()) {
      size_t comma = line.find(',', pos);
      if (comma == std::string::npos) comma = line.size();
      row.push_back(std::strtod(line.substr(pos, comma - pos).c_str(), nullptr));
      pos = comma + 1;
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

TEST_CASE("train flow: inverse(forward(x)) = x for every variant, whole windows and frame by frame", "[train]") {
  const int64_t frames = 5, batch = 3;
  for (auto variant : kVariants) {
    torch::manual_seed(11);
    const FlowConfig config = tiny_config(variant);
    FlowNet model(config);
    perturb(*model);
    torch::NoGradGuard no_grad;
    auto ctx = random_context(frames, batch, config.hyper.history);
    auto x = torch::randn({frames * batch, 63});
    auto latent = model->forward(x, ctx);
    INFO(flow::variant_name(variant));
    REQUIRE(max_abs(latent.z - x) > 0.1);  // not the identity
    CHECK(max_abs(model->inverse(latent.z, ctx) - x) < 1e-4);

    // Generation runs one frame at a time with the LSTM states carried: the same numbers.
    LstmStates forward_states, inverse_states;
    for (int64_t t = 0; t < frames; ++t) {
      auto ctx_t = frame_context(ctx, t, batch);
      auto z_t = model->forward(x.narrow(0, t * batch, batch), ctx_t, &forward_states).z;
      CHECK(max_abs(z_t - latent.z.narrow(0, t * batch, batch)) < 1e-4);
      auto x_t = model->inverse(z_t, ctx_t, &inverse_states);
      CHECK(max_abs(x_t - x.narrow(0, t * batch, batch)) < 1e-4);
    }
  }
}

TEST_CASE("train flow: the log-determinant is log|det J| of the frame's Jacobian", "[train]") {
  for (auto variant : kVariants) {
    torch::manual_seed(5);
    const FlowConfig config = tiny_config(variant);
    FlowNet model(config);
    perturb(*model);
    model->to(torch::kFloat64);
    auto ctx = random_context(1, 1, config.hyper.history, torch::kFloat64);
    auto x = torch::randn({1, 63}, torch::kFloat64).requires_grad_(true);
    auto latent = model->forward(x, ctx);
    auto jacobian = torch::empty({63, 63}, torch::kFloat64);
    for (int i = 0; i < 63; ++i) {
      auto g = torch::autograd::grad({latent.z[0][i]}, {x}, {}, /*retain_graph=*/true)[0];
      jacobian[i] = g[0];
    }
    INFO(flow::variant_name(variant));
    const double expected = std::get<1>(torch::linalg_slogdet(jacobian)).item<double>();
    CHECK(latent.logdet.item<double>() == Approx(expected).margin(1e-6));
  }
}

TEST_CASE("train data: windows come from the training clips, padded and masked as documented", "[train]") {
  const std::string dir = testdata::temp_dir();
  testdata::write_synthetic_cache(dir + "/cache.npz");
  const TrainingData data = load_training_data(dir + "/cache.npz", 20);
  REQUIRE(data.train.size() == 6);
  REQUIRE(data.validation.size() == 1);
  CHECK(data.validation[0].frames == 40);  // clip 5, marked train_is_val
  CHECK(data.seed_name == "a_walk_normal_001.bvh");
  CHECK(data.seed_poses.size(0) == 20);

  const WindowShape shape{4, 8};
  std::mt19937_64 rng(3);
  for (const Window& w : sample_windows(data.train, shape, 200, rng)) {
    REQUIRE(w.clip >= 0);
    REQUIRE(w.clip < static_cast<int32_t>(data.train.size()));
    const auto& c = data.train[w.clip];
    CHECK(w.start + shape.history < c.frames);
    CHECK((c.frames < shape.length() || w.start + shape.length() <= c.frames));
  }

  // No augmentation: x is the clip's frames T_h.., each frame's history the T_h frames before it.
  const std::vector<Window> windows = {{0, 3}, {5, 0}};  // clip 5 of train is the 9-frame clip
  REQUIRE(data.train[5].frames == 9);
  Batch b = make_batch(data, data.train, windows, shape, nullptr, torch::kCPU);
  REQUIRE(b.x.sizes() == torch::IntArrayRef({16, 63}));
  const int64_t s0 = data.train[0].start + 3;
  for (int64_t t = 0; t < shape.frames; ++t) {
    CHECK(max_abs(b.x[t * 2] - data.poses[s0 + shape.history + t]) == 0.0);
    CHECK(max_abs(b.context.history[t * 2] - data.poses.narrow(0, s0 + t, shape.history)) == 0.0);
    CHECK(max_abs(b.context.controls[t * 2] - data.controls.narrow(0, s0 + t, shape.history + 1).reshape({-1})) == 0.0);
    CHECK(b.weight[t * 2].item<float>() == 1.0f);
    CHECK(b.weight[t * 2 + 1].item<float>() == (shape.history + t < 9 ? 1.0f : 0.0f));  // padding
  }

  // Every history frame dropped: all markers take the missing value -mean/std; x is untouched.
  Augmentation drop_all;
  drop_all.frame_dropout = 1.0;
  drop_all.marker_dropout = 0.0;
  Batch d = make_batch(data, data.train, windows, shape, &drop_all, torch::kCPU);
  CHECK(max_abs(d.context.history - data.masked_pose.view({1, 1, 63})) == 0.0);
  CHECK(max_abs(d.x - b.x) == 0.0);
  CHECK(max_abs(data.masked_pose + data.pose_mean / data.pose_std) == 0.0);
  // The clean newest frame is each frame's newest history frame as the engine sees it: never dropped, no noise.
  drop_all.noise = 0.5;
  Batch a = make_batch(data, data.train, windows, shape, &drop_all, torch::kCPU);
  REQUIRE(a.context.clean_newest.defined());
  CHECK(max_abs(a.context.clean_newest - b.context.history.select(1, -1)) == 0.0);
  CHECK(!b.context.clean_newest.defined());  // no augmentation: the history's own newest frame

  // Marker dropout knocks out whole markers (3 values) for the window, never the target.
  Augmentation markers;
  markers.frame_dropout = 0.0;
  markers.marker_dropout = 1.0;
  markers.max_markers = 2;
  Batch m = make_batch(data, data.train, windows, shape, &markers, torch::kCPU);
  auto knocked = (m.context.history != b.context.history).view({16, shape.history, 21, 3});
  auto per_marker = knocked.any(3).any(1).view({8, 2, 21}).any(0);  // (window, marker)
  for (int w = 0; w < 2; ++w) {
    const int64_t count = per_marker[w].sum().item<int64_t>();
    CHECK(count >= 1);
    CHECK(count <= 2);
  }
  CHECK(max_abs(m.x - b.x) == 0.0);
  CHECK(max_abs(m.context.clean_newest - m.context.history.select(1, -1)) == 0.0);  // knocked-out markers stay out

  // Limb dropout knocks out one whole preset (a leg, both legs, an arm, both arms) for the window.
  Augmentation limbs;
  limbs.frame_dropout = 0.0;
  limbs.marker_dropout = 0.0;
  limbs.limb_dropout = 1.0;
  const std::vector<flow::MarkerMask> presets = {flow::parse_markers("left-leg"),  flow::parse_markers("right-leg"),
                                                 flow::parse_markers("legs"),      flow::parse_markers("left-arm"),
                                                 flow::parse_markers("right-arm"), flow::parse_markers("arms")};
  for (int trial = 0; trial < 4; ++trial) {
    Batch l = make_batch(data, data.train, windows, shape, &limbs, torch::kCPU);
    auto lost =
        (l.context.history != b.context.history).view({16, shape.history, 21, 3}).any(3);  // (row, frame, marker)
    for (int w = 0; w < 2; ++w) {
      flow::MarkerMask mask{};
      for (int j = 0; j < 21; ++j) mask[j] = lost.view({8, 2, shape.history, 21})[0][w].select(1, j).all().item<bool>();
      CHECK(std::find(presets.begin(), presets.end(), mask) != presets.end());  // the same limb in every frame
    }
    CHECK(max_abs(l.x - b.x) == 0.0);
  }

  // Drift: history and clean newest frame carry one slowly wandering error (that is the history's newest frame
  // plus it), of the stated std and frame-to-frame correlation; knocked-out markers stay exactly missing.
  Augmentation drift;
  drift.frame_dropout = 0.0;
  drift.marker_dropout = 1.0;
  drift.max_markers = 3;
  drift.drift = 0.2;
  drift.drift_frames = 10.0;
  const std::vector<Window> many(400, Window{0, 3});
  Batch clean = make_batch(data, data.train, many, shape, nullptr, torch::kCPU);
  Batch w = make_batch(data, data.train, many, shape, &drift, torch::kCPU);
  CHECK(max_abs(w.x - clean.x) == 0.0);
  CHECK(max_abs(w.context.clean_newest - w.context.history.select(1, -1)) == 0.0);
  auto error = (w.context.history - clean.context.history).view({shape.frames, 400, shape.history, 21, 3});
  auto missing = (w.context.history == data.masked_pose.view({1, 1, 63}))
                     .view({shape.frames, 400, shape.history, 21, 3})
                     .all(4)
                     .all(2)
                     .all(0);  // (window, marker): masked in every frame
  const int64_t knocked_out = missing.sum().item<int64_t>();
  CHECK(knocked_out >= 400);
  CHECK(knocked_out <= 3 * 400);
  auto observed = error.select(0, 0).permute({0, 2, 1, 3}).index({~missing});  // (observed markers, T_h, 3)
  const double sigma = observed.std().item<double>();
  CHECK(sigma == Approx(0.2).epsilon(0.05));
  const double rho = (observed.narrow(1, 1, 3) * observed.narrow(1, 0, 3)).mean().item<double>() / (sigma * sigma);
  CHECK(rho == Approx(std::exp(-0.1)).epsilon(0.05));
  std::filesystem::remove_all(dir);
}

TEST_CASE("train data: a time-warped window plays its clip back at its rate, controls scaled with it", "[train]") {
  const std::string dir = testdata::temp_dir();
  testdata::write_synthetic_cache(dir + "/cache.npz");
  const TrainingData data = load_training_data(dir + "/cache.npz", 20);
  const WindowShape shape{4, 8};
  Augmentation warp;
  warp.frame_dropout = 0.0;
  warp.marker_dropout = 0.0;
  warp.time_warp_min = warp.time_warp_max = 1.5;  // every window at 1.5x: frame j reads clip position 1.5 j
  const std::vector<Window> windows = {{0, 2}};
  REQUIRE(data.train[0].frames >= 2 + 1.5 * (shape.length() - 1) + 1);
  const Batch b = make_batch(data, data.train, windows, shape, &warp, torch::kCPU);
  const int64_t s0 = data.train[0].start + 2;
  const auto at = [&](const torch::Tensor& table, double position) {  // linear interpolation between rows
    const auto below = static_cast<int64_t>(position);
    const double f = position - below;
    return table[s0 + below] * (1.0 - f) + table[s0 + below + 1] * f;
  };
  const auto mean = data.control_mean, std = data.control_std;
  for (int64_t t = 0; t < shape.frames; ++t) {
    CHECK(max_abs(b.x[t] - at(data.poses, 1.5 * (shape.history + t))) < 1e-5);
    CHECK(max_abs(b.context.history[t][0] - at(data.poses, 1.5 * t)) < 1e-5);
    // Each frame now spans 1.5 source frames: its raw per-frame controls are 1.5 times the source's.
    const auto raw = b.context.controls[t].view({shape.history + 1, 3}).select(0, 0) * std + mean;
    CHECK(max_abs(raw - (at(data.controls, 1.5 * t) * std + mean) * 1.5) < 1e-5);
    CHECK(b.weight[t].item<float>() == 1.0f);
  }
  // Rates are drawn per window within [min, max]; off (1, 1) gives the unwarped batch exactly.
  warp.time_warp_min = 0.8;
  warp.time_warp_max = 1.2;
  const std::vector<Window> many(64, Window{0, 2});
  const Batch mixed = make_batch(data, data.train, many, shape, &warp, torch::kCPU);
  const auto last_x = mixed.x.view({shape.frames, 64, 63}).select(0, shape.frames - 1);
  CHECK(max_abs(last_x - last_x[0]) > 0.0);  // not one rate for all
  warp.time_warp_min = warp.time_warp_max = 1.0;
  const Batch plain = make_batch(data, data.train, windows, shape, &warp, torch::kCPU);
  const Batch reference = make_batch(data, data.train, windows, shape, nullptr, torch::kCPU);
  CHECK(max_abs(plain.x - reference.x) == 0.0);
  CHECK(max_abs(plain.context.controls - reference.context.controls) == 0.0);
  std::filesystem::remove_all(dir);
}

TEST_CASE("train smoke: a tiny model learns, resumes and exports the engine's file", "[train]") {
  const std::string dir = testdata::temp_dir();
  testdata::write_synthetic_cache(dir + "/cache.npz");
  for (auto variant : kVariants) {
    INFO(flow::variant_name(variant));
    const bool mg = variant == flow::Variant::MG;
    TrainOptions o = tiny_training(dir, variant, mg ? 60 : 20);
    const TrainSummary s = train(o);
    CHECK(s.train_steps == o.train_steps);
    const auto rows = read_csv(std::filesystem::path(o.checkpoint).replace_extension(".csv").string());
    REQUIRE(rows.size() == static_cast<size_t>(o.train_steps / o.val_every));
    CHECK(std::isfinite(rows.back()[4]));                     // validation NLL reported
    CHECK(rows.back()[3] < rows.front()[3] - (mg ? 10 : 1));  // the training NLL falls

    if (mg) {  // resume continues the step count and the log, also one written before its last column
      const std::string csv = std::filesystem::path(o.checkpoint).replace_extension(".csv").string();
      std::string text;
      {
        std::ifstream in(csv);
        text.assign(std::istreambuf_iterator<char>(in), {});
      }
      text.replace(0, text.find('\n'), "step,elapsed_s,lr,train_nll,val_nll,frames_per_s");
      std::ofstream(csv) << text;
      o.train_steps = 70;
      o.resume = true;
      CHECK(train(o).train_steps == 70);
      CHECK(read_csv(std::filesystem::path(o.checkpoint).replace_extension(".csv").string()).size() == 7);

      // A size asked for that the checkpoint does not have is refused, and the checkpoint is left as it was.
      TrainOptions wider = o;
      wider.train_steps = 80;
      wider.model.hyper.hidden += 4;
      wider.sizes_asked = {"--hidden"};
      CHECK_THROWS_WITH(train(wider), Catch::Contains("MG.ckpt") &&
                                          Catch::Contains("--hidden " + std::to_string(o.model.hyper.hidden) +
                                                          ", not the " + std::to_string(wider.model.hyper.hidden)));
      CHECK(read_checkpoint(o.checkpoint).info.at("step").get<int64_t>() == 70);
      wider.model.hyper.hidden = o.model.hyper.hidden;  // asked for the size it has: it goes on
      CHECK(train(wider).train_steps == 80);
      o.train_steps = wider.train_steps;
    }

    const std::string model_path = dir + "/model.safetensors";
    export_model(o.checkpoint, model_path, flow::WeightFormat::F32, "test export");
    const flow::SafeTensors file = flow::read_safetensors(model_path);
    std::set<std::string> names;
    for (const auto& [name, tensor] : file.tensors) names.insert(name);
    CHECK(names == contract_names(o.model));
    CHECK(file.tensors.at("steps.0.invconv.P").shape == std::vector<int64_t>(2, mg ? 63 : 3));
    CHECK(file.tensors.at("seed.poses").shape[1] == 63);
    for (const char* key :
         {"format", "format_version", "variant", "hyperparameters", "fps", "skeleton", "training", "license"})
      CHECK(file.metadata.count(key) == 1);
    CHECK(file.metadata.at("variant") == flow::variant_name(variant));
    const auto training = nlohmann::json::parse(file.metadata.at("training"));
    CHECK(training.at("train_steps").get<int64_t>() == o.train_steps);
    CHECK(training.at("license").get<std::string>() == "CC0 (synthetic test data)");
    CHECK(nlohmann::json::parse(file.metadata.at("hyperparameters")) ==
          hyperparameters_json(o.model.variant, o.model.hyper));

    // --weights f16 (the default of the CLI): the same model with float16 LSTM and output matrices.
    const std::string half_path = dir + "/half.safetensors";
    export_model(o.checkpoint, half_path, flow::WeightFormat::F16, "test export");
    const flow::SafeTensors half_file = flow::read_safetensors(half_path);
    CHECK(half_file.tensors.size() == file.tensors.size());
    CHECK(half_file.tensors.at("steps.0.cond.lstm.weight_ih_l0").dtype == flow::DType::F16);
    CHECK(half_file.tensors.at("steps.0.invconv.L").dtype == flow::DType::F32);
    CHECK(half_file.metadata.at("training") == file.metadata.at("training"));
    flow::FlowModel full = flow::load_model(model_path), half = flow::load_model(half_path);
    CHECK(flow::weight_format(half) == flow::WeightFormat::F16);
    CHECK(half.flow_steps[0].cond.lstm.weight.isApprox(full.flow_steps[0].cond.lstm.weight, 1e-3f));
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("train cli: bad input exits non-zero with a one-line reason", "[train]") {
  const std::string dir = testdata::temp_dir();
  const std::string exe = FLOWSTEP_TRAIN_EXE;
  const std::string err = dir + "/err.txt";
  CHECK(std::system((exe + " export " + dir + "/missing.ckpt -o " + dir + "/m.safetensors 2> " + err).c_str()) != 0);
  std::ifstream in(err);
  std::string line;
  std::getline(in, line);
  CHECK(line.find("missing.ckpt") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir + "/m.safetensors"));
  testdata::write_synthetic_cache(dir + "/cache.npz");
  CHECK(std::system((exe + " train --cache " + dir + "/cache.npz --variant XG 2> " + err).c_str()) != 0);
  // Options that size work are refused where they enter, naming the range, before anything is read.
  for (const std::string option :
       {"--window 0", "--window 100000", "--batch 1000000", "--val-windows 0", "--steps 0", "--checkpoint-minutes 0"}) {
    INFO(option);
    CHECK(std::system(
              (exe + " train --cache " + dir + "/cache.npz " + option + " -o " + dir + "/x.ckpt 2> " + err).c_str()) !=
          0);
    std::ifstream refusal(err);
    std::string text((std::istreambuf_iterator<char>(refusal)), std::istreambuf_iterator<char>());
    CHECK(text.find("not in range") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(dir + "/x.ckpt"));
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("train init: training goes on from a model file's weights in its standardization, and refuses foreign data",
          "[train]") {
  const std::string dir = testdata::temp_dir();
  testdata::write_synthetic_cache(dir + "/cache.npz");
  TrainOptions first = tiny_training(dir, flow::Variant::SMG, 40);
  const TrainSummary trained = train(first);
  const std::string model_path = dir + "/first.safetensors";
  export_model(first.checkpoint, model_path, flow::WeightFormat::F32, "test export");

  // A near-zero learning rate: the run's validation NLL is the file's, not a fresh model's.
  TrainOptions more = tiny_training(dir, flow::Variant::MG, 10);  // the file's variant wins, when not asked for
  more.checkpoint = dir + "/more.ckpt";
  more.init = model_path;
  more.lr = 1e-9;
  const TrainSummary continued = train(more);
  CHECK(continued.val_nll == Approx(trained.val_nll).margin(1e-3));
  TrainOptions fresh = more;
  fresh.init.clear();
  fresh.model = tiny_config(flow::Variant::SMG);
  fresh.checkpoint = dir + "/fresh.ckpt";
  CHECK(train(fresh).val_nll > trained.val_nll + 1.0);
  TrainOptions asked = more;
  asked.sizes_asked = {"--variant"};
  asked.checkpoint = dir + "/asked.ckpt";
  CHECK_THROWS_WITH(train(asked), Catch::Contains("first.safetensors") && Catch::Contains("--variant SMG, not the MG"));

  export_model(more.checkpoint, dir + "/more.safetensors", flow::WeightFormat::F32, "test export");
  const flow::SafeTensors file = flow::read_safetensors(dir + "/more.safetensors");
  CHECK(file.metadata.at("variant") == "SMG");
  const auto training = nlohmann::json::parse(file.metadata.at("training"));
  CHECK(training.at("init").at("model").get<std::string>() == recorded_path(model_path));  // never absolute
  CHECK(training.at("init").at("step").get<int64_t>() == 40);

  // The same data with its statistics stated 1 % off: the file's standardization is kept, so the
  // validation NLL is still the file's (the cache's own statistics would move it).
  testdata::write_synthetic_cache(dir + "/jittered.npz", 7, 0.01f);
  TrainOptions jittered = more;
  jittered.cache = dir + "/jittered.npz";
  jittered.checkpoint = dir + "/jittered.ckpt";
  CHECK(train(jittered).val_nll == Approx(trained.val_nll).margin(1e-3));

  // Another cache standardizes differently: the weights would mean nothing there.
  testdata::write_synthetic_cache(dir + "/other.npz", 8);
  TrainOptions foreign = more;
  foreign.cache = dir + "/other.npz";
  foreign.checkpoint = dir + "/foreign.ckpt";
  CHECK_THROWS_WITH(train(foreign), Catch::Contains("first.safetensors") && Catch::Contains("differ"));
  CHECK_FALSE(std::filesystem::exists(foreign.checkpoint));
  // Unless the run says the cache holds other clips: then it trains on in the file's standardization,
  // which the record keeps (the cache's own statistics would be written otherwise).
  foreign.other_data = true;
  train(foreign);
  const auto foreign_stats = flow::train::read_checkpoint(foreign.checkpoint).tensors.at("norm.pose_mean");
  const auto file_stats = flow::train::read_checkpoint(more.checkpoint).tensors.at("norm.pose_mean");
  CHECK(max_abs(foreign_stats - file_stats) == 0.0);

  // A pose predictor is added to a file without one; a file's own predictor is not resized.
  TrainOptions predicted = more;
  predicted.model.hyper.predictor = 8;
  predicted.sizes_asked = {"--predictor"};
  predicted.checkpoint = dir + "/predicted.ckpt";
  train(predicted);
  export_model(predicted.checkpoint, dir + "/predicted.safetensors", flow::WeightFormat::F32, "test export");
  TrainOptions resized = predicted;
  resized.init = dir + "/predicted.safetensors";
  resized.model.hyper.predictor = 16;
  resized.checkpoint = dir + "/resized.ckpt";
  CHECK_THROWS_WITH(train(resized),
                    Catch::Contains("predicted.safetensors") && Catch::Contains("--predictor 8, not the 16"));
  resized.model.hyper.predictor = 8;  // the file's own width: training goes on
  CHECK(train(resized).train_steps == 10);
  std::filesystem::remove_all(dir);
}
