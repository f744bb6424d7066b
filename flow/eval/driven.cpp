#include "flow/eval/driven.h"

#include "flow/core/error.h"
#include "flow/core/parallel_for.h"
#include "flow/eval/walk_check.h"
#include "flow/model/generator.h"
#include "flow/motion/foot_lock.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

// Contents: courses · measuring · driving · the study
namespace flow {

// ---------------------------------------------------------------- courses
float DrivenCourse::seconds() const {
  float total = 0;
  for (const DrivenSegment& s : segments) total += s.seconds;
  return total;
}

std::vector<DrivenCourse> driven_courses() {
  std::vector<DrivenCourse> courses;
  const auto held = [&](const std::string& name, float forward, float turn, bool run) {
    courses.push_back({{{15, forward, turn}}, {{name, 5, 15, run, forward, turn}}});
  };
  for (float speed : {0.9f, 1.2f, 1.4f, 1.6f}) {
    char name[32];
    std::snprintf(name, sizeof name, "walk %.1f m/s", speed);
    held(name, speed, 0, false);
  }
  held("run 3.0 m/s", 3.0f, 0, true);
  held("walk 1.2 m/s, +30°/s", 1.2f, 30, false);
  held("walk 1.2 m/s, -30°/s", 1.2f, -30, false);
  courses.push_back({{{5, 1.4f, 0}, {5, 3.0f, 0}, {5, 1.4f, 0}},
                     {{"walk-run-walk: run", 6, 10, true, 3.0f, 0}, {"walk-run-walk: walk", 11, 15, false, 1.4f, 0}}});
  return courses;
}

const char* driven_mode_name(DrivenMode mode) {
  switch (mode) {
    case DrivenMode::Integrated:
      return "integrated";
    case DrivenMode::IntegratedLocked:
      return "integrated+lock";
    case DrivenMode::Follow:
      return "follow";
    case DrivenMode::FollowLocked:
      return "follow+lock";
  }
  return "?";
}

double DrivenRow::skate_ratio() const { return gait.has_contacts() ? gait.skate_mps / reference_skate : NAN; }

const DrivenRow* DrivenStudy::find(int model, int course, int span, DrivenMode mode) const {
  for (const DrivenRow& r : rows)
    if (r.model == model && r.course == course && r.span == span && r.mode == mode) return &r;
  return nullptr;
}

// ---------------------------------------------------------------- measuring
FootContactOptions driven_contacts() {
  FootContactOptions o;
  o.swing_mps = 2.0f;  // a gliding heel (a walk held at a run's speed) still counts as planted
  return o;
}

GaitMeasure measure_gait(const std::vector<const Clip*>& clips) {
  SkatePool pool;
  double seconds = 0, hips_distance = 0, step_sum = 0;
  int contacts = 0, steps = 0;
  for (const Clip* clip : clips) {
    if (clip->frames() < 2) continue;
    std::vector<FootContact> planted;  // both heels' contacts, in time order
    for (int heel : {LHeel, RHeel}) {
      const FootContacts foot = foot_contacts(*clip, heel, driven_contacts());
      add(pool, foot);
      contacts += int(foot.contacts.size());
      planted.insert(planted.end(), foot.contacts.begin(), foot.contacts.end());
    }
    // A step: from one heel's plant to the other's next, measured on the floor between where they stood.
    std::sort(planted.begin(), planted.end(),
              [](const FootContact& a, const FootContact& b) { return a.begin < b.begin; });
    for (size_t i = 1; i < planted.size(); ++i) {
      const Eigen::Vector3f d = planted[i].planted - planted[i - 1].planted;
      step_sum += std::hypot(d.x(), d.z());
      ++steps;
    }
    const double clip_seconds = clip->frames() / double(clip->fps);
    seconds += clip_seconds;
    hips_distance += hips_ground_speed(clip->markers, clip->fps) * clip_seconds;
  }
  const SkateStats skate = finish(pool);
  GaitMeasure g;
  g.contact_frames = skate.contact_frames;
  g.skate_mps = skate.valid() ? skate.median_mps : NAN;
  g.cadence_hz = seconds > 0 ? contacts / seconds : 0;
  g.hips_mps = seconds > 0 ? hips_distance / seconds : 0;
  g.skate_mean_mps = skate.valid() ? skate.mean_mps : NAN;
  g.step_m = steps > 0 ? step_sum / steps : NAN;
  return g;
}

// ---------------------------------------------------------------- driving
namespace {

struct Column {
  const DrivenCourse* course = nullptr;
  int seed = 0;
};

bool locked(DrivenMode m) { return m == DrivenMode::IntegratedLocked || m == DrivenMode::FollowLocked; }
bool following(DrivenMode m) { return m == DrivenMode::Follow || m == DrivenMode::FollowLocked; }

// Every column's course from the model's seed in one batch; world markers and divergence per column.
DrivenRuns drive_columns(const FlowModel& model, const std::vector<Column>& columns, DrivenMode mode,
                         float temperature) {
  const int batch = int(columns.size());
  GeneratorOptions options;
  options.temperature = temperature;
  options.follow_feet = following(mode);
  Generator gen = make_generator(model, batch, options);
  std::vector<FootLock> locks;
  int frames = 0;
  for (int b = 0; b < batch; ++b) {
    start_from_model_seed(gen, b, uint64_t(columns[size_t(b)].seed) * 7919 + 17);
    if (locked(mode)) locks.push_back(make_foot_lock(model.fps));
    frames = std::max(frames, int(std::lround(columns[size_t(b)].course->seconds() * model.fps)));
  }
  DrivenRuns runs;
  runs.world.assign(size_t(batch), Eigen::MatrixXf(kPoseDim, frames));
  Eigen::MatrixXf controls(kControlDim, batch);
  for (int t = 0; t < frames; ++t) {
    for (int b = 0; b < batch; ++b) {
      const DrivenCourse& course = *columns[size_t(b)].course;
      float at = (t + 0.5f) / model.fps;
      DrivenSegment held = course.segments.back();
      for (const DrivenSegment& s : course.segments) {
        if (at < s.seconds) {
          held = s;
          break;
        }
        at -= s.seconds;
      }
      const Eigen::Vector3f c = controls_from_rates(held.forward_mps, 0, held.turn_dps, model.fps);
      for (int i = 0; i < kControlDim; ++i) controls(i, b) = c[i];  // (not col() = c: GCC 12 misreads its bounds)
    }
    step(gen, controls, locks);
    for (int b = 0; b < batch; ++b) runs.world[size_t(b)].col(t) = gen.world.col(b);
  }
  runs.diverged_at = gen.diverged_at;
  return runs;
}

}  // namespace

DrivenRuns drive_course(const FlowModel& model, const DrivenCourse& course, DrivenMode mode, int seeds,
                        float temperature) {
  std::vector<Column> columns;
  for (int s = 0; s < seeds; ++s) columns.push_back({&course, s});
  return drive_columns(model, columns, mode, temperature);
}

// ---------------------------------------------------------------- the study
namespace {

bool is_run_clip(const std::string& name) { return name.find("run") != std::string::npos; }
bool is_walk_clip(const std::string& name) { return name.find("walk") != std::string::npos; }

DrivenReference reference_for(const Evaluation& eval, const DrivenSpan& span, const std::vector<double>& speeds,
                              const DrivenOptions& o) {
  std::vector<int> candidates;
  for (int c = 0; c < int(eval.clips.size()); ++c) {
    const std::string& name = eval.clips[size_t(c)].name;
    if (span.run ? is_run_clip(name) : is_walk_clip(name)) candidates.push_back(c);
  }
  const auto off = [&](int c) { return std::abs(speeds[size_t(c)] - std::abs(span.forward_mps)); };
  std::sort(candidates.begin(), candidates.end(), [&](int a, int b) { return off(a) < off(b); });
  DrivenReference ref;
  for (int c : candidates)
    if (off(c) <= o.reference_band_mps || int(ref.clips.size()) < o.min_reference) ref.clips.push_back(c);
  std::vector<const Clip*> clips;
  ref.min_mps = INFINITY;
  ref.max_mps = 0;
  for (int c : ref.clips) {
    clips.push_back(&eval.clips[size_t(c)].world);
    ref.min_mps = std::min(ref.min_mps, speeds[size_t(c)]);
    ref.max_mps = std::max(ref.max_mps, speeds[size_t(c)]);
  }
  ref.gait = measure_gait(clips);
  return ref;
}

}  // namespace

DrivenStudy run_driven(const Evaluation& eval, const DrivenOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  if (eval.models.empty()) throw Error("driven: no models");
  if (options.seeds < 1) throw Error("driven: seeds must be at least 1");
  DrivenStudy study;
  study.options = options;
  std::vector<double> speeds;
  for (const EvalClip& c : eval.clips) speeds.push_back(hips_ground_speed(c.world.markers, c.world.fps));
  for (const DrivenCourse& course : options.courses) {
    study.references.emplace_back();
    for (const DrivenSpan& span : course.spans)
      study.references.back().push_back(reference_for(eval, span, speeds, options));
  }

  // One job per model and mode: every course and seed as the columns of one generator.
  const int modes = int(std::size(kDrivenModes)), jobs = int(eval.models.size()) * modes;
  std::vector<std::vector<DrivenRow>> rows(static_cast<size_t>(jobs));
  std::vector<long long> frames(static_cast<size_t>(jobs), 0);
  parallel_for(jobs, options.threads > 0 ? options.threads : eval.threads, [&](int job) {
    const int m = job / modes;
    const DrivenMode mode = kDrivenModes[job % modes];
    const FlowModel& model = eval.models[size_t(m)].model;
    std::vector<Column> columns;
    for (const DrivenCourse& course : options.courses)
      for (int s = 0; s < options.seeds; ++s) columns.push_back({&course, s});
    const DrivenRuns runs = drive_columns(model, columns, mode, options.temperature);
    for (const Eigen::MatrixXf& w : runs.world) frames[size_t(job)] += w.cols();
    for (int c = 0; c < int(options.courses.size()); ++c) {
      const DrivenCourse& course = options.courses[size_t(c)];
      for (int sp = 0; sp < int(course.spans.size()); ++sp) {
        const DrivenSpan& span = course.spans[size_t(sp)];
        const int from = int(std::lround(span.from_s * model.fps)), to = int(std::lround(span.to_s * model.fps));
        DrivenRow row;
        row.model = m;
        row.course = c;
        row.span = sp;
        row.mode = mode;
        std::vector<Clip> kept;
        for (int s = 0; s < options.seeds; ++s) {
          const size_t column = size_t(c * options.seeds + s);
          ++row.runs;
          const int diverged_at = runs.diverged_at[column];  // a generated frame; the span's frames count from 0
          if (diverged_at >= 0 && diverged_at < to) {
            ++row.diverged;
            continue;
          }
          Clip clip;
          clip.fps = model.fps;
          clip.markers = runs.world[column].middleCols(from, to - from);
          kept.push_back(std::move(clip));
        }
        std::vector<const Clip*> pointers;
        for (const Clip& k : kept) pointers.push_back(&k);
        row.gait = measure_gait(pointers);
        row.reference_skate = study.references[size_t(c)][size_t(sp)].gait.skate_mps;
        rows[size_t(job)].push_back(row);
      }
    }
  });
  for (int job = 0; job < jobs; ++job) {
    study.rows.insert(study.rows.end(), rows[size_t(job)].begin(), rows[size_t(job)].end());
    study.generated_frames += frames[size_t(job)];
  }
  study.run_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return study;
}

}  // namespace flow
