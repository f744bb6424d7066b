// export.h — a checkpoint to the engine's model file (docs/model.md, "File"): every parameter and
// fixed buffer under its own name, the normalization and seed tensors, and the metadata.
#pragma once
#include "flow/safetensors.h"
#include "flow/train/checkpoint.h"

#include <string>

namespace flow::train {

// The model file's tensors and metadata for `model` with the checkpoint's records.
SafeTensors model_file(FlowNetImpl& model, const Checkpoint& checkpoint, const std::string& export_command = "");

// Reads CHECKPOINT, writes MODEL.safetensors atomically. With half_weights the LSTM and output
// matrices are stored as float16 (flow::set_half_weights): half the file, and half the bytes the
// engine reads per generated frame. Throws flow::Error naming the file.
void export_model(const std::string& checkpoint_path, const std::string& output_path, bool half_weights,
                  const std::string& export_command = "");

}  // namespace flow::train
