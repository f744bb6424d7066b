// driven_report.cpp — report.md's "Driven by held commands" section and tables.json's "driven".
#include "flow/eval/driven.h"
#include "flow/eval/report_format.h"

#include <sstream>

namespace flow {
using namespace report_format;
namespace {

std::string percent_off(double achieved, double commanded) {
  if (!(commanded > 0)) return "—";
  const double off = 100.0 * (achieved / commanded - 1.0);
  return (off >= 0 ? "+" : "") + fixed(off, 0) + " %";
}

// "2.1× · 1.9/s · 0.71 m · +3 %": skating against the data, cadence, step length, speed against the command.
std::string cell(const DrivenRow* row, const DrivenSpan& span) {
  if (!row) return "—";
  if (row->diverged == row->runs) return "diverged";
  std::string text = row->gait.has_contacts() ? fixed(row->skate_ratio(), 1) + "×" : "no contacts";
  text += " · " + fixed(row->gait.cadence_hz, 2) + "/s";
  if (row->gait.has_contacts()) text += " · " + fixed(row->gait.step_m, 2) + " m";
  text += " · " + percent_off(row->gait.hips_mps, std::abs(span.forward_mps));
  if (row->diverged > 0) text += " (" + std::to_string(row->diverged) + " diverged)";
  return text;
}

}  // namespace

std::string driven_markdown(const Evaluation& eval, const DrivenStudy& study) {
  const DrivenOptions& o = study.options;
  std::ostringstream out;
  out << "## Driven by held commands (the viewer's case)\n\n"
      << "Every model from its bundled seed, each command held as a key is (driven.h), " << o.seeds << " seeds at τ "
      << fixed(o.temperature, 1)
      << "; a span is judged against the test split's clips of its gait nearest its speed, measured the same "
         "way. A cell: the heels' planted speed × the data's · heel contacts per second · step length · the "
         "hips' speed against the command.\n\n";
  out << "| span | data clips | data hips speed (m/s) | data skate (m/s) | data cadence (/s) | data step (m) |\n"
      << "|---|--:|--:|--:|--:|--:|\n";
  for (size_t c = 0; c < o.courses.size(); ++c)
    for (size_t s = 0; s < o.courses[c].spans.size(); ++s) {
      const DrivenReference& ref = study.references[c][s];
      out << "| " << o.courses[c].spans[s].name << " | " << ref.clips.size() << " | " << fixed(ref.min_mps, 2) << "–"
          << fixed(ref.max_mps, 2) << " | " << fixed(ref.gait.skate_mps, 3) << " | " << fixed(ref.gait.cadence_hz, 2)
          << " | " << fixed(ref.gait.step_m, 2) << " |\n";
    }
  for (DrivenMode mode : kDrivenModes) {
    out << "\n**" << driven_mode_name(mode) << "**\n\n| span |";
    for (const EvalModel& m : eval.models) out << ' ' << m.name << " |";
    out << "\n|---|";
    for (size_t m = 0; m < eval.models.size(); ++m) out << "--:|";
    out << '\n';
    for (size_t c = 0; c < o.courses.size(); ++c)
      for (size_t s = 0; s < o.courses[c].spans.size(); ++s) {
        out << "| " << o.courses[c].spans[s].name << " |";
        for (size_t m = 0; m < eval.models.size(); ++m)
          out << ' ' << cell(study.find(int(m), int(c), int(s), mode), o.courses[c].spans[s]) << " |";
        out << '\n';
      }
  }
  out << "\n" << study.generated_frames << " frames generated in " << fixed(study.run_seconds, 1) << " s.\n";
  return out.str();
}

nlohmann::json driven_json(const Evaluation& eval, const DrivenStudy& study) {
  const auto gait_json = [](const GaitMeasure& g) {
    return nlohmann::json{{"skate_mps", number(g.skate_mps)},   {"skate_mean_mps", number(g.skate_mean_mps)},
                          {"cadence_hz", number(g.cadence_hz)}, {"hips_mps", number(g.hips_mps)},
                          {"step_m", number(g.step_m)},         {"contact_frames", g.contact_frames}};
  };
  nlohmann::json j = {{"seeds", study.options.seeds},
                      {"temperature", study.options.temperature},
                      {"run_seconds", study.run_seconds},
                      {"spans", nlohmann::json::array()},
                      {"rows", nlohmann::json::array()}};
  const auto& courses = study.options.courses;
  for (size_t c = 0; c < courses.size(); ++c)
    for (size_t s = 0; s < courses[c].spans.size(); ++s) {
      const DrivenSpan& span = courses[c].spans[s];
      const DrivenReference& ref = study.references[c][s];
      nlohmann::json clips = nlohmann::json::array();
      for (int k : ref.clips) clips.push_back(eval.clips[size_t(k)].name);
      j["spans"].push_back({{"name", span.name},
                            {"forward_mps", span.forward_mps},
                            {"turn_dps", span.turn_dps},
                            {"gait", span.run ? "run" : "walk"},
                            {"from_s", span.from_s},
                            {"to_s", span.to_s},
                            {"reference", {{"clips", clips}, {"gait", gait_json(ref.gait)}}}});
    }
  for (const DrivenRow& r : study.rows) {
    const DrivenSpan& span = courses[size_t(r.course)].spans[size_t(r.span)];
    j["rows"].push_back(
        {{"model", eval.models[size_t(r.model)].name},
         {"span", span.name},
         {"mode", driven_mode_name(r.mode)},
         {"gait", gait_json(r.gait)},
         {"skate_ratio", number(r.skate_ratio())},
         {"speed_ratio", number(span.forward_mps != 0 ? r.gait.hips_mps / std::abs(span.forward_mps) : std::nan(""))},
         {"runs", r.runs},
         {"diverged", r.diverged}});
  }
  return j;
}

}  // namespace flow
