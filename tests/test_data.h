// test_data.h — where tests find the shared motion data (../shared/data beside the repository, or
// $FLOWSTEP_DATA). Tests that need it call require_shared_data() and are skipped with a visible
// warning when it is absent, so the suite still runs on machines without the data.
#pragma once
#include <unistd.h>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace testdata {

inline std::string shared_data_dir() {
  if (const char* env = std::getenv("FLOWSTEP_DATA")) return env;
  return std::string(FLOWSTEP_SOURCE_DIR) + "/../shared/data";
}

inline std::string bandai_dir() { return shared_data_dir() + "/bandai_namco_motiondataset_2"; }
inline std::string bandai_clip(const std::string& name) { return bandai_dir() + "/data/" + name + ".bvh"; }
inline std::string cmu_clip(const std::string& name) { return shared_data_dir() + "/cmu_bvh/" + name + ".bvh"; }
inline bool have_shared_data() { return std::filesystem::exists(bandai_dir() + "/MANIFEST.tsv"); }

inline std::string temp_dir() {
  auto dir = std::filesystem::temp_directory_path() / ("flowstep-tests-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir.string();
}

}  // namespace testdata

// Skips the rest of a test case when the shared data is missing (says so in the output).
#define REQUIRE_SHARED_DATA()                                                           \
  do {                                                                                  \
    if (!testdata::have_shared_data()) {                                                \
      WARN("skipped: shared motion data not found at " << testdata::shared_data_dir()); \
      return;                                                                           \
    }                                                                                   \
  } while (0)
