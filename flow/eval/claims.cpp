// claims.cpp — the paper's claims, checked one by one on an evaluation (see claims.h).
//
// Contents:  the comparisons · the claims · markdown
#include "flow/eval/claims.h"
#include "flow/eval/report_format.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace flow {
using namespace report_format;
namespace {

std::string mm(double metres) { return fixed(1000 * metres, 2); }

int model_of(const Evaluation& eval, Variant variant) {
  for (int m = 0; m < int(eval.models.size()); ++m)
    if (eval.models[size_t(m)].model.variant == variant) return m;
  return -1;
}

// The bone RMSE or σ of a row's summary, or of a protocol result.
double bone_value(const Row* row, bool rmse) {
  if (!row) return NAN;
  return rmse ? row->summary.bone_rmse.mean : row->summary.bone_sigma.mean;
}

const ProtocolResult* protocol_of(const ProtocolStudy* study, int model, int config) {
  if (!study) return nullptr;
  for (const ProtocolResult& r : study->results)
    if (r.model == model && r.config == config) return &r;
  return nullptr;
}

}  // namespace

// ---------------------------------------------------------------- the claims
std::vector<Claim> check_claims(const Evaluation& eval, const ProtocolStudy* protocol) {
  std::vector<Claim> claims;
  const int mg = model_of(eval, Variant::MG), smg = model_of(eval, Variant::SMG), stmg = model_of(eval, Variant::STMG);
  if (mg < 0 || smg < 0 || stmg < 0) return claims;
  const int graph_models[] = {smg, stmg};
  const char* metric_names[] = {"bone RMSE", "bone σ"};

  // 1. Complete input: every model keeps its bones: each model's complete value is below MG's value
  //    under every incomplete configuration (the paper's own yardstick of "bad").
  {
    Claim claim{"With complete past input all three models have small bone-length RMSE and σ",
                "each model's complete-input value is below MG's under every missing-marker configuration",
                {}};
    for (int m : {mg, smg, stmg})
      for (int metric = 0; metric < 2; ++metric) {
        const double value = bone_value(find_row(eval, Task::Generation, m, 0), metric == 0);
        for (int c = 1; c < int(eval.configs.size()); ++c) {
          const double bad = bone_value(find_row(eval, Task::Generation, mg, c), metric == 0);
          claim.checks.push_back({eval.models[size_t(m)].name, metric_names[metric],
                                  "complete vs MG " + eval.configs[size_t(c)].name, mm(value) + " < " + mm(bad),
                                  value < bad});
        }
      }
    claims.push_back(claim);
  }
  // 2. Incomplete input: MG degrades (its incomplete value over its complete one), SMG and STMG stay
  //    small (below MG's in the same configuration, and a smaller rise over their own complete value).
  {
    Claim claim{
        "With incomplete past input MG degrades badly while SMG and STMG stay small",
        "MG's value rises over its complete one; each graph model's value is below MG's and rises by a smaller factor",
        {}};
    for (int c = 1; c < int(eval.configs.size()); ++c)
      for (int metric = 0; metric < 2; ++metric) {
        const double mg_full = bone_value(find_row(eval, Task::Generation, mg, 0), metric == 0);
        const double mg_cut = bone_value(find_row(eval, Task::Generation, mg, c), metric == 0);
        const std::string& config = eval.configs[size_t(c)].name;
        claim.checks.push_back(
            {"MG", metric_names[metric], config + " vs complete", mm(mg_cut) + " > " + mm(mg_full), mg_cut > mg_full});
        for (int m : graph_models) {
          const double full = bone_value(find_row(eval, Task::Generation, m, 0), metric == 0);
          const double cut = bone_value(find_row(eval, Task::Generation, m, c), metric == 0);
          char rise[96];
          std::snprintf(rise, sizeof rise, "; rise %.2f× vs MG's %.2f×", cut / full, mg_cut / mg_full);
          claim.checks.push_back({eval.models[size_t(m)].name, metric_names[metric], config + " vs MG",
                                  mm(cut) + " vs " + mm(mg_cut) + rise, cut < mg_cut && cut / full < mg_cut / mg_full});
        }
      }
    claims.push_back(claim);
  }
  // 3. Reconstruction: SMG and STMG fill the missing markers with small bone errors, MG does not —
  //    each graph model's filled clip has lower bone RMSE / σ than MG's, by time reversal over the
  //    whole clip (Table II) and by the paper's protocol (a missing past filled from its future).
  {
    Claim claim{"In reconstruction SMG and STMG fill missing markers with small bone errors, MG does not",
                "each graph model's bone value of the filled motion is below MG's",
                {}};
    for (int c = 1; c < int(eval.configs.size()); ++c)
      for (int metric = 0; metric < 2; ++metric)
        for (int m : graph_models) {
          const std::string& config = eval.configs[size_t(c)].name;
          const double value = bone_value(find_row(eval, Task::Reconstruction, m, c), metric == 0);
          const double reference = bone_value(find_row(eval, Task::Reconstruction, mg, c), metric == 0);
          claim.checks.push_back({eval.models[size_t(m)].name, metric_names[metric], config + ", whole clip",
                                  mm(value) + " vs MG " + mm(reference), value < reference});
          const ProtocolResult* p = protocol_of(protocol, m, c);
          const ProtocolResult* p_mg = protocol_of(protocol, mg, c);
          if (p && p_mg) {
            const double v = metric == 0 ? p->bone_rmse : p->bone_sigma,
                         r = metric == 0 ? p_mg->bone_rmse : p_mg->bone_sigma;
            claim.checks.push_back({eval.models[size_t(m)].name, metric_names[metric], config + ", protocol",
                                    mm(v) + " vs MG " + mm(r), v < r});
          }
        }
    claims.push_back(claim);
  }
  return claims;
}

int Claim::held() const {
  int n = 0;
  for (const ClaimCheck& c : checks) n += c.holds;
  return n;
}

const char* Claim::verdict() const {
  const int n = held();
  return n == int(checks.size()) ? "supported" : n == 0 ? "not supported" : "partly supported";
}

// ---------------------------------------------------------------- markdown
std::string claims_markdown(const std::vector<Claim>& claims) {
  std::ostringstream md;
  if (claims.empty()) return "The paper's claims need an MG, an SMG and an STMG model; not checked.\n";
  for (size_t i = 0; i < claims.size(); ++i) {
    const Claim& c = claims[i];
    md << "**Claim " << i + 1 << ": " << c.statement << "** — " << c.verdict() << " (" << c.held() << " of "
       << c.checks.size() << " comparisons hold; the test: " << c.test << ").\n\n"
       << "| model | measure | comparison | mm | holds |\n|---|---|---|---|--:|\n";
    for (const ClaimCheck& k : c.checks)
      md << "| " << k.model << " | " << k.measure << " | " << k.comparison << " | " << k.values << " | "
         << (k.holds ? "yes" : "**no**") << " |\n";
    md << '\n';
  }
  return md.str();
}

}  // namespace flow
