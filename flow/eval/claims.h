// claims.h — the paper's claims, checked one by one on our numbers, for all three models, on bone
// RMSE and σ, generation and reconstruction. No threshold of our own: every test compares our rows
// with each other, the way the paper's statements do (MG's degraded values are its yardstick of
// "bad", a model's complete-input value its own baseline).
//   1  complete past input: all models small RMSE / σ
//   2  incomplete past input: MG degrades badly, SMG and STMG stay small
//   3  reconstruction: SMG and STMG fill with small bone errors, MG does not (whole-clip time
//      reversal and the paper's protocol, protocol.h)
// A claim is supported when every comparison holds, partly when some do.
#pragma once
#include "flow/eval/evaluation.h"
#include "flow/eval/protocol.h"

#include <string>
#include <vector>

namespace flow {

struct ClaimCheck {
  std::string model, measure, comparison, values;
  bool holds = false;
};

struct Claim {
  std::string statement, test;
  std::vector<ClaimCheck> checks;
  int held() const;
  const char* verdict() const;  // "supported", "partly supported", "not supported"
};

// Empty when the evaluation lacks an MG, SMG or STMG model.
std::vector<Claim> check_claims(const Evaluation& eval, const ProtocolStudy* protocol = nullptr);
std::string claims_markdown(const std::vector<Claim>& claims);

}  // namespace flow
