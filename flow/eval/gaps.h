// gaps.h — real gaps: mocap takes lose markers for a while, not for ever. One window of missing
// markers amid complete frames, filled by each model (over the time-reversed clip, and forward) and
// by the two fills a mocap suite has: linear interpolation and a cubic spline of the world
// positions across the gap. Published work on mocap gaps (Skurowski and Pawlyta, Sensors 2021)
// finds interpolation best on short gaps and learned models better from ~50 samples on; this
// measures where the crossover is on our data.
//
// Per clip the gap is centred in the clip; a model fills a slice of T_h complete frames, the gap
// and T_h complete frames (reverse runs from the end, so it meets the gap with the T_h frames after
// it as history; forward with those before). Every gap length uses the same clips, those long
// enough for the longest gap (evenly spaced, at most `clips` of them), so the lengths compare.
// The spline is a cubic B-spline interpolating `spline_context` frames on each side of the gap
// (Eigen's SplineFitting), parameterized by time.
//
// Contents:  options · results · running · report
#pragma once
#include "flow/eval/evaluation.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace flow {

// ---------------------------------------------------------------- options
struct GapOptions {
  std::vector<float> seconds = {0.5f, 1.0f, 2.0f, 4.0f};
  std::vector<std::string> missing = {"left-arm", "legs", "random:0.3"};
  int clips = 24;          // at most this many clips (those long enough for the longest gap)
  int spline_context = 5;  // frames each side of the gap that the spline interpolates
};

// ---------------------------------------------------------------- results
enum class GapFill { Linear, Spline, ModelReverse, ModelForward };
const char* gap_fill_name(GapFill fill);  // "linear", "spline", "reverse", "forward"

struct GapResult {
  int config = 0;  // into GapStudy::configs
  int gap_frames = 0;
  GapFill fill = GapFill::Linear;
  int model = -1;       // into Evaluation::models; -1 for the baselines
  double error_mm = 0;  // mean distance of the filled markers to the truth over the gap's frames
  double max_mm = 0;    // the largest clip mean
  int diverged = 0;     // clips whose fill diverged
};

struct GapStudy {
  GapOptions options;
  std::vector<int> clips;  // into Evaluation::clips
  std::vector<MissingConfig> configs;
  std::vector<GapResult> results;  // config-major, then gap length, then fill
  double run_seconds = 0;
  long long filled_frames = 0;  // frames the models ran over
};

// ---------------------------------------------------------------- running
// Gap lengths no test clip can hold are left out (an empty study when none fits). Throws
// flow::Error for bad MARKERS text or gap lengths under one frame.
GapStudy run_gaps(const Evaluation& eval, const GapOptions& options = {});

// The report's section (a table per configuration: fills against gap length, and where the best
// model first beats both interpolations) and tables.json's "gaps".
std::string gaps_markdown(const Evaluation& eval, const GapStudy& study);
nlohmann::json gaps_json(const Evaluation& eval, const GapStudy& study);

// The linear and spline fills of one clip's markers `mask` on frames [first, last) (exposed for
// tests): a copy of `markers` with those entries replaced.
Eigen::MatrixXf interpolate_gap(const Eigen::MatrixXf& markers, const MarkerMask& mask, int first, int last,
                                GapFill fill, int spline_context = 5);

}  // namespace flow
