// cmd_edit.cpp — `flowstep edit regenerate | splice | trim | delete`: edits of takes, each writing a
// new take (flow/model/take_edit.h), never over its input.
//   regenerate IN.npz --span A:B [--seed S] [--temperature T] [--model M] [--speed X] [--turn D] -o OUT.npz
//   splice A.npz B.npz --transition SECONDS [--seed S] [--temperature T] [--model M] -o OUT.npz
//   trim IN.npz --span A:B -o OUT.npz
//   delete IN.npz --span A:B [--seed S] [--temperature T] [--model M] -o OUT.npz
// The model, temperature and seed default to the input take's own (its provenance, take.h); a model
// file that changed since the take was made is said so. Each generated join is reported: its
// whole-body acceleration and how far feet planted across it moved (join_check.h).
#include "app/commands.h"
#include "app/edit_output.h"
#include "flow/exchange/take.h"
#include "flow/io/file_hash.h"
#include "flow/model/model_file.h"
#include "flow/model/take_edit.h"
#include "flow/motion/join_check.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace app {
namespace {

struct EditOptions {
  std::string input, second, span, model, output;
  uint64_t seed = 0;
  float temperature = -1;  // < 0: the input's
  float transition_s = 1.0f;
  float blend_s = 0.6f;
  int candidates = 8;
  flow::ControlEdit controls;  // regenerate: the span's speed scaled, a turn added
};

// The model an edit generates with: --model, else the one the take names.
std::string model_for(const EditOptions& o, const flow::Take& take) {
  if (!o.model.empty()) return o.model;
  if (take.provenance.model.empty())
    throw flow::Error(o.input + ": names no model (not a generated take): pass --model");
  if (!std::filesystem::exists(take.provenance.model))
    throw flow::Error(o.input + ": its model " + take.provenance.model + " is not there: pass --model");
  return take.provenance.model;
}

flow::SpanFillOptions fill_options(const EditOptions& o, const flow::Take& take) {
  if (!(o.blend_s >= 0 && o.blend_s <= 10)) throw flow::Error("--blend must be in [0, 10] seconds");
  if (o.candidates < 1 || o.candidates > 64) throw flow::Error("--candidates must be in [1, 64]");
  flow::SpanFillOptions f;
  f.temperature = o.temperature >= 0                ? o.temperature
                  : take.provenance.temperature > 0 ? take.provenance.temperature
                                                    : 0.8f;
  if (!std::isfinite(f.temperature) || f.temperature > 10) throw flow::Error("--temperature must be in [0, 10]");
  f.seed = o.seed;
  f.candidates = o.candidates;
  f.blend_s = o.blend_s;
  return f;
}

void warn_if_model_changed(const flow::Take& take, const std::string& input, const std::string& model,
                           const std::string& hash) {
  if (!take.provenance.model_hash.empty() && take.provenance.model == model && take.provenance.model_hash != hash)
    std::fprintf(stderr, "flowstep: warning: %s: the model file %s changed since the take was made (%s, now %s)\n",
                 input.c_str(), model.c_str(), take.provenance.model_hash.c_str(), hash.c_str());
}

// The new take's provenance: the input's, this edit appended.
flow::TakeProvenance edited(const flow::Take& input, const std::string& edit, const std::string& model,
                            const std::string& hash, const flow::SpanFillOptions* fill, nlohmann::json step) {
  flow::TakeProvenance p = input.provenance;
  p.made_by = "edit " + edit;
  if (fill) {
    p.model = model;
    p.model_hash = hash;
    p.seed = fill->seed;
    p.temperature = fill->temperature;
    step["model"] = model, step["seed"] = fill->seed, step["temperature"] = fill->temperature;
  }
  step["edit"] = edit;
  if (!p.edits.is_array()) p.edits = nlohmann::json::array();
  p.edits.push_back(step);
  return p;
}

void report_joins(const flow::Clip& clip, const flow::EditInfo& info) {
  for (const int frame : {info.generated.begin, info.generated.end}) {
    if (frame < 1 || frame + 1 >= clip.frames() || info.generated.end <= info.generated.begin) continue;
    const flow::JoinCheck join = flow::check_join(clip, frame);
    std::fprintf(stderr, "; join at %.2f s: body acceleration %.2f m/s^2, %d planted feet moved %.1f cm",
                 frame / double(clip.fps), join.acceleration_mps2, join.planted_feet, 100 * join.planted_step_m);
  }
}

void run_edit(const std::string& edit, const EditOptions& o) {
  check_take_output(o.output, {o.input, o.second, o.model});
  const flow::Take take = flow::load_take(o.input);
  flow::Take out;
  out.origin = take.origin;
  flow::EditInfo info;
  nlohmann::json step = {{"input", o.input}};
  std::string model_file, hash;
  std::unique_ptr<flow::FlowModel> model;
  flow::SpanFillOptions fill;
  const bool generates = edit != "trim";
  if (generates) {
    model_file = model_for(o, take);
    hash = flow::file_fingerprint(model_file);
    warn_if_model_changed(take, o.input, model_file, hash);
    model = std::make_unique<flow::FlowModel>(flow::load_model(model_file));
    fill = fill_options(o, take);
    out.origin.model = model_file;
    out.origin.feet_locked = true;
  }
  if (edit == "splice") {
    const flow::Take second = flow::load_take(o.second);
    if (!(o.transition_s > 0 && o.transition_s <= 60)) throw flow::Error("--transition must be in (0, 60] seconds");
    const int frames = std::max(1, int(std::lround(o.transition_s * take.clip.fps)));
    out.clip = flow::splice_takes(*model, take.clip, second.clip, frames, fill, o.input, o.second, &info);
    step["second"] = o.second, step["transition_s"] = o.transition_s;
  } else {
    double a = 0, b = 0;
    flow::parse_span(o.span, "--span", a, b);
    const flow::FrameSpan span = flow::span_frames(take.clip, a, b, o.input);
    step["span_s"] = {a, b}, step["frames"] = {span.begin, span.end};
    if (edit == "regenerate") {
      out.clip = flow::regenerate_span(*model, take.clip, span, fill, o.input, &info, o.controls);
      if (o.controls.changes()) step["speed_scale"] = o.controls.speed_scale, step["turn_dps"] = o.controls.turn_dps;
    } else if (edit == "delete")
      out.clip = flow::delete_span(*model, take.clip, span, fill, o.input, &info);
    else
      out.clip = flow::trim_take(take.clip, span);
  }
  if (generates) step["candidate"] = info.fill.candidate, step["arrival_error_m"] = info.fill.arrival_error_m;
  out.provenance = edited(take, edit, model_file, hash, generates ? &fill : nullptr, step);
  flow::save_take(o.output, out);

  std::fprintf(stderr, "%s %s: %d frames -> %s, %d frames at %g fps", edit.c_str(), o.input.c_str(), take.clip.frames(),
               o.output.c_str(), out.clip.frames(), out.clip.fps);
  if (generates) {
    std::fprintf(stderr, "; frames %d..%d generated by %s (temperature %g, seed %llu, candidate %d of %d)",
                 info.generated.begin, info.generated.end - 1, model_file.c_str(), fill.temperature,
                 static_cast<unsigned long long>(fill.seed), info.fill.candidate, fill.candidates);
    report_joins(out.clip, info);
  }
  std::fputc('\n', stderr);
}

bool op_is_regenerate(const char* name) { return std::string(name) == "regenerate"; }

void add_generation_options(CLI::App* cmd, EditOptions& o) {
  cmd->add_option("--model", o.model, "Model (.safetensors; default: the one the take names)");
  cmd->add_option("--seed", o.seed, "Random seed")->capture_default_str();
  cmd->add_option("--temperature", o.temperature, "Sampling temperature (default: the take's, else 0.8)");
  cmd->add_option("--candidates", o.candidates, "Sequences sampled; the one that joins best is kept")
      ->capture_default_str();
  cmd->add_option("--blend", o.blend_s, "Seconds at the end of a generated span that ease into the frames after")
      ->capture_default_str();
}

}  // namespace

void add_edit_command(CLI::App& root) {
  CLI::App* edit = root.add_subcommand("edit", "Edit takes: regenerate a span, splice, trim, delete (new .npz each)");
  edit->require_subcommand(1);
  const auto add = [&](const char* name, const char* help, bool span, bool generates, bool second) {
    auto o = std::make_shared<EditOptions>();
    CLI::App* cmd = edit->add_subcommand(name, help);
    cmd->add_option("input", o->input, second ? "The first take (.npz)" : "The take (.npz, .bvh or .csv)")->required();
    if (second) {
      cmd->add_option("second", o->second, "The take that follows (.npz, .bvh or .csv)")->required();
      cmd->add_option("--transition", o->transition_s, "Seconds of generated transition between them")
          ->capture_default_str();
    }
    if (span) cmd->add_option("--span", o->span, "Seconds A:B of the take")->required();
    if (generates) add_generation_options(cmd, *o);
    if (op_is_regenerate(name)) {
      cmd->add_option("--speed", o->controls.speed_scale,
                      "Scale the span's speed by this (eased in and out; the frames after are moved to continue)")
          ->capture_default_str();
      cmd->add_option("--turn", o->controls.turn_dps, "Add this turn to the span, degrees/s")->capture_default_str();
    }
    cmd->add_option("-o,--output", o->output, "Output take (.npz, written atomically; never an input)")->required();
    const std::string op = name;
    cmd->callback([o, op] { run_edit(op, *o); });
  };
  add("regenerate", "Generate a span again (frames outside it kept), joining both ends", true, true, false);
  add("splice", "The first take, a generated transition, the second moved rigidly to continue", false, true, true);
  add("trim", "Keep only a span", true, false, false);
  add("delete", "Remove a span; the frames after it continue through a generated transition", true, true, false);
}

}  // namespace app
