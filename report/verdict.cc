#include "report/verdict.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/angles.h"
#include "core/format.h"
#include "report/context.h"
#include "report/report.h"

namespace anisofit {
namespace {

using report::has_lobe;

const NamedValue* find_named(const std::vector<NamedValue>& list, const std::string& name) {
  for (const NamedValue& v : list) {
    if (v.name == name) return &v;
  }
  return nullptr;
}

// "0.05 +- 0.0003" for each channel, joined by ", " (the summary lines: plain ASCII).
std::string value_with_error(const NamedValue& v, const NamedValue* e) {
  std::string out;
  for (std::size_t c = 0; c < v.values.size(); ++c) {
    if (c) out += ", ";
    out += std::isnan(v.values[c]) ? "not identifiable" : format_sig(v.values[c], 4);
    if (e != nullptr && c < e->values.size()) out += " +- " + format_sig(e->values[c], 2, "n/a");
  }
  return out;
}

// The model in the words of docs/models.md, with its label: "the anisotropic
// microfacet-ellipsoid model (takagi, Takagi's model T)".
std::string describe(const Candidate& c, bool capital = false) {
  std::string s;
  switch (c.options.model) {
    case FamilyMember::kLambert:
      s = "a purely diffuse surface (" + c.label + ", Lambert)";
      break;
    case FamilyMember::kTakagiIso:
      s = "an isotropic lobe (" + c.label + ", Takagi's model with a = b)";
      break;
    case FamilyMember::kTakagi:
      s = "the anisotropic microfacet-ellipsoid model (" + c.label + ", Takagi's model T)";
      break;
    case FamilyMember::kOhira:
      s = "Ohira's ellipsoid around the mirror direction (" + c.label + ", model O)";
      break;
  }
  if (capital && !s.empty() && s[0] >= 'a' && s[0] <= 'z') s[0] = static_cast<char>(s[0] - 32);
  return s;
}

std::string region_words(Region r) {
  switch (r) {
    case Region::kGrazingSameSide:
      return "the grazing samples on the light's side";
    case Region::kSpecular:
      return "the samples near the mirror direction";
    case Region::kRetro:
      return "the samples near the light (retro-reflection)";
    case Region::kOther:
      return "the samples away from the mirror direction and the light";
  }
  return std::string(region_name(r));
}

std::string times(double ratio) {
  if (!std::isfinite(ratio)) return "n/a";
  return format_sig(ratio, ratio >= 10 ? 2 : 2) + "×";
}

// The region where `a` and `b` differ most in relative error (regions of at least 10
// samples first: a ratio of errors over a handful of samples says little). -1 if none.
int parting_region(const Candidate& a, const Candidate& b) {
  constexpr std::size_t kMinRegionSamples = 10;
  for (const std::size_t min_count : {kMinRegionSamples, std::size_t{1}}) {
    int where = -1;
    double most = -1.0;
    for (Region region : kRegions) {
      const int k = static_cast<int>(region);
      const RegionError& ea = a.fit.by_region[k];
      const RegionError& eb = b.fit.by_region[k];
      if (ea.count < min_count) continue;
      const double gap = std::abs(
          std::log(std::max(ea.relative_error, 1e-12) / std::max(eb.relative_error, 1e-12)));
      if (gap > most) most = gap, where = k;
    }
    if (where >= 0) return where;
  }
  return -1;
}

// The channel of a problem parameter name ("kd[1]" -> 1), -1 without one.
int channel_of(const std::string& name) {
  const auto open = name.find('[');
  if (open == std::string::npos || open + 2 >= name.size()) return -1;
  return name[open + 1] - '0';
}

std::string base_name(const std::string& name) { return name.substr(0, name.find('[')); }

// The bound a parameter (channel `c`, or -1) sits at, as text ("0"), or "" if none.
std::string active_bound(const FitResult& fit, const std::string& name, int c, int channels) {
  const std::string key = channels > 1 && c >= 0 ? name + "[" + std::to_string(c) + "]" : name;
  const std::string prefix = key + " at its ";
  for (const std::string& b : fit.active_bounds) {
    if (b.rfind(prefix, 0) != 0) continue;
    const auto at = b.rfind(' ');
    return b.substr(at + 1);
  }
  return {};
}

}  // namespace

int main_rival(const Selection& sel) {
  if (sel.candidates.empty()) return -1;
  const Candidate& s = sel.candidates[sel.selected];
  int best = -1;
  for (int i = 0; i < static_cast<int>(sel.candidates.size()); ++i) {
    const Candidate& c = sel.candidates[i];
    if (i == sel.selected || !has_lobe(c)) continue;
    const bool other = !has_lobe(s) || member_lobe(c.options.model) != member_lobe(s.options.model);
    if (!other) continue;
    if (best < 0 || c.fit.bic < sel.candidates[best].fit.bic) best = i;
  }
  return best;
}

std::vector<std::string> summary_lines(const Selection& sel) {
  std::vector<std::string> lines;
  if (sel.candidates.empty()) return lines;
  const Candidate& s = sel.candidates[sel.selected];
  // Nothing selected (selection_reason says why): the candidate shown is for reference only.
  lines.push_back("selected: " + (sel.selected_model.empty() ? std::string("none") : s.label) +
                  ": " + report::selection_reason(sel));

  std::string params = "parameters (gauge " + s.fit.gauge + "):";
  bool first = true;
  auto add = [&](const NamedValue& v, const NamedValue* e, const std::string& unit) {
    params += std::string(first ? " " : ", ") + v.name + " = " + (v.values.size() > 1 ? "[" : "") +
              value_with_error(v, e) + (v.values.size() > 1 ? "]" : "") + unit;
    first = false;
  };
  for (std::size_t i = 0; i < s.fit.invariants.size(); ++i) {
    add(s.fit.invariants[i],
        i < s.fit.invariant_stderrs.size() ? &s.fit.invariant_stderrs[i] : nullptr, "");
  }
  if (s.options.free_psi) {
    if (const NamedValue* psi = find_named(s.fit.values, "psi"))
      add(*psi, find_named(s.fit.stderrs, "psi"), " deg");
  }
  // kd when the fit says it is there (more than two standard errors above 0 in a channel).
  if (const NamedValue* kd = find_named(s.fit.values, "kd")) {
    const NamedValue* e = find_named(s.fit.stderrs, "kd");
    bool significant = !has_lobe(s);
    for (std::size_t c = 0; c < kd->values.size(); ++c) {
      const double se = e != nullptr && c < e->values.size() ? e->values[c] : 0.0;
      if (kd->values[c] > 2.0 * se && kd->values[c] > 0.0) significant = true;
    }
    if (significant) add(*kd, e, "");
  }
  lines.push_back(params);
  if (!sel.light_scales.empty()) {  // compare --free light-scale
    std::string lights = "light scales (estimated once by " + sel.light_scale_label +
                         "; every candidate fitted to the data divided by them, its errors "
                         "with their uncertainty):";
    for (const LightScale& l : sel.light_scales) {
      lights += " theta_i " + format_sig(l.theta_i_deg, 4) + " phi_i " +
                format_sig(l.phi_i_deg, 4) + " " +
                (l.held ? std::string("1 (held)")
                        : format_fixed(l.scale, 4) + " +- " + format_fixed(l.error, 4)) +
                (&l == &sel.light_scales.back() ? "" : ",");
    }
    lines.push_back(lights);
  }

  const int rival = main_rival(sel);
  if (rival < 0) {
    lines.push_back("where the models part: no candidate of another form to compare with");
    return lines;
  }
  const Candidate& r = sel.candidates[rival];
  const int where = parting_region(s, r);
  if (where < 0) {
    lines.push_back("where the models part: no region holds samples");
    return lines;
  }
  const RegionError& a = s.fit.by_region[where];
  const RegionError& b = r.fit.by_region[where];
  lines.push_back("where the models part: " + std::string(region_name(kRegions[where])) + " (" +
                  std::to_string(a.count) + (a.count == 1 ? " sample" : " samples") +
                  "), relative error " + s.label + " " + format_percent(a.relative_error, "n/a") +
                  " vs " + r.label + " " + format_percent(b.relative_error, "n/a") +
                  "; overall RMSE " + format_sig(s.fit.rmse, 3) + " vs " +
                  format_sig(r.fit.rmse, 3));
  return lines;
}

std::string heldout_text(const Candidate& c) {
  return std::isnan(c.heldout_rmse) ? "" : format_sig(c.heldout_rmse, 4);
}

std::string label_list(const Selection& sel, const std::vector<int>& which) {
  std::string out;
  for (int i : which) out += (out.empty() ? "" : ", ") + sel.candidates[i].label;
  return out;
}

// "anisotropy supported, as microfacet ellipsoid (takagi) with the scratch angle psi free"
std::string supported_form(const Candidate& s) {
  switch (s.options.model) {
    case FamilyMember::kLambert:
      return "a diffuse surface suffices: no specular lobe is supported";
    case FamilyMember::kTakagiIso:
      return "the isotropic model suffices: a lobe is supported but not its anisotropy";
    case FamilyMember::kTakagi:
    case FamilyMember::kOhira:
      break;
  }
  return std::string(s.options.model == FamilyMember::kTakagi
                         ? "anisotropy supported, as microfacet ellipsoid (takagi)"
                         : "anisotropy supported, as intensity ellipsoid around the mirror "
                           "direction (ohira)") +
         (s.options.free_psi ? " with the scratch angle psi free" : "");
}

namespace report {

std::string selection_reason(const Selection& sel) {
  const SelectionVerdict& v = sel.verdict;
  if (sel.candidates.empty()) return "";
  const Candidate& s = sel.candidates[v.selected];
  if (v.kind == SelectionVerdict::Kind::kNoneIdentifiable) {
    return "no model is selected: the design cannot identify the parameters of any candidate (" +
           label_list(sel, v.rank_deficient) + " are all rank deficient); measure more geometries";
  }
  if (v.kind == SelectionVerdict::Kind::kNoSignal) {
    std::string zero;
    for (const std::string& name : v.zero_parameters) zero += (zero.empty() ? "" : ", ") + name;
    return "no model is selected: the data hold no signal any model can fit; the simplest model "
           "the evidence supports, " +
           s.label + ", is zero everywhere (" + zero +
           " at 0), as for values that are zero, negative or noise around zero";
  }
  auto versus = [&](const Candidate& other) {
    std::string t =
        "BIC " + format_rounded(other.fit.bic - s.fit.bic, true) + " for " + other.label;
    if (!std::isnan(s.heldout_rmse))
      t += ", held-out RMSE " + heldout_text(s) + " vs " + heldout_text(other);
    return t;
  };
  std::vector<std::string> parts;
  if (v.simpler >= 0) parts.push_back(versus(sel.candidates[v.simpler]));
  if (v.richer >= 0) {
    const Candidate& r = sel.candidates[v.richer];
    parts.push_back(versus(r) + (r.fit.bic - s.fit.bic <= kBicIndifference && r.fit.bic < s.fit.bic
                                     ? " (within " + format_sig(kBicIndifference, 1) +
                                           ": not positive evidence for the extra parameters)"
                                     : ""));
  }
  if (v.rival >= 0) parts.push_back(versus(sel.candidates[v.rival]));
  std::string reason = supported_form(s);
  if (!parts.empty()) {
    reason += " (";
    for (std::size_t i = 0; i < parts.size(); ++i) reason += (i ? "; " : "") + parts[i];
    reason += ")";
  }
  if (v.lower_heldout >= 0) {
    const Candidate& c = sel.candidates[v.lower_heldout];
    reason += "; note: " + c.label + " has a lower held-out RMSE (" + heldout_text(c) + " vs " +
              heldout_text(s) + ")";
  }
  if (!v.rank_deficient.empty()) {
    reason += "; not considered, as the design cannot identify their parameters: " +
              label_list(sel, v.rank_deficient);
  }
  for (const FailedCandidate& f : sel.failed) reason += "; " + f.label + " failed: " + f.error;
  return reason;
}

std::vector<std::string> verdict_sentences(const Selection& sel) {
  std::vector<std::string> out;
  if (sel.candidates.empty()) return out;
  if (sel.selected_model.empty()) {
    // Nothing the data support: the reason is the verdict.
    std::string reason = selection_reason(sel);
    if (!reason.empty() && reason[0] >= 'a' && reason[0] <= 'z')
      reason[0] = static_cast<char>(reason[0] - 32);
    out.push_back(reason + ".");
    return out;
  }
  const Candidate& s = sel.candidates[sel.selected];
  std::string first = "The data support " + describe(s);
  if (s.options.free_psi) {
    if (const NamedValue* psi = find_named(s.fit.values, "psi"))
      first += ", scratches at ψ = " + format_sig(psi->values[0], 2) + "°";
  }
  out.push_back(first + ".");

  std::vector<std::string> parts;
  // The best simpler candidate: the one the selected model has to beat.
  const int simpler = sel.verdict.simpler;
  const bool folds = std::isfinite(s.heldout_rmse) && s.heldout_rmse > 0.0;
  if (simpler >= 0) {
    const Candidate& c = sel.candidates[simpler];
    const double ratio = folds ? c.heldout_rmse / s.heldout_rmse : c.fit.rmse / s.fit.rmse;
    const std::string what = folds ? "on held-out samples" : "in RMSE on the samples";
    if (ratio >= 1.1) {
      parts.push_back(describe(c, true) + " is " + times(ratio) + " worse " + what + " (ΔBIC " +
                      format_rounded(c.delta_bic) + ")");
    } else {
      parts.push_back(describe(c, true) + " is about as good " + what + " (" + times(ratio) +
                      "), yet BIC prefers " + s.label + " by " + format_rounded(c.delta_bic));
    }
  }
  const int rival = main_rival(sel);
  if (rival >= 0) {
    const Candidate& r = sel.candidates[rival];
    const int where = parting_region(s, r);
    if (where >= 0) {
      const RegionError& er = r.fit.by_region[where];
      const RegionError& es = s.fit.by_region[where];
      parts.push_back(describe(r) + " misses " + region_words(kRegions[where]) + " by " +
                      format_percent(er.relative_error, "n/a") + " (" + s.label + ": " +
                      format_percent(es.relative_error, "n/a") + ")");
    }
  }
  if (!parts.empty()) {
    std::string second;
    for (std::size_t i = 0; i < parts.size(); ++i) second += (i ? "; " : "") + parts[i];
    if (second[0] >= 'a' && second[0] <= 'z') second[0] = static_cast<char>(second[0] - 32);
    out.push_back(second + ".");
  }
  return out;
}

std::string parameter_text(const FitResult& fit, const NamedValue& v, const NamedValue* e,
                           const std::string& pm) {
  std::string out;
  const int channels = static_cast<int>(v.values.size());
  for (int c = 0; c < channels; ++c) {
    if (c) out += ", ";
    if (channels == 3) out += channel_name(3, c) + ": ";
    if (std::isnan(v.values[c])) {
      out += "not identifiable";
      continue;
    }
    out += format_sig(v.values[c], 4);
    const std::string bound = active_bound(fit, v.name, c, channels);
    if (!bound.empty()) {
      out += " (at bound " + bound + ")";
    } else if (e != nullptr && c < static_cast<int>(e->values.size())) {
      out += pm + format_sig(e->values[c], 2, "n/a");
    }
  }
  if (e == nullptr) out += " (held)";
  return out;
}

std::string parametrisation_note(const Selection& sel, int k) {
  const Candidate& c = sel.candidates[k];
  if (!c.options.free_psi || c.fit.invariants.size() < 2) return {};
  int held = -1;
  for (int i = 0; i < static_cast<int>(sel.candidates.size()); ++i) {
    const Candidate& h = sel.candidates[i];
    if (h.options.model == c.options.model && !h.options.free_psi) held = i;
  }
  if (held < 0 || sel.candidates[held].fit.invariants.size() < 2) return {};
  const Candidate& h = sel.candidates[held];
  const NamedValue* psi = find_named(c.fit.values, "psi");
  if (psi == nullptr || psi->values.empty()) return {};
  const double psi_deg = wrap_degrees_180(psi->values[0]);
  const double x1 = c.fit.invariants[0].values[0], y1 = c.fit.invariants[1].values[0];
  const double x0 = h.fit.invariants[0].values[0], y0 = h.fit.invariants[1].values[0];
  auto close = [](double a, double b) {
    return std::abs(a - b) <= 0.05 * std::max(std::abs(a), std::abs(b));
  };
  const bool same = close(x1, x0) && close(y1, y0);
  const bool swapped = close(x1, y0) && close(y1, x0);
  const double turned = std::abs(std::abs(psi_deg) - 90.0);
  const double cost_gap = std::abs(c.fit.cost - h.fit.cost) /
                          std::max({std::abs(c.fit.cost), std::abs(h.fit.cost), 1e-300});
  const std::string first = c.fit.invariants[0].name, second = c.fit.invariants[1].name;
  if (same && std::abs(psi_deg) <= 2.0) {
    return "the same surface as " + h.label + " (ψ = " + format_fixed(psi_deg, 1) + "°)";
  }
  if (!swapped || turned > 5.0) return {};
  if (c.options.model != FamilyMember::kOhira) {
    return "the same surface as " + h.label +
           " written as (b, a, ψ + 90°) (docs/models.md, "
           "the gauge); shown here in canonical form, a ≤ b";
  }
  std::string note = first + " and " + second + " exchanged against " + h.label +
                     ", ψ = " + format_fixed(psi_deg, 1) +
                     "°: for model O not the same surface in general (docs/models.md)";
  if (cost_gap <= 0.01) {
    note += ", but this design cannot tell the two apart (costs within " +
            (cost_gap < 1e-4 ? std::string("0.01%") : format_percent(cost_gap)) + ")";
  }
  return note;
}

std::vector<MergedWarning> merged_warnings(const Selection& sel) {
  std::vector<MergedWarning> out;
  std::map<std::string, std::size_t> index;
  for (const Candidate& c : sel.candidates) {
    for (const Warning& w : c.fit.warnings) {
      std::string sentence = warning_message(w);
      std::string channel;
      if (w.code == WarningCode::kBoundActive) {
        // "kd[1] at its bound": one sentence per parameter and bound, the channels listed.
        const std::string name = w.text("parameter");
        const int ch = channel_of(name);
        if (ch >= 0) channel = channel_name(3, ch);
        Warning merged = w;
        merged.set("parameter", base_name(name));
        const std::string text = warning_message(merged);
        const std::string prefix = "bound active at the solution: ";
        const std::string rest = text.rfind(prefix, 0) == 0 ? text.substr(prefix.size()) : text;
        const std::string base = base_name(name);
        sentence = base + " at its bound" + rest.substr(base.size()).replace(0, 3, " ");
      }
      auto [it, fresh] = index.try_emplace(sentence, out.size());
      if (fresh) out.push_back({sentence, {}, {}});
      MergedWarning& m = out[it->second];
      if (std::find(m.models.begin(), m.models.end(), c.label) == m.models.end())
        m.models.push_back(c.label);
      if (!channel.empty() &&
          std::find(m.channels.begin(), m.channels.end(), channel) == m.channels.end())
        m.channels.push_back(channel);
    }
  }
  return out;
}

std::string merged_warning_text(const MergedWarning& w) {
  auto list = [](const std::vector<std::string>& v) {
    std::string s;
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
    return s;
  };
  std::string s = w.sentence;
  if (!w.channels.empty() && w.channels.size() < 3)
    s += " in channel" + std::string(w.channels.size() > 1 ? "s " : " ") + list(w.channels) + " of";
  else
    s += " in";
  return s + " " + list(w.models);
}

}  // namespace report
}  // namespace anisofit
