// test_dataset.cpp — the dataset cache: split handling, augmentations, validation slice, statistics,
// save/load, and the CLI. Built from 22 short Bandai clips; the full 716-clip build is "[.slow]".
#include "flow/core/error.h"
#include "flow/exchange/dataset.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace {

std::string take(int k) {
  char name[64];
  std::snprintf(name, sizeof name, "dataset-2_run_active_%03d.bvh", k);
  return name;
}

// A data folder of symlinks to Bandai run clips 1..count (except `skip`), with a split file.
struct TempData {
  std::string dir, split;
};

TempData make_data(const std::string& tag, int count, const std::vector<int>& test, const std::vector<int>& skip = {}) {
  TempData d;
  d.dir = testdata::temp_dir() + "/" + tag;
  fs::remove_all(d.dir);
  fs::create_directories(d.dir + "/data");
  for (int k = 1; k <= count; ++k)
    if (std::find(skip.begin(), skip.end(), k) == skip.end())
      fs::create_symlink(testdata::bandai_dir() + "/data/" + take(k), d.dir + "/data/" + take(k));
  d.split = d.dir + "/split.txt";
  std::ofstream out(d.split);
  out << "# held-out clips\n\n";
  for (int k : test) out << "data/" << take(k) << "  # test\n";
  return d;
}

flow::DatasetOptions options_for(const TempData& d) {
  flow::DatasetOptions o;
  o.data_dir = d.dir;
  o.split_file = d.split;
  o.threads = 2;
  return o;
}

}  // namespace

TEST_CASE("dataset: splits, augmentations, validation slice and statistics", "[dataset][data]") {
  REQUIRE_SHARED_DATA();
  const TempData d = make_data("small", 22, {3, 10});
  const flow::DatasetCache cache = flow::build_dataset(options_for(d));

  REQUIRE(cache.train.names.size() == 20);
  REQUIRE(cache.test.names == std::vector<std::string>{take(3), take(10)});
  CHECK(std::is_sorted(cache.train.names.begin(), cache.train.names.end()));
  CHECK(std::find(cache.train.names.begin(), cache.train.names.end(), take(3)) == cache.train.names.end());
  CHECK(cache.meta["names"]["test"][1] == take(10));
  CHECK_THAT(cache.meta["license"].get<std::string>(), Catch::Contains("CC BY-NC 4.0"));

  // Four versions of every training clip, in Augment order; the 20th source clip is validation.
  REQUIRE(cache.train.clips.size() == 80);
  int64_t rows = 0;
  for (size_t k = 0; k < cache.train.clips.size(); ++k) {
    const flow::ClipSpan& c = cache.train.clips[k];
    CHECK(c.start == rows);
    CHECK(c.augment == static_cast<int>(k % 4));
    CHECK(c.source == static_cast<int>(k / 4));
    CHECK(c.is_val == (c.source == 19));
    CHECK(c.frames == cache.train.clips[k - k % 4].frames);
    rows += c.frames;
  }
  CHECK(rows == cache.train.poses.cols());
  CHECK(cache.train.controls.cols() == rows);
  // Time reversal plays the poses backwards.
  const flow::ClipSpan& original = cache.train.clips[0];
  const flow::ClipSpan& reversed = cache.train.clips[2];
  CHECK(cache.train.poses.col(reversed.start).isApprox(cache.train.poses.col(original.start + original.frames - 1)));
  // Mirroring negates the lateral coordinate of the centre markers (the Head).
  const flow::ClipSpan& mirrored = cache.train.clips[1];
  CHECK(cache.train.poses(3 * flow::Head, mirrored.start) ==
        Approx(-cache.train.poses(3 * flow::Head, original.start)));

  // validation_clips() names the same clip without building: the one model selection may use.
  CHECK(flow::validation_clips(options_for(d)) == std::vector<std::string>{"data/" + cache.train.names[19]});

  REQUIRE(cache.test.clips.size() == 2);
  for (const flow::ClipSpan& c : cache.test.clips) CHECK(c.augment == flow::kOriginal);
  CHECK(cache.test.poses.cols() == cache.test.clips[0].frames + cache.test.clips[1].frames);

  // The statistics are those of the non-validation training rows.
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(flow::kPoseDim), sq = sum;
  int64_t n = 0;
  for (const flow::ClipSpan& c : cache.train.clips) {
    if (c.is_val) continue;
    for (int64_t t = c.start; t < c.start + c.frames; ++t) {
      const Eigen::VectorXd p = cache.train.poses.col(t).cast<double>();
      sum += p;
      sq += p.cwiseProduct(p);
    }
    n += c.frames;
  }
  const Eigen::VectorXd mean = sum / n;
  const Eigen::VectorXd std = (sq / n - mean.cwiseProduct(mean)).cwiseSqrt().cwiseMax(1e-3);
  CHECK(cache.pose_mean.cast<double>().isApprox(mean, 1e-5));
  CHECK(cache.pose_std.cast<double>().isApprox(std, 1e-4));
  CHECK(cache.pose_std.minCoeff() >= 1e-3f);
  CHECK(cache.control_std.minCoeff() >= 1e-4f);
  CHECK(std::abs(cache.control_mean[2]) < 1e-4f);  // mirroring makes turning symmetric
  CHECK(cache.bone_lengths[flow::LKnee - 1] == Approx(cache.bone_lengths[flow::RKnee - 1]).epsilon(0.02));
  CHECK(cache.bone_lengths.minCoeff() > 0.04f);
  CHECK(cache.bone_lengths.maxCoeff() < 0.6f);

  SECTION("test clips contribute to no statistic") {
    const TempData without = make_data("without-test", 22, {}, {3, 10});
    const flow::DatasetCache other = flow::build_dataset(options_for(without));
    CHECK(other.train.names == cache.train.names);
    CHECK(other.pose_mean == cache.pose_mean);
    CHECK(other.pose_std == cache.pose_std);
    CHECK(other.control_mean == cache.control_mean);
    CHECK(other.bone_lengths == cache.bone_lengths);
    CHECK(other.train.poses == cache.train.poses);
  }
  SECTION("save and load round-trip") {
    const std::string path = d.dir + "/cache.npz";
    flow::save_dataset_cache(path, cache);
    const flow::DatasetCache back = flow::load_dataset_cache(path);
    CHECK(back.train.poses == cache.train.poses);
    CHECK(back.test.controls == cache.test.controls);
    CHECK(back.pose_std == cache.pose_std);
    CHECK(back.bone_lengths == cache.bone_lengths);
    CHECK(back.train.names == cache.train.names);
    CHECK(back.test.names == cache.test.names);
    CHECK(back.fps == 20.0f);
    REQUIRE(back.train.clips.size() == cache.train.clips.size());
    for (size_t k = 0; k < back.train.clips.size(); ++k) {
      CHECK(back.train.clips[k].start == cache.train.clips[k].start);
      CHECK(back.train.clips[k].is_val == cache.train.clips[k].is_val);
      CHECK(back.train.clips[k].augment == cache.train.clips[k].augment);
    }
  }
}

TEST_CASE("dataset: bad split files and folders are errors", "[dataset][data]") {
  REQUIRE_SHARED_DATA();
  TempData d = make_data("bad", 2, {});
  std::ofstream(d.split) << "# comment\ndata/" << take(1) << "\ndata/missing.bvh\n";
  CHECK_THROWS_WITH(flow::build_dataset(options_for(d)),
                    Catch::Contains("split.txt:3: listed clip 'data/missing.bvh' does not exist"));
  std::ofstream(d.split) << "data/" << take(1) << "\ndata/" << take(2) << "\n";
  CHECK_THROWS_WITH(flow::build_dataset(options_for(d)), Catch::Contains("nothing to train on"));
  flow::DatasetOptions nowhere = options_for(d);
  nowhere.data_dir = d.dir + "/nowhere";
  CHECK_THROWS_WITH(flow::build_dataset(nowhere), Catch::Contains("nowhere: not a folder"));
  std::ofstream(d.dir + "/data/broken.bvh") << "HIERARCHY\n";
  std::ofstream(d.split) << "\n";
  CHECK_THROWS_WITH(flow::build_dataset(options_for(d)), Catch::Contains("broken.bvh:"));
  CHECK_THROWS_WITH(flow::load_dataset_cache(d.split), Catch::Contains("split.txt: not a readable npz archive"));
}

TEST_CASE("dataset: flowstep dataset build", "[dataset][cli][data]") {
  REQUIRE_SHARED_DATA();
  const TempData d = make_data("cli", 3, {2});
  const std::string out = d.dir + "/cache.npz";
  const std::string exe = FLOWSTEP_EXE;
  CHECK(std::system((exe + " dataset build --help > /dev/null").c_str()) == 0);
  REQUIRE(std::system((exe + " dataset build --data " + d.dir + " --split " + d.split + " -o " + out +
                       " --threads 1 2> /dev/null")
                          .c_str()) == 0);
  const flow::DatasetCache cache = flow::load_dataset_cache(out);
  CHECK(cache.train.names.size() == 2);
  CHECK(cache.test.names == std::vector<std::string>{take(2)});
  CHECK(std::system(
            (exe + " dataset build --data " + d.dir + " --split /nonexistent -o " + out + " 2> /dev/null").c_str()) !=
        0);
  CHECK(flow::load_dataset_cache(out).train.names.size() == 2);  // the failed run left the cache alone

  // The validation clips as a split file that flowstep eval reads (2 training clips: none is validation
  // at one in 20, so a folder of 22 is used).
  const TempData big = make_data("cli-validation", 22, {3, 10});
  const std::string list = big.dir + "/validation.txt";
  REQUIRE(std::system((exe + " dataset validation --data " + big.dir + " --split " + big.split + " -o " + list +
                       " 2> /dev/null")
                          .c_str()) == 0);
  CHECK(flow::read_split_file(list, big.dir) == std::vector<std::string>{"data/" + take(22)});
  CHECK(
      std::system((exe + " dataset validation --data " + big.dir + " --split /nonexistent -o " + list + " 2> /dev/null")
                      .c_str()) != 0);
  CHECK(flow::read_split_file(list, big.dir).size() == 1);  // the failed run left the list alone
}

TEST_CASE("dataset: the full Bandai build (716 clips)", "[dataset][data][.slow]") {
  REQUIRE_SHARED_DATA();
  flow::DatasetOptions o;
  o.data_dir = testdata::bandai_dir();
  o.split_file = testdata::bandai_dir() + "/TEST_SPLIT_proposed.txt";
  const auto start = std::chrono::steady_clock::now();
  const flow::DatasetCache cache = flow::build_dataset(o);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  WARN("full Bandai dataset build: " << seconds << " s");
  CHECK(cache.train.names.size() + cache.test.names.size() == 716);
  CHECK(cache.test.names.size() == 70);
  CHECK(cache.train.clips.size() == 4 * cache.train.names.size());
  CHECK(seconds < 120);
}
