// test_reconstruct.cpp — filling missing markers: observations untouched, holes filled, both modes,
// batching and bad input.
#include "flow/core/error.h"
#include "flow/model/development_model.h"
#include "flow/model/reconstruct.h"
#include "flow/motion/synthetic_walk.h"

#include <catch2/catch.hpp>

namespace {

flow::Clip walk_clip(float seconds) {
  flow::WalkOptions o;
  o.seconds = seconds;
  o.turn_dps = 15.0f;
  return flow::synthetic_walk(o).clip;
}

// Largest change at observed and at missing markers.
std::pair<float, float> changes(const flow::Clip& before, const flow::Clip& after,
                                const std::vector<flow::MarkerMask>& missing) {
  float observed = 0, filled = 0;
  for (int t = 0; t < before.frames(); ++t)
    for (int j = 0; j < flow::kMarkers; ++j) {
      const float d =
          (before.markers.block<3, 1>(3 * j, t) - after.markers.block<3, 1>(3 * j, t)).cwiseAbs().maxCoeff();
      (missing[size_t(t)][size_t(j)] ? filled : observed) =
          std::max(missing[size_t(t)][size_t(j)] ? filled : observed, d);
    }
  return {observed, filled};
}

}  // namespace

TEST_CASE("reconstruct: observed markers never change, missing ones are filled", "[reconstruct]") {
  const flow::FlowModel model = flow::make_development_model(flow::Variant::STMG, 21, flow::small_hyperparameters());
  const flow::Clip clip = walk_clip(4.0f);
  const std::vector<flow::MarkerMask> missing =
      flow::missing_on_frames(flow::parse_markers("left-arm,RKnee"), clip.frames(), 20, 60);
  for (flow::FillMode mode : {flow::FillMode::Reverse, flow::FillMode::Forward}) {
    flow::ReconstructOptions options;
    options.mode = mode;
    const flow::Reconstruction r = flow::reconstruct(model, clip, missing, options);
    REQUIRE(r.clip.frames() == clip.frames());
    CHECK(r.clip.markers.allFinite());
    const auto [observed, filled] = changes(clip, r.clip, missing);
    CHECK(observed == 0.0f);  // bit for bit
    CHECK(filled > 1e-3f);    // the holes hold the model's markers, not the truth
    CHECK(r.diverged_at == -1);
    CHECK(r.log_likelihood.size() == clip.frames());
    CHECK(std::isfinite(r.log_likelihood[40]));
    CHECK(r.clip.controls.cols() == clip.frames());
  }
}

TEST_CASE("reconstruct: reverse and forward modes differ; markers missing throughout stay finite", "[reconstruct]") {
  const flow::FlowModel model = flow::make_development_model(flow::Variant::SMG, 22, flow::small_hyperparameters());
  const flow::Clip clip = walk_clip(3.0f);
  const std::vector<flow::MarkerMask> missing =
      flow::missing_on_frames(flow::parse_markers("legs"), clip.frames(), 0, clip.frames());
  flow::ReconstructOptions reverse, forward;
  forward.mode = flow::FillMode::Forward;
  const flow::Reconstruction a = flow::reconstruct(model, clip, missing, reverse);
  const flow::Reconstruction b = flow::reconstruct(model, clip, missing, forward);
  CHECK(a.clip.markers.allFinite());
  CHECK(b.clip.markers.allFinite());
  CHECK((a.clip.markers - b.clip.markers).cwiseAbs().maxCoeff() > 1e-3f);
  CHECK(changes(clip, a.clip, missing).first == 0.0f);
  // Running order: reverse scores the last T_h frames' context, forward the first.
  CHECK(std::isnan(a.log_likelihood[clip.frames() - 1]));
  CHECK(std::isfinite(a.log_likelihood[0]));
  CHECK(std::isnan(b.log_likelihood[0]));
  // Temperature 0 is deterministic.
  CHECK(flow::reconstruct(model, clip, missing, reverse).clip.markers == a.clip.markers);
}

TEST_CASE("reconstruct: a batch of clips equals one clip at a time", "[reconstruct]") {
  const flow::FlowModel model = flow::make_development_model(flow::Variant::MG, 23, flow::small_hyperparameters());
  const std::vector<flow::Clip> clips = {walk_clip(3.0f), walk_clip(2.0f)};
  const std::vector<std::vector<flow::MarkerMask>> missing = {
      flow::missing_on_frames(flow::parse_markers("right-arm"), clips[0].frames(), 0, 30),
      flow::missing_on_frames(flow::parse_markers("random:0.4:3"), clips[1].frames(), 10, 40)};
  const std::vector<flow::Reconstruction> batch = flow::reconstruct(model, clips, missing);
  for (size_t i = 0; i < clips.size(); ++i) {
    const flow::Reconstruction alone = flow::reconstruct(model, clips[i], missing[i]);
    CHECK((alone.clip.markers - batch[i].clip.markers).cwiseAbs().maxCoeff() < 1e-3f);
  }
}

TEST_CASE("reconstruct: bad input is an error", "[reconstruct]") {
  const flow::FlowModel model = flow::make_development_model(flow::Variant::MG, 24, flow::small_hyperparameters());
  const flow::Clip clip = walk_clip(2.0f);
  const auto all = [&](const flow::Clip& c) { return flow::missing_on_frames({}, c.frames(), 0, c.frames()); };
  flow::Clip shorter = clip;
  shorter.markers = clip.markers.leftCols(model.history());
  CHECK_THROWS_WITH(flow::reconstruct(model, shorter, all(shorter)), Catch::Contains("needs more than"));
  flow::Clip slow = clip;
  slow.fps = 30.0f;
  CHECK_THROWS_WITH(flow::reconstruct(model, slow, all(slow)), Catch::Contains("fps"));
  CHECK_THROWS_WITH(flow::reconstruct(model, clip, all(shorter)), Catch::Contains("masks for"));
  CHECK(flow::parse_fill_mode("reverse") == flow::FillMode::Reverse);
  CHECK_FALSE(flow::parse_fill_mode("backward"));
}

TEST_CASE("reconstruct: anchoring moves each hole by its nearest observed markers' error", "[reconstruct]") {
  using flow::kMarkers;
  Eigen::VectorXf truth(flow::kPoseDim);
  for (int i = 0; i < flow::kPoseDim; ++i) truth[i] = 0.01f * float(i) - 0.2f;
  const Eigen::Vector3f offset(0.03f, -0.02f, 0.05f);
  flow::MarkerMask missing{};
  missing[flow::RHeel] = missing[flow::LHand] = missing[flow::LHandIndex] = true;

  SECTION("a whole-body error is removed exactly") {
    Eigen::VectorXf pose = truth;
    for (int j = 0; j < kMarkers; ++j) pose.segment<3>(3 * j) += offset;
    flow::anchor_holes(missing, truth, pose);
    for (int j : {flow::RHeel, flow::LHand, flow::LHandIndex})
      CHECK((pose.segment<3>(3 * j) - truth.segment<3>(3 * j)).norm() < 1e-6f);
    CHECK((pose.segment<3>(3 * flow::Hip) - truth.segment<3>(3 * flow::Hip) - offset).norm() <
          1e-6f);  // observed: left
  }
  SECTION("the nearest observed markers count, equally; farther ones not") {
    Eigen::VectorXf pose = truth;
    pose.segment<3>(3 * flow::RKnee) += offset;           // RHeel's two neighbours: RKnee and RToe
    pose.segment<3>(3 * flow::RHipJoint) += 10 * offset;  // two steps away: ignored
    pose.segment<3>(3 * flow::LElbow) += offset;          // LHandIndex's nearest observed marker is LElbow, two steps
    flow::anchor_holes(missing, truth, pose);
    CHECK((pose.segment<3>(3 * flow::RHeel) - (truth.segment<3>(3 * flow::RHeel) - offset / 2)).norm() < 1e-6f);
    CHECK((pose.segment<3>(3 * flow::LHandIndex) - (truth.segment<3>(3 * flow::LHandIndex) - offset)).norm() < 1e-6f);
  }
  SECTION("with nothing observed the pose is left as generated") {
    flow::MarkerMask all{};
    all.fill(true);
    Eigen::VectorXf pose = truth;
    pose.segment<3>(3 * flow::Head) += offset;
    const Eigen::VectorXf before = pose;
    flow::anchor_holes(all, truth, pose);
    CHECK(pose == before);
  }
}

TEST_CASE("reconstruct: anchored and the paper's fill differ at the holes only", "[reconstruct]") {
  const flow::FlowModel model = flow::make_development_model(flow::Variant::STMG, 23, flow::small_hyperparameters());
  const flow::Clip clip = walk_clip(3.0f);
  const std::vector<flow::MarkerMask> missing =
      flow::missing_on_frames(flow::parse_markers("RHeel,LHandIndex"), clip.frames(), 0, clip.frames());
  flow::ReconstructOptions anchored, paper;
  paper.anchor = false;
  const flow::Reconstruction a = flow::reconstruct(model, clip, missing, anchored);
  const flow::Reconstruction p = flow::reconstruct(model, clip, missing, paper);
  CHECK(changes(clip, a.clip, missing).first == 0.0f);
  CHECK(changes(clip, p.clip, missing).first == 0.0f);
  CHECK((a.clip.markers - p.clip.markers).cwiseAbs().maxCoeff() > 1e-4f);
  // The anchored heel keeps to its observed neighbours: its bones to RKnee and RToe are nearer the clip's.
  auto bone_error = [&](const flow::Clip& c, int first = 0) {
    double sum = 0;
    for (int t = first; t < c.frames(); ++t)
      for (int other : {flow::RKnee, flow::RToe}) {
        auto length = [&](const flow::Clip& k) {
          return (k.markers.block<3, 1>(3 * flow::RHeel, t) - k.markers.block<3, 1>(3 * other, t)).norm();
        };
        sum += std::abs(length(c) - length(clip));
      }
    return sum;
  };
  CHECK(bone_error(a.clip) < bone_error(p.clip));
  // The seed frames (the clip's last T_h in reverse) are filled again with context, not held.
  const int seed_first = clip.frames() - model.history();
  CHECK(bone_error(a.clip, seed_first) < bone_error(p.clip, seed_first));
  // As documented: they are what a forward pass over the last 3 T_h frames, seeded by its first T_h
  // (filled), makes of them.
  const int h = model.history(), span = 3 * h, begin = clip.frames() - span;
  std::vector<flow::MarkerMask> piece_missing(missing.end() - span, missing.end());
  std::fill(piece_missing.begin(), piece_missing.begin() + h, flow::MarkerMask{});
  flow::ReconstructOptions forward;
  forward.mode = flow::FillMode::Forward;
  const flow::Reconstruction piece =
      flow::reconstruct(model, flow::clip_span(a.clip, begin, clip.frames()), piece_missing, forward);
  CHECK((a.clip.markers.rightCols(h) - piece.clip.markers.rightCols(h)).cwiseAbs().maxCoeff() < 1e-5f);
  CHECK((a.clip.markers.rightCols(h) - p.clip.markers.rightCols(h)).cwiseAbs().maxCoeff() > 1e-4f);
}
