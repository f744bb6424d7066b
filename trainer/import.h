// import.h — the engine's model file into the trainer, the reverse of export.h: a FlowNet with every
// parameter and fixed buffer copied by name, and a Checkpoint holding the file's normalization, seed,
// bone lengths and metadata. So a shipped model can be run in libtorch (parity, benchmarks), trained
// further, or exported again unchanged.
#pragma once
#include "flow/io/safetensors.h"
#include "trainer/checkpoint.h"

#include <string>

namespace flow::train {

struct ImportedModel {
  FlowNet net{nullptr};
  Checkpoint checkpoint;  // info: variant, hyperparameters, fps and the training record
};

// The file is first checked as the engine loads it (flow::model_from_safetensors), so anything it
// would reject is a flow::Error naming `where` (or the path) and the tensor. Float16 and int8
// matrices reach the net widened to the engine's float32 values (an int8 level times its row scale).
ImportedModel import_model(const SafeTensors& file, const std::string& where);
ImportedModel import_model(const std::string& path);

// The same net with a pose predictor of `width` added (predictor.h: the identity until trained), so a
// trained model can learn one from where it stands. `net` must not have one.
FlowNet add_predictor(const FlowNet& net, int width);

}  // namespace flow::train
