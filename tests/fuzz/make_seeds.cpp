// make_seeds.cpp — writes the fuzzers' seed corpus with flowstep's own writers, so the seeds always
// match the formats: small valid clips (flowstep and Edinburgh NPZ, a bare .npy), a safetensors file
// of every dtype, tiny random models of each variant, and the CSV `flowstep export` writes, with and
// without a gap. BVH seeds are tests/fixtures/*.bvh.
//   make_seeds OUT_DIR     (creates OUT_DIR/npz, OUT_DIR/safetensors and OUT_DIR/csv)
#include "flow/exchange/clip_export.h"
#include "flow/exchange/clip_io.h"
#include "flow/io/atomic_write.h"
#include "flow/io/npz.h"
#include "flow/io/safetensors.h"
#include "flow/model/model_file.h"

#include <cstdio>
#include <filesystem>
#include <vector>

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
  tiny.steps = 2;
  tiny.hidden = 4;
  tiny.history = 2;
  tiny.sgcn_layers = 1;
  tiny.sgcn_channels = 2;
  tiny.stgcn_layers = 1;
  tiny.stgcn_channels = 2;
  for (const flow::Variant variant : {flow::Variant::MG, flow::Variant::SMG, flow::Variant::STMG})
    flow::save_model(out + "/safetensors/" + flow::variant_name(variant) + ".safetensors",
                     flow::make_random_model(variant, tiny, 1));
  return 0;
}
