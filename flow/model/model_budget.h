// model_budget.h — what a model file's hyperparameters may ask for before a buffer is made.
//
// The hyperparameters are a few numbers in the header; the buffers they imply can be gigabytes
// (hidden = 4096 at K = 8 is half a billion LSTM weights). A file that states them must also hold
// them: the parameter count is counted from the contract alone, without allocating, and compared with
// the elements the file's tensors actually have (their shapes are checked already, flow/io): the
// header alone may size no more than the refusal budget beyond them, and never past
// limits::kMaxModelParameters. A header-only file claiming the maxima is refused at once.
#pragma once
#include "flow/io/safetensors.h"
#include "flow/model/contract.h"

#include <string>

namespace flow {

// The weights and graph importances a model of these hyperparameters has (biases and the per-step
// actnorm and the convolution's log-scales left out, so never more than the model's parameter_count).
double parameter_floor(Variant variant, const Hyperparameters& hyper);

// Throws file_error(where, ...) when the floor is over limits::kMaxModelParameters, or more than the
// elements the tensors of `file` hold by what limits::kRefusalMemoryBytes would allocate.
void check_model_budget(const SafeTensors& file, const std::string& where, Variant variant,
                        const Hyperparameters& hyper);

}  // namespace flow
