// export.h — a checkpoint to the engine's model file (docs/model.md, "File"): every parameter and
// fixed buffer under its own name, the normalization and seed tensors, and the metadata.
#pragma once
#include "flow/io/safetensors.h"
#include "flow/model/flow_model.h"
#include "trainer/checkpoint.h"

#include <string>

namespace flow::train {

// The model file's tensors and metadata for `model` with the checkpoint's records.
SafeTensors model_file(FlowNetImpl& model, const Checkpoint& checkpoint, const std::string& export_command = "");

// Reads CHECKPOINT, writes MODEL.safetensors atomically, with the LSTM and output matrices in
// `weights` (flow::set_weight_format: F16 halves the file and the bytes the engine reads per
// generated frame). Throws flow::Error naming the file.
void export_model(const std::string& checkpoint_path, const std::string& output_path, WeightFormat weights,
                  const std::string& export_command = "");

}  // namespace flow::train
