// lstm.h — one LSTM layer with torch.nn.LSTM semantics (gates i, f, g, o), stepped one frame at a time.
//
// The file's weight_ih [4H, E] and weight_hh [4H, H] are loaded side by side into one [4H, E+H]
// matrix, so a frame costs a single matrix-vector (or, batched, matrix-matrix) product over [e; h].
// A narrow layer's weights are float16 or int8 values (set_format); a single column then reads their
// packed copy, and batches the float32 matrix of the same values.
#pragma once
#include "flow/model/layers/half_matrix.h"
#include "flow/model/layers/int8_matrix.h"
#include "flow/model/layers/parameter.h"

#include <Eigen/Core>

namespace flow {

struct Lstm {
  int inputs = 0, hidden = 0;
  Eigen::MatrixXf weight;                   // [4H, E + H] = [weight_ih | weight_hh]
  Eigen::VectorXf bias_ih, bias_hh;         // [4H]
  Eigen::VectorXf bias;                     // bias_ih + bias_hh, derived by prepare()
  WeightFormat format = WeightFormat::F32;  // the values weight holds
  Eigen::MatrixXf scales;                   // int8: [4H, 2] row scales of weight_ih (col 0) and weight_hh (col 1)
  HalfMatrix packed;                        // float16: weight packed, derived by prepare()
  Int8Matrix packed8;                       // int8: weight packed, derived by prepare()
};

// The carried state of B independent sequences (one per column).
struct LstmState {
  Eigen::MatrixXf h, c;  // H x B
};

Lstm make_lstm(int inputs, int hidden);  // zeros
void prepare(Lstm& layer);               // bias, and the packed copy of a narrow layer's weight (on its grid)
// Rounds weight to the grid of `format` (int8: new row scales, the largest weight of a row at ±127)
// and prepares. Back to F32 keeps the rounded values.
void set_format(Lstm& layer, WeightFormat format);
void list_parameters(Lstm& layer, const std::string& prefix, Parameters& out);

LstmState make_lstm_state(const Lstm& layer, int batch);
void reset(LstmState& state);  // zero h and c: the start of a sequence

// gates = weight [e; h] for a batch (E + H) x B: one column reads the packed int8 or float16 copy
// when the layer has one, a batch the float32 matrix. No bias.
void multiply(const Lstm& layer, const Eigen::Ref<const Eigen::MatrixXf>& input, Eigen::Ref<Eigen::MatrixXf> gates);

// One frame. `input` is (E + H) x B: the caller fills the top E rows; the bottom H rows are
// overwritten with the previous h. `gates` is 4H x B scratch. The new h is state.h.
void forward(const Lstm& layer, Eigen::Ref<Eigen::MatrixXf> input, Eigen::Ref<Eigen::MatrixXf> gates, LstmState& state);

}  // namespace flow
