#include "report/context.h"

#include <algorithm>

#include "core/error.h"

namespace anisofit::report {

Context::Context(const ReportInput& input)
    : in(input), data(*input.data), sel(*input.selection), rival(main_rival(sel)) {
  region.resize(data.size());
  double max_mean = 0.0;
  for (std::size_t i = 0; i < data.size(); ++i) {
    region[i] = classify_sample(data, i);
    ++region_count[static_cast<int>(region[i])];
    max_mean = std::max(max_mean, measured_mean(i));
  }
  // Floor of the relative residual: the estimated additive noise, and never below 1e-4 of the
  // brightest sample (so that samples at the noise level do not show as huge relative errors).
  residual_floor = std::max(sel.noise_floor, 1e-4 * max_mean);
  if (!(residual_floor > 0.0)) residual_floor = 1e-12;
  order = report_order(sel);
}

std::vector<std::string> Context::data_notes() const {
  std::vector<std::string> notes = in.csv_warnings;
  notes.insert(notes.end(), sel.notes.begin(), sel.notes.end());
  return notes;
}

std::string Context::display(int i) const {
  if (i == sel.selected) return sel.candidates[i].label + " [selected]";
  if (i == rival) return sel.candidates[i].label + " [main rival]";
  return sel.candidates[i].label;
}

double Context::measured_mean(std::size_t i) const {
  double s = 0.0;
  for (int c = 0; c < data.channels; ++c) s += data.intensity(i, c);
  return s / data.channels;
}

std::vector<int> report_order(const Selection& sel) {
  std::vector<int> order;
  for (int i = 0; i < static_cast<int>(sel.candidates.size()); ++i) order.push_back(i);
  return order;
}

bool has_lobe(const Candidate& c) { return member_has_lobe(c.options.model); }

ModelParams evaluable(const Candidate& c) { return member_params(c.options.model, c.fit.params); }

Style candidate_style(const Candidate& c, bool selected) {
  using charts::rgb;
  using charts::Stroke;
  Style s{rgb(120, 120, 120), Stroke::kSolid, 3};
  switch (c.options.model) {
    case FamilyMember::kLambert:
      s.colour = rgb(110, 110, 110);
      s.stroke = Stroke::kDotted;
      break;
    case FamilyMember::kTakagiIso:
      s.colour = rgb(0, 150, 140);
      break;
    case FamilyMember::kTakagi:
      s.colour = c.options.free_psi ? rgb(110, 60, 190) : rgb(25, 85, 200);
      s.stroke = c.options.free_psi ? Stroke::kDashed : Stroke::kSolid;
      break;
    case FamilyMember::kOhira:
      s.colour = c.options.free_psi ? rgb(200, 40, 40) : rgb(235, 125, 0);
      s.stroke = c.options.free_psi ? Stroke::kDashed : Stroke::kSolid;
      break;
  }
  if (s.stroke != Stroke::kSolid) s.thickness = 2;
  if (selected && s.stroke == Stroke::kSolid) s.thickness = 4;
  return s;
}

std::string channel_name(int channels, int c) {
  if (channels != 3) return {};
  static const char* kNames[] = {"R", "G", "B"};
  return kNames[c];
}

}  // namespace anisofit::report
