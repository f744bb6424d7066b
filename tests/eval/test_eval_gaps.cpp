// test_eval_gaps.cpp — the interpolation baselines of the real-gap rows (gaps.h).
#include "flow/eval/gaps.h"

#include "flow/core/error.h"

#include <catch2/catch.hpp>

using namespace flow;

namespace {

// Every marker moving along x(t) = f(t), y and z fixed.
template <class F>
Eigen::MatrixXf moving_markers(int frames, const F& f) {
  Eigen::MatrixXf m(kPoseDim, frames);
  for (int t = 0; t < frames; ++t)
    for (int j = 0; j < kMarkers; ++j) m.block<3, 1>(3 * j, t) = Eigen::Vector3f(f(t), 0.1f * j, 1.0f);
  return m;
}

MarkerMask left_arm() { return parse_markers("left-arm"); }

}  // namespace

TEST_CASE("gap fills: linear is exact on a straight line, the spline on a cubic", "[gaps]") {
  const MarkerMask mask = left_arm();
  const Eigen::MatrixXf line = moving_markers(40, [](int t) { return 0.05f * t - 0.3f; });
  const Eigen::MatrixXf cubic = moving_markers(40, [](int t) {
    const float u = (t - 20) / 20.0f;
    return u * u * u - 0.5f * u * u + 0.2f * u;
  });
  Eigen::MatrixXf holed = line;
  for (int t = 10; t < 30; ++t)
    for (int j = 0; j < kMarkers; ++j)
      if (mask[size_t(j)]) holed.block<3, 1>(3 * j, t).setConstant(99.0f);  // what was there must not matter
  const Eigen::MatrixXf linear = interpolate_gap(holed, mask, 10, 30, GapFill::Linear);
  CHECK((linear - line).cwiseAbs().maxCoeff() < 1e-5f);

  const Eigen::MatrixXf spline = interpolate_gap(cubic, mask, 10, 30, GapFill::Spline, 5);
  CHECK((spline - cubic).cwiseAbs().maxCoeff() < 1e-4f);
  const Eigen::MatrixXf straight = interpolate_gap(cubic, mask, 10, 30, GapFill::Linear);
  CHECK((straight - cubic).cwiseAbs().maxCoeff() > 1e-2f);  // a line cannot follow the curve
  // Markers outside the mask, and frames outside the gap, come out as given.
  for (int j = 0; j < kMarkers; ++j)
    if (!mask[size_t(j)]) CHECK(spline.middleRows(3 * j, 3) == cubic.middleRows(3 * j, 3));
  CHECK(spline.leftCols(10) == cubic.leftCols(10));
  CHECK(spline.rightCols(10) == cubic.rightCols(10));
}

TEST_CASE("gap fills need a complete frame on each side", "[gaps]") {
  const Eigen::MatrixXf m = moving_markers(20, [](int t) { return float(t); });
  CHECK_THROWS_AS(interpolate_gap(m, left_arm(), 0, 5, GapFill::Linear), Error);
  CHECK_THROWS_AS(interpolate_gap(m, left_arm(), 5, 20, GapFill::Spline), Error);
  CHECK_THROWS_AS(interpolate_gap(m, left_arm(), 8, 8, GapFill::Linear), Error);
  // Near the clip's ends the spline uses what context there is.
  const Eigen::MatrixXf near_end = interpolate_gap(m, left_arm(), 2, 18, GapFill::Spline, 5);
  CHECK(near_end.allFinite());
}
