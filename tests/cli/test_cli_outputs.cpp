// test_cli_outputs.cpp — every command checks its output before the work: the input itself, a wrong
// extension, a read-only file, a folder, a missing or unwritable folder are refused with one line
// naming the file, exit 1, and the files already there left as they were.
#include "flow/exchange/clip_io.h"
#include "flow/io/output_path.h"
#include "flow/model/development_model.h"
#include "flow/model/model_file.h"
#include "flow/motion/synthetic_walk.h"
#include "tests/cli_run.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

namespace {

namespace fs = std::filesystem;
using testcli::flowstep;
using testcli::one_line_error;
using testcli::slurp;

struct Files {
  std::string dir, model, walk;
};

const Files& files() {
  static const Files f = [] {
    Files out;
    out.dir = testdata::temp_dir() + "/cli_outputs";
    fs::create_directories(out.dir);
    out.model = out.dir + "/mg.safetensors";
    flow::save_model(out.model, flow::make_development_model(flow::Variant::MG, 5, flow::small_hyperparameters()));
    flow::WalkOptions o;
    o.seconds = 2.0f;
    out.walk = out.dir + "/walk.npz";
    flow::save_clip_npz(out.walk, flow::synthetic_walk(o).clip);
    return out;
  }();
  return f;
}

// The run failed on one line that names `path` and says `why`, and `path`'s bytes are as before.
void refused(const std::string& args, const std::string& path, const std::string& why) {
  const bool existed = fs::exists(path) && fs::is_regular_file(path), folder = fs::is_directory(path);
  const std::string before = existed ? slurp(path) : "";
  const testcli::Run r = flowstep(args);
  INFO(args << "\n" << r.err);
  CHECK(r.status == 1);
  CHECK(one_line_error(r));
  CHECK(r.err.find(path) != std::string::npos);
  CHECK(r.err.find(why) != std::string::npos);
  if (existed) CHECK(slurp(path) == before);
  if (folder) CHECK(fs::is_directory(path));
  if (!existed && !folder) CHECK(!fs::exists(path));
}

}  // namespace

TEST_CASE("an output that is the input is refused and the input kept", "[cli][outputs]") {
  const Files& f = files();
  refused("import " + f.walk + " -o " + f.walk, f.walk, "is the input");
  refused("export " + f.walk + " -o " + f.walk, f.walk, "is the input");
  refused("reconstruct --model " + f.model + " --clip " + f.walk + " --missing LElbow -o " + f.walk, f.walk,
          "is the input");
  refused("generate --model " + f.model + " --seed-clip " + f.walk + " --frames 5 -o " + f.walk, f.walk,
          "is the input");
  // The same file by another name.
  const std::string dotted = fs::path(f.walk).parent_path().string() + "/./" + fs::path(f.walk).filename().string();
  refused("export " + f.walk + " -o " + dotted, dotted, "is the input");
  const std::string link = f.dir + "/link.npz";
  fs::remove(link);
  fs::create_symlink(f.walk, link);
  refused("reconstruct --model " + f.model + " --clip " + f.walk + " --missing LElbow -o " + link, link,
          "is the input");
}

TEST_CASE("outputs of the wrong type, read-only, folders and missing folders are refused first", "[cli][outputs]") {
  const Files& f = files();
  refused("export " + f.walk + " -o " + f.dir + "/walk.json", f.dir + "/walk.json", "unsupported output type '.json'");
  refused("import " + f.walk + " -o " + f.dir + "/walk.csv", f.dir + "/walk.csv", "expected .npz");
  refused("generate --model " + f.model + " --frames 5 -o " + f.dir + "/nodir/out.npz", f.dir + "/nodir/out.npz",
          "does not exist");

  const std::string locked = f.dir + "/locked.npz";
  fs::copy_file(f.walk, locked, fs::copy_options::overwrite_existing);
  fs::permissions(locked, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);  // 0444
  refused("export " + f.walk + " -o " + locked, locked, "is read-only");
  fs::permissions(locked, fs::perms::owner_all);

  const std::string folder = f.dir + "/folder.npz";
  fs::create_directories(folder);
  refused("import " + f.walk + " -o " + folder, folder, "is a folder");

  // eval's report folder over an existing file: refused before any model or clip is read (the data
  // folder does not even exist).
  const std::string report = f.dir + "/report_file";
  { std::ofstream(report) << "keep me\n"; }
  refused("eval --models " + f.dir + " --data " + f.dir + "/no_data --split " + f.dir + "/no_split -o " + report,
          report, "is not a folder");
  refused("convert " + f.model + " -o " + f.model, f.model, "is the input");
}

TEST_CASE("check_output accepts what it should", "[outputs]") {
  const Files& f = files();
  CHECK_NOTHROW(flow::check_output(f.dir + "/new.npz", {{".npz"}, {f.walk}, false, "-o"}));
  CHECK_NOTHROW(flow::check_output(f.dir + "/NEW.NPZ", {{".npz"}, {f.walk}, false, "-o"}));
  CHECK_NOTHROW(flow::check_output(f.walk, {{".npz"}, {f.model}, false, "-o"}));  // overwriting another file
  CHECK_NOTHROW(flow::check_output(f.dir + "/a/b/c", {{}, {}, true, "-o"}));      // a folder made with parents
  CHECK_NOTHROW(flow::check_output(f.dir, {{}, {f.walk}, true, "-o"}));           // an existing folder
  CHECK_THROWS_WITH(flow::check_output(f.dir + "/x", {{".npz", ".csv", ".bvh"}, {}, false, "-o"}),
                    Catch::Contains("has no extension (expected .npz, .csv or .bvh)"));
  CHECK(flow::lower_extension("a/b.c/Take.BVH") == ".bvh");
  CHECK(flow::lower_extension("a/b.c/take") == "");
}
