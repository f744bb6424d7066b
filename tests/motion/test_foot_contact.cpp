// test_foot_contact.cpp — foot contacts and skating on synthetic walks with known stances and slides,
// and on a recorded walk.
#include "flow/motion/foot_contact.h"

#include "flow/core/error.h"
#include "flow/exchange/clip_io.h"
#include "flow/motion/synthetic_walk.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>

using namespace flow;

namespace {

// Frames where the detector and the truth agree, of all frames.
double agreement(const FootContacts& foot, const std::vector<bool>& truth) {
  int same = 0;
  for (size_t t = 0; t < truth.size(); ++t) same += (foot.in_contact[t] != 0) == truth[t];
  return same / double(truth.size());
}

}  // namespace

TEST_CASE("planted heels of a synthetic walk read zero skating, their stances found", "[foot_contact]") {
  flow::WalkOptions o;
  o.seconds = 8;
  const flow::Walk walk = flow::synthetic_walk(o);
  const FootSkating s = foot_skating(walk.clip);
  for (int side = 0; side < 2; ++side) {
    const FootContacts& heel = s.feet[side];
    CHECK(heel.marker == (side == 0 ? LHeel : RHeel));
    // Every stance is one contact (the first or last may be cut by the clip's ends).
    CHECK(std::abs(int(heel.contacts.size()) - flow::count_stances(walk.contact[side], 2)) <= 1);
    CHECK(agreement(heel, walk.contact[side]) > 0.9);
    CHECK(s.per_foot[side].median_mps < 0.01);
    CHECK(s.per_foot[side].slide_cm < 1.0);
    // The planted position is the footprint itself.
    for (const FootContact& c : heel.contacts) {
      const Eigen::Vector3f at = marker_at(walk.clip.markers, (c.begin + c.end) / 2, heel.marker);
      CHECK((c.planted - at).norm() < 0.02f);
    }
  }
  CHECK(s.heels.contacts == s.per_foot[0].contacts + s.per_foot[1].contacts);
  CHECK(s.heels.median_mps < 0.01);
  CHECK(s.toes.median_mps < 0.01);
}

TEST_CASE("a heel sliding at a third of walking speed reads that speed and its sliding distance", "[foot_contact]") {
  flow::WalkOptions o;
  o.seconds = 8;
  o.slide_mps = o.speed / 3;
  const flow::Walk walk = flow::synthetic_walk(o);
  const FootSkating s = foot_skating(walk.clip);
  const double stance_s = 0.6 * o.cycle_s;
  for (int side = 0; side < 2; ++side) {
    CHECK(agreement(s.feet[side], walk.contact[side]) > 0.85);
    CHECK(s.per_foot[side].median_mps == Approx(o.slide_mps).epsilon(0.1));
    CHECK(s.per_foot[side].slide_cm == Approx(100 * o.slide_mps * stance_s).epsilon(0.25));
  }
  // Ten times the planted walk's reading at least: the two are told apart.
  CHECK(s.heels.median_mps > 0.35);
  CHECK(s.heels.mean_mps > 0.35);
}

TEST_CASE("contacts need the foot low: a raised foot has none, a floating clip its own ground", "[foot_contact]") {
  flow::WalkOptions o;
  flow::Walk walk = flow::synthetic_walk(o);
  SECTION("the whole clip raised") {
    for (int t = 0; t < walk.clip.frames(); ++t)
      for (int m = 0; m < kMarkers; ++m) walk.clip.markers(3 * m + 1, t) += 0.5f;
    const FootSkating s = foot_skating(walk.clip);
    CHECK(s.feet[0].ground_y == Approx(0.58).margin(0.01));
    CHECK(agreement(s.feet[0], walk.contact[0]) > 0.9);
  }
  SECTION("one leg held up, still and slow: its heel never touches") {
    for (int t = 0; t < walk.clip.frames(); ++t)
      for (const int m : {LKnee, LHeel, LToe}) walk.clip.markers(3 * m + 1, t) += 0.3f;
    const FootSkating s = foot_skating(walk.clip);
    CHECK(s.feet[0].contacts.empty());
    CHECK_FALSE(s.per_foot[0].valid());
    CHECK(agreement(s.feet[1], walk.contact[1]) > 0.9);
  }
}

TEST_CASE("a foot gliding on the ground is in contact and skating", "[foot_contact]") {
  // Speed alone would call it swinging; on the ground and under the swing speed, it is a skate.
  flow::WalkOptions o;
  flow::Walk walk = flow::synthetic_walk(o);
  const float fps = walk.clip.fps;
  for (int t = 0; t < walk.clip.frames(); ++t) {
    walk.clip.markers(3 * RHeel, t) = 0.8f * t / fps;
    walk.clip.markers(3 * RHeel + 1, t) = 0.08f;
    walk.clip.markers(3 * RHeel + 2, t) = 0.0f;
  }
  const FootContacts heel = foot_contacts(walk.clip, RHeel);
  REQUIRE(heel.contacts.size() == 1);
  CHECK(heel.contacts[0].frames() == walk.clip.frames());
  CHECK(skate_stats(heel).median_mps == Approx(0.8).epsilon(0.01));
  CHECK(heel.contacts[0].slide_m == Approx(0.8 * walk.clip.frames() / fps).epsilon(0.01));
}

TEST_CASE("foot contacts: short, empty and bad input", "[foot_contact]") {
  Clip clip;
  clip.markers = Eigen::MatrixXf::Zero(kPoseDim, 1);
  const FootSkating one = foot_skating(clip);  // a single frame: too short for a contact, no crash
  CHECK_FALSE(one.heels.valid());
  CHECK(one.heels.median_mps == 0);

  clip.markers = Eigen::MatrixXf::Zero(kPoseDim, 0);
  CHECK_FALSE(foot_skating(clip).heels.valid());

  clip.markers = Eigen::MatrixXf::Zero(kPoseDim, 10);
  clip.markers(3 * LHeel + 1, 4) = NAN;
  CHECK_THROWS_AS(foot_skating(clip), Error);
  clip.markers = Eigen::MatrixXf::Zero(20, 10);
  CHECK_THROWS_AS(foot_skating(clip), Error);
  clip.markers = Eigen::MatrixXf::Zero(kPoseDim, 10);
  FootContactOptions bad;
  bad.height_m = 0;
  CHECK_THROWS_AS(foot_skating(clip, bad), Error);
}

TEST_CASE("skating pools: medians over all contact frames, slides per contact", "[foot_contact]") {
  FootContacts a, b;
  a.speed = {0.1f, 0.2f, 0.3f, 5.0f};
  a.in_contact = {1, 1, 1, 0};
  a.contacts = {{0, 3, {0, 0, 0}, 0.02f}};
  b.speed = {0.4f, 0.5f};
  b.in_contact = {1, 1};
  b.contacts = {{0, 2, {0, 0, 0}, 0.04f}};
  SkatePool pool;
  add(pool, a);
  add(pool, b);
  const SkateStats s = finish(pool);
  CHECK(s.contact_frames == 5);
  CHECK(s.contacts == 2);
  CHECK(s.median_mps == Approx(0.3));
  CHECK(s.mean_mps == Approx(0.3));
  CHECK(s.slide_cm == Approx(3.0));
}

TEST_CASE("recorded walks: planted heels move a few cm/s, contacts match the steps", "[foot_contact]") {
  REQUIRE_SHARED_DATA();
  // Training-split walks (the test split is held out).
  for (const char* name : {"dataset-2_walk_normal_001", "dataset-2_walk_masculine_005"}) {
    const Clip clip = load_clip(testdata::bandai_clip(name));
    const FootSkating s = foot_skating(clip);
    INFO(name);
    CHECK(s.heels.median_mps < 0.06);
    CHECK(s.heels.slide_cm < 10.0);
    // About one heel contact per step: walks step ~1.9 times per second.
    const double per_second = s.heels.contacts / (clip.frames() / clip.fps);
    CHECK(per_second > 1.4);
    CHECK(per_second < 2.4);
  }
}

TEST_CASE("the live skate window reads what the batch form reads, without allocating", "[foot_contact]") {
  for (const float slide : {0.0f, 0.45f}) {
    flow::WalkOptions o;
    o.seconds = 8;
    o.slide_mps = slide;
    const flow::Walk walk = flow::synthetic_walk(o);
    SkateWindow window = make_skate_window(4.0f, walk.clip.fps);
    const float* before = window.scratch.data();
    for (int t = 0; t < walk.clip.frames(); ++t) {
      push_pose(window, walk.clip.markers.col(t).data());
      analyze(window);
    }
    CHECK(window.scratch.data() == before);  // reserved once, never grown
    REQUIRE(window.stats.valid());
    // The last 4 s, cut from the clip and read in batch.
    Clip last;
    last.fps = walk.clip.fps;
    last.markers = walk.clip.markers.rightCols(window.capacity + 1);
    const FootSkating batch = foot_skating(last);
    CHECK(window.stats.median_mps == Approx(batch.heels.median_mps).margin(0.03));
    if (slide > 0)
      CHECK(window.stats.median_mps > 0.35);
    else
      CHECK(window.stats.median_mps < 0.02);
  }
  CHECK_THROWS_AS(make_skate_window(0.0f, 20.0f), Error);
}
