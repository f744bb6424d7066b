// make_seeds.cpp — writes the fuzzers' seed corpus with flowstep's own writers, so the seeds always
// match the formats: small valid clips (flowstep and Edinburgh NPZ, a bare .npy), a safetensors file
// of every dtype, tiny random models of each variant, and the CSV `flowstep export` writes, with and
// without a gap. BVH seeds are tests/fixtures/*.bvh. Beside them, the budgets' own cases (issue 40):
// an archive whose small members add up to a bomb, one of too many members, a model header claiming a
// large model without its tensors, CSVs too slow for the frame-rate limit and late in a long take.
//   make_seeds OUT_DIR     (creates OUT_DIR/npz, OUT_DIR/safetensors and OUT_DIR/csv)
#include "flow/exchange/clip_export.h"
#include "flow/exchange/clip_io.h"
#include "flow/io/atomic_write.h"
#include "flow/io/limits.h"
#include "flow/io/npz.h"
#include "flow/io/safetensors.h"
#include "flow/model/model_file.h"

#include <zip.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <vector>

namespace {

// Members deflated by libzip (write_npz stores them), so that a bomb seed stays a few kilobytes.
void write_deflated_zip(const std::string& path,
                        const std::vector<std::pair<std::string, std::vector<uint8_t>>>& members) {
  int code = 0;
  zip_t* zip = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &code);
  if (!zip) return;
  for (const auto& [name, bytes] : members) {
    zip_source_t* source = zip_source_buffer(zip, bytes.data(), bytes.size(), 0);
    const zip_int64_t index = zip_file_add(zip, name.c_str(), source, 0);
    if (index >= 0) zip_set_file_compression(zip, zip_uint64_t(index), ZIP_CM_DEFLATE, 9);
  }
  zip_close(zip);
}

void write_text(const std::string& path, const std::string& text) {
  flow::write_file_atomically(path, [&](std::ostream& o) { o << text; });
}

// The CSV header of the 21 markers and a time column, and one row of zeros at time `t`.
std::string csv_header() {
  std::string text = "time";
  for (int m = 0; m < flow::kMarkers; ++m)
    for (const char* axis : {"_x", "_y", "_z"}) text += "," + std::string(flow::kMarkerNames[m]) + axis;
  return text + "\n";
}
std::string csv_row(const std::string& t) {
  std::string row = t;
  for (int k = 0; k < flow::kPoseDim; ++k) row += ",0";
  return row + "\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds OUT_DIR\n");
    return 2;
  }
  const std::string out = argv[1];
  std::filesystem::create_directories(out + "/npz");
  std::filesystem::create_directories(out + "/safetensors");
  std::filesystem::create_directories(out + "/csv");

  flow::Clip clip;
  clip.fps = 30;
  clip.markers = Eigen::MatrixXf::Random(flow::kPoseDim, 3);
  flow::save_clip_npz(out + "/npz/clip.npz", clip);
  flow::write_clip_csv(out + "/csv/clip.csv", clip);
  flow::Clip take = clip;  // a mocap take whose marker 3 was not seen on frame 1: empty cells
  take.unseen.assign(size_t(take.frames()), {});
  take.unseen[1][3] = true;
  flow::write_clip_csv(out + "/csv/gap.csv", take);
  std::vector<float> clips(2 * 66);
  for (size_t k = 0; k < clips.size(); ++k) clips[k] = 0.01f * float(k);
  flow::write_npz(out + "/npz/edinburgh.npz", {{"clips", flow::npy_from_floats({1, 2, 66}, clips.data())}});
  const std::vector<uint8_t> npy = flow::serialize_npy(flow::npy_from_floats({2, 3}, clips.data()));
  flow::write_file_atomically(out + "/npz/controls.npy",
                              [&](std::ostream& o) { o.write(reinterpret_cast<const char*>(npy.data()), npy.size()); });

  flow::SafeTensors file;
  file.metadata["note"] = "seed";
  const float values[4] = {1, -2, 5, 3};  // integers, so that I8 holds them too
  for (const flow::DType dtype :
       {flow::DType::F32, flow::DType::F16, flow::DType::BF16, flow::DType::F64, flow::DType::I8})
    file.tensors[flow::dtype_name(dtype)] = flow::tensor_from_floats({2, 2}, values, dtype);
  flow::write_safetensors(out + "/safetensors/dtypes.safetensors", file);

  flow::Hyperparameters tiny;
  tiny.flow_steps = 2;
  tiny.hidden = 4;
  tiny.history = 2;
  tiny.sgcn_layers = 1;
  tiny.sgcn_channels = 2;
  tiny.stgcn_layers = 1;
  tiny.stgcn_channels = 2;
  for (const flow::Variant variant : {flow::Variant::MG, flow::Variant::SMG, flow::Variant::STMG})
    flow::save_model(out + "/safetensors/" + flow::variant_name(variant) + ".safetensors",
                     flow::make_random_model(variant, tiny, 1));

  // Archive totals: three members of 6 MiB of zeros, each under the per-member ratio check.
  const std::vector<float> zeros(size_t(3) << 19, 0.0f);
  const std::vector<uint8_t> pad = flow::serialize_npy(flow::npy_from_floats({int64_t(zeros.size())}, zeros.data()));
  write_deflated_zip(out + "/npz/small_members_bomb.npz", {{"a.npy", pad}, {"b.npy", pad}, {"c.npy", pad}});
  flow::NpzArchive many;
  for (int k = 0; k <= flow::limits::kMaxArchiveMembers; ++k)
    many["m" + std::to_string(k)] = flow::npy_from_floats({1}, values);
  flow::write_npz(out + "/npz/many_members.npz", many);

  // A model header that claims hidden = 4096 and holds no tensors.
  flow::SafeTensors header_only = flow::model_to_safetensors(flow::make_random_model(flow::Variant::MG, tiny, 1));
  nlohmann::json hyper = nlohmann::json::parse(header_only.metadata["hyperparameters"]);
  hyper["hidden"] = 4096;
  header_only.metadata["hyperparameters"] = hyper.dump();
  header_only.tensors.clear();
  flow::write_safetensors(out + "/safetensors/header_only.safetensors", header_only);

  // CSV rates: rows 500 s apart (0.002 fps), and a 240 fps take five and a half hours in.
  write_text(out + "/csv/slow.csv", csv_header() + csv_row("0") + csv_row("500") + csv_row("1000"));
  write_text(out + "/csv/late.csv",
             csv_header() + csv_row("20000.000000") + csv_row("20000.004167") + csv_row("20000.008333"));
  return 0;
}
