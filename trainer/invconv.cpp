#include "trainer/invconv.h"

namespace flow::train {

InvConvImpl::InvConvImpl(int64_t channels_, int64_t nodes_) : channels(channels_), nodes(nodes_) {
  // A random rotation (QR of a Gaussian matrix), decomposed once in double precision. The global
  // torch generator is seeded by the trainer, so the initialization is reproducible.
  auto q = std::get<0>(torch::linalg_qr(torch::randn({channels, channels}, torch::kFloat64)));
  auto [p, l, u] = torch::linalg_lu(q);
  auto s = u.diagonal();
  P = register_buffer("P", p.to(torch::kFloat32));
  sign_s = register_buffer("sign_s", s.sign().to(torch::kFloat32));
  L = register_parameter("L", l.to(torch::kFloat32));
  U = register_parameter("U", u.triu(1).to(torch::kFloat32));
  log_s = register_parameter("log_s", s.abs().log().to(torch::kFloat32));
}

torch::Tensor InvConvImpl::weight() const {
  // Only the strictly-lower part of L and the strictly-upper part of U count (the contract).
  auto lower = L.tril(-1) + torch::eye(channels, L.options());
  auto upper = U.triu(1) + torch::diag(sign_s * log_s.exp());
  return P.matmul(lower.matmul(upper));
}

// Rows of x hold G nodes of C channels each: y_n = W x_n is (M*G, C) @ W^T.
torch::Tensor InvConvImpl::forward(const torch::Tensor& x) {
  auto rows = x.reshape({-1, channels});
  return rows.matmul(weight().t()).reshape(x.sizes());
}

torch::Tensor InvConvImpl::inverse(const torch::Tensor& y) {
  auto rows = y.reshape({-1, channels});
  return rows.matmul(torch::inverse(weight()).t()).reshape(y.sizes());
}

}  // namespace flow::train
