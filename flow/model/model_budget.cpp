#include "flow/model/model_budget.h"

#include "flow/core/error.h"
#include "flow/io/limits.h"
#include "flow/motion/graph.h"

namespace flow {
namespace {

// A loaded parameter's bytes: its float32 value and the packed copies prepare() makes of a weight
// matrix (float16 or int8 with its scales), with room to spare.
constexpr double kBytesPerParameter = 12;

// One graph convolution: a weight [parts, outputs, inputs] and an importance [parts, nodes, nodes].
double gconv(double inputs, double outputs, double parts) {
  return parts * outputs * inputs + parts * kMarkers * kMarkers;
}

// The history's graph network: its blocks' graph and temporal convolutions and the readout
// [channels, frames * channels] (the residual projection of the first block left out).
double history_network(const Hyperparameters& h, double parts, int kernel) {
  const double c = h.stgcn_channels;
  double n = gconv(3, c, parts) + double(h.stgcn_layers - 1) * gconv(c, c, parts);
  n += double(h.stgcn_layers) * kernel * c * c;
  return n + c * double(h.history) * c;
}

}  // namespace

double parameter_floor(Variant variant, const Hyperparameters& h) {
  const double parts = variant == Variant::MG ? 0 : double(spatial_partition().size());
  const int nodes = graph_nodes(variant), channels = node_channels(variant);
  const HistoryEncoder encoder = history_encoder(variant, h);
  double n = 0;
  if (encoder == HistoryEncoder::Shared) n += history_network(h, parts, temporal_kernel(variant));
  if (h.predictor > 0) {
    const double inputs = predictor_inputs(h.history);
    n += inputs * h.predictor + (h.predictor + inputs) * kPredictorOutputs;
  }
  const double hidden = h.hidden;
  for (int k = 0; k < h.flow_steps; ++k) {
    const int c1 = coupling_c1(channels, k), c2 = channels - c1;
    if (has_pose_sgcn(variant))
      n += gconv(c1, h.sgcn_channels, parts) +
           double(h.sgcn_layers - 1) * gconv(h.sgcn_channels, h.sgcn_channels, parts);
    if (encoder == HistoryEncoder::PerStep) n += history_network(h, parts, temporal_kernel(variant));
    n += 4 * hidden * (double(input_layout(variant, h, k).total()) + hidden);  // the LSTM's two matrices
    n += hidden * 2 * nodes * c2;                                              // its output layer
    n += 3.0 * channels * channels;  // the invertible convolution's L, U and P
  }
  return n;
}

void check_model_budget(const SafeTensors& file, const std::string& where, Variant variant,
                        const Hyperparameters& hyper) {
  const double needed = parameter_floor(variant, hyper);
  double held = 0;
  for (const auto& entry : file.tensors) held += double(entry.second.size());
  const auto count = [](double n) { return std::to_string(int64_t(n)); };
  if (needed > double(limits::kMaxModelParameters))
    throw file_error(where, 0,
                     "its hyperparameters need at least " + count(needed) + " parameters, over the limit of " +
                         count(double(limits::kMaxModelParameters)));
  // What the header alone may size beyond the tensors: the refusal budget, so that a file whose
  // hyperparameters are a little off still reaches the tensor checks and their precise messages.
  const double slack = double(limits::kRefusalMemoryBytes) / kBytesPerParameter;
  if (needed > held + slack)
    throw file_error(where, 0,
                     "its hyperparameters need at least " + count(needed) + " parameters, but its tensors hold " +
                         count(held) + " values (tensors missing, or hyperparameters that are not the file's)");
}

}  // namespace flow
