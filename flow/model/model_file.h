// model_file.h — a FlowModel to and from its safetensors file (docs/model.md, "File").
//
// Loading checks everything: the format and version, the variant and hyperparameters, every tensor
// the variant needs (name, shape, a floating dtype, finite values) and no tensor it does not, the
// normalization, skeleton and seed; any problem is a flow::Error naming the file and the tensor.
// F16 / BF16 / F64 tensors are widened to float32. A layer whose weight matrices are all F16 stays a
// float16 layer (set_weight_format, flow_model.h), and is saved so; an LSTM whose matrices are all I8
// is an int8 layer, each matrix with its float32 row scales as '<name>.scale' [rows] (value = q * scale
// of the row). Every other tensor is saved as F32.
#pragma once
#include "flow/io/safetensors.h"
#include "flow/model/flow_model.h"

#include <cstdint>
#include <string>

namespace flow {

FlowModel load_model(const std::string& path);
void save_model(const std::string& path, const FlowModel& model);  // atomic

// The same, without the file system; `where` names the source in errors.
FlowModel model_from_safetensors(const SafeTensors& file, const std::string& where);
SafeTensors model_to_safetensors(const FlowModel& model);

// A valid model with random but well-conditioned, non-trivial weights (random permutations and LU
// factors, non-zero output layers, perturbed edge importance), random normalization and seed.
// Deterministic for a seed. For tests and benchmarks until trained models exist.
FlowModel make_random_model(Variant variant, const Hyperparameters& hyper, uint64_t seed);

}  // namespace flow
