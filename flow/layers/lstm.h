// lstm.h — one LSTM layer with torch.nn.LSTM semantics (gates i, f, g, o), stepped one frame at a time.
//
// The file's weight_ih [4H, E] and weight_hh [4H, H] are loaded side by side into one [4H, E+H]
// matrix, so a frame costs a single matrix-vector (or, batched, matrix-matrix) product over [e; h].
// A half layer's weights are float16 values; a single column then reads their packed float16 copy.
#pragma once
#include "flow/layers/half_matrix.h"
#include "flow/layers/parameter.h"

#include <Eigen/Core>

namespace flow {

struct Lstm {
  int inputs = 0, hidden = 0;
  Eigen::MatrixXf weight;            // [4H, E + H] = [weight_ih | weight_hh]
  Eigen::VectorXf bias_ih, bias_hh;  // [4H]
  Eigen::VectorXf bias;              // bias_ih + bias_hh, derived by prepare()
  bool half = false;                 // weight holds float16 values (prepare() rounds it so)
  HalfMatrix packed;                 // weight as float16, derived by prepare() for a half layer
};

// The carried state of B independent sequences (one per column).
struct LstmState {
  Eigen::MatrixXf h, c;  // H x B
};

Lstm make_lstm(int inputs, int hidden);  // zeros
void prepare(Lstm& layer);  // bias; for a half layer, rounds weight to float16 and packs it
void list_parameters(Lstm& layer, const std::string& prefix, Parameters& out);

LstmState make_lstm_state(const Lstm& layer, int batch);
void reset(LstmState& state);  // zero h and c: the start of a sequence

// One frame. `input` is (E + H) x B: the caller fills the top E rows; the bottom H rows are
// overwritten with the previous h. `gates` is 4H x B scratch. The new h is state.h.
void forward(const Lstm& layer, Eigen::Ref<Eigen::MatrixXf> input, Eigen::Ref<Eigen::MatrixXf> gates,
             LstmState& state);

}  // namespace flow
