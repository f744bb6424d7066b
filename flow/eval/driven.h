// driven.h — the viewer's case: a character driven by held commands, measured against the data.
//
// The evaluation drives each test clip with its own recorded controls; a user holds a key. Here
// every model starts from its bundled seed and is driven by commands held for 15 s (the courses:
// held walks across the data's walking speeds and beyond, the viewer's run, turns, a walk-run-walk
// change), several seeds, at the viewer's temperature, in four modes:
//   integrated        the root integrates the command exactly, raw output (the paper's sampling)
//   integrated+lock   the same, feet locked live (foot_lock.h), as the viewer shows it
//   follow            root motion (root_follow.h): the root follows the planted heels
//   follow+lock       root motion with the live lock
// Each course has judged spans (the last 10 s of a held command; each phase of the change). Per
// span, pooled over seeds: the heels' planted speed (foot_contact.h, median over contact frames),
// heel contacts per second (cadence), step length (between heel plants), the hips' achieved speed
// against the command, divergences. Each span is compared with the test split's clips of its gait
// (walks, or runs) whose hips speed is nearest the command, measured the same way.
//
// Contents:  courses · results · running
#pragma once
#include "flow/eval/evaluation.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace flow {

// ---------------------------------------------------------------- courses
struct DrivenSegment {
  float seconds = 0, forward_mps = 0, turn_dps = 0;
};

struct DrivenSpan {
  std::string name;  // the row's name: "walk 1.4 m/s", "walk-run-walk: run"
  float from_s = 0, to_s = 0;
  bool run = false;  // judged against the data's runs, else its walks
  float forward_mps = 0, turn_dps = 0;
};

struct DrivenCourse {
  std::vector<DrivenSegment> segments;  // held one after another from the seed
  std::vector<DrivenSpan> spans;
  float seconds() const;
};

// The study's courses: walks at 0.9, 1.2, 1.4, 1.6 m/s, a run at 3.0, turns of ±30°/s at 1.2 m/s,
// and 1.4 → 3.0 → 1.4 m/s, 5 s each.
std::vector<DrivenCourse> driven_courses();

enum class DrivenMode { Integrated, IntegratedLocked, Follow, FollowLocked };
constexpr DrivenMode kDrivenModes[] = {DrivenMode::Integrated, DrivenMode::IntegratedLocked, DrivenMode::Follow,
                                       DrivenMode::FollowLocked};
const char* driven_mode_name(DrivenMode mode);

struct DrivenOptions {
  int seeds = 3;
  float temperature = 0.8f;          // the viewer's default
  int threads = 0;                   // 0: the evaluation's
  float reference_band_mps = 0.15f;  // data clips within this of the command, at least min_reference of them
  int min_reference = 3;
  std::vector<DrivenCourse> courses = driven_courses();
};

// ---------------------------------------------------------------- results
struct GaitMeasure {
  double skate_mps = 0;       // heels' median planted speed; NaN: no contact frames
  double skate_mean_mps = 0;  // their mean
  double cadence_hz = 0;      // heel contacts per second, both heels
  double hips_mps = 0;        // hips' speed over the ground
  double step_m = 0;          // mean distance between consecutive heel plants on the floor (NaN: fewer than two)
  int contact_frames = 0;
  bool has_contacts() const { return contact_frames > 0; }
};

struct DrivenReference {   // the data's clips of a span's gait near its speed
  std::vector<int> clips;  // into Evaluation::clips
  double min_mps = 0, max_mps = 0;
  GaitMeasure gait;
};

struct DrivenRow {
  int model = 0, course = 0, span = 0;
  DrivenMode mode = DrivenMode::Integrated;
  GaitMeasure gait;              // pooled over seeds
  double reference_skate = NAN;  // the span's reference, m/s
  int runs = 0, diverged = 0;
  double skate_ratio() const;  // skate / the reference's; NaN without contacts
};

struct DrivenStudy {
  DrivenOptions options;
  std::vector<std::vector<DrivenReference>> references;  // [course][span]
  std::vector<DrivenRow> rows;                           // model-major, then mode, course, span
  double run_seconds = 0;
  long long generated_frames = 0;
  const DrivenRow* find(int model, int course, int span, DrivenMode mode) const;
};

// ---------------------------------------------------------------- running
// The heel contacts the block measures with (foot_contact.h's, but a heel gliding under 2 m/s is
// planted: a model that walks where it was asked to run slides its feet, it does not fly).
FootContactOptions driven_contacts();
// Gait measures of world markers (kPoseDim x T) at `fps`; several clips pool their contact frames.
GaitMeasure measure_gait(const std::vector<const Clip*>& clips);

// Every model of `eval` (loaded; its clips the data reference) over every course and mode.
DrivenStudy run_driven(const Evaluation& eval, const DrivenOptions& options = {});

// One course from a model's seed: world markers per frame (kPoseDim x T) of `seeds` runs, and the
// frame each diverged at (-1: never).
struct DrivenRuns {
  std::vector<Eigen::MatrixXf> world;
  std::vector<int> diverged_at;
};
DrivenRuns drive_course(const FlowModel& model, const DrivenCourse& course, DrivenMode mode, int seeds,
                        float temperature);

// report.md's section and tables.json's "driven".
std::string driven_markdown(const Evaluation& eval, const DrivenStudy& study);
nlohmann::json driven_json(const Evaluation& eval, const DrivenStudy& study);

}  // namespace flow
