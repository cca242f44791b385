#include "study/stability_map.h"

#include <algorithm>
#include <functional>
#include <limits>
#include <sstream>

#include "core/format.h"
#include "io/atomic_file.h"
#include "io/json_schema.h"
#include "report/charts.h"

namespace anisofit::study {
namespace {

const std::array<charts::Colour, kNumOutcomes> kOutcomeColours = {
    charts::rgb(46, 139, 87),    // right: green
    charts::rgb(140, 200, 235),  // within errors: light blue
    charts::rgb(240, 170, 60),   // warned: orange
    charts::rgb(150, 150, 150),  // error: grey
    charts::rgb(215, 40, 40),    // silent: red
};

// A method in words, for the doc's table of methods.
std::string method_words(const Method& m) {
  std::string s = residual_space_name(m.residual) + " residuals, loss ";
  s += m.loss == LossSpec::Kind::kNone    ? "none"
       : m.loss == LossSpec::Kind::kHuber ? "huber"
                                          : "cauchy";
  s += m.loss == LossSpec::Kind::kNone ? "" : " (--loss KIND:auto, scale from the data)";
  s += m.free_psi ? ", psi free" : ", psi held at 0";
  s += m.user_start ? ", the condition's start given with --init" : ", no start (grid search)";
  if (m.compare) {
    s = "compare_models() (every member of the family, psi held and free, BIC; no folds), "
        "judged on the candidate it selects: a selected member of another form than the "
        "truth's misses the truth's quantities";
  }
  return s;
}

}  // namespace

double median_of(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::string cell_text(const Cell& cell) {
  if (cell.n() == 0) return "n/a";
  const auto& k = cell.counts;
  std::string s = std::to_string(k[0]) + " · " + std::to_string(k[1]) + " · " +
                  std::to_string(k[2]) + " · " + std::to_string(k[3]) + " · ";
  const int silent = k[static_cast<int>(Outcome::kSilent)];
  s += silent > 0 ? "**" + std::to_string(silent) + "**" : "0";
  return s;
}

Json to_json(const std::vector<Condition>& conds, const std::vector<Method>& meths,
             const CellGrid& cells, int seeds) {
  Json out = with_schema(kStabilitySchema, Json::object());
  out["seeds"] = seeds;
  Json cs = Json::array();
  for (std::size_t ci = 0; ci < conds.size(); ++ci) {
    Json c = Json::object();
    c["name"] = conds[ci].name;
    Json ms = Json::array();
    for (std::size_t mi = 0; mi < meths.size(); ++mi) {
      const Cell& cell = cells[ci][mi];
      Json m = Json::object();
      m["method"] = meths[mi].name;
      m["fits"] = cell.n();
      for (int k = 0; k < kNumOutcomes; ++k) m[kOutcomeNames[k]] = cell.counts[k];
      m["with warnings"] = cell.warned;
      m["silent seeds"] = cell.silent_seeds;
      m["median seconds"] = median_of(cell.seconds);
      ms.push_back(m);
    }
    c["methods"] = ms;
    cs.push_back(c);
  }
  out["conditions"] = cs;
  return out;
}

svg::Canvas draw_map(const std::vector<Condition>& conds, const std::vector<Method>& meths,
                     const CellGrid& cells, int seeds) {
  charts::Plot plot;
  const int nc = static_cast<int>(conds.size()), nm = static_cast<int>(meths.size());
  plot.width = 220 + 105 * nm;
  plot.height = 150 + 26 * nc;
  plot.title = "Where each method fails: outcome of " + std::to_string(seeds) + " seeds per cell";
  plot.notes = {
      "green right, blue within its errors, orange wrong but warned, grey refused "
      "with an error, red wrong and silent (their count written in the cell)"};
  plot.grid = false;
  plot.legend = charts::LegendPlace::kNone;
  plot.x.label = "method";
  plot.x.min = 0, plot.x.max = nm;
  plot.y.label = "condition";
  plot.y.min = 0, plot.y.max = nc;
  for (int mi = 0; mi < nm; ++mi) {
    plot.x.ticks.push_back(mi + 0.5);
    plot.x.tick_labels.push_back(meths[mi].name);
  }
  for (int ci = 0; ci < nc; ++ci) {
    plot.y.ticks.push_back(nc - ci - 0.5);
    plot.y.tick_labels.push_back(conds[ci].name);
  }
  for (int ci = 0; ci < nc; ++ci) {
    for (int mi = 0; mi < nm; ++mi) {
      const Cell& cell = cells[ci][mi];
      const int n = std::max(cell.n(), 1);
      double x = mi + 0.04;
      const double width = 0.92, y0 = nc - ci - 0.92, y1 = nc - ci - 0.08;
      for (int k = 0; k < kNumOutcomes; ++k) {
        if (cell.counts[k] == 0) continue;
        const double w = width * cell.counts[k] / n;
        charts::Shade s;
        s.x0 = x, s.x1 = x + w, s.y0 = y0, s.y1 = y1;
        s.colour = kOutcomeColours[k];
        plot.shades.push_back(s);
        x += w;
      }
      const int silent = cell.counts[static_cast<int>(Outcome::kSilent)];
      if (silent > 0 || cell.n() == 0) {
        charts::Label label;
        label.x = mi + 0.5, label.y = nc - ci - 0.68;
        label.text = cell.n() == 0 ? "n/a" : std::to_string(silent) + " silent";
        label.colour = charts::rgb(0, 0, 0);
        label.align = charts::Align::kCentre;
        label.size = 12;
        plot.labels.push_back(label);
      }
    }
  }
  return charts::draw(plot);
}

void write_doc(const StabilityOptions& options, const std::vector<Condition>& conds,
               const std::vector<Method>& meths, const CellGrid& cells, const std::string& alarms) {
  std::ostringstream o;
  o << "# Stability map: where each fitting method fails\n\n"
    << "<!-- generated by `bash scripts/stability.sh` (anisofit stability); do not edit -->\n\n"
    << "Each hard condition below is synthesised with seeds 1 to " << options.seeds
    << " and fitted by every method through the public `fit()`. The question for each fit: "
       "did it reach the truth, and if not, did it say so?\n\n"
    << "Regenerate this page and its chart with `bash scripts/stability.sh` (it runs "
       "`anisofit stability --seeds "
    << options.seeds
    << " --doc docs/stability.md --chart docs/figures/stability.svg`). A "
       "single cell with every fit described: `anisofit stability --conditions 'NAME' "
       "--methods 'METHOD' --seeds N --verbose`.\n\n"
    << "## Outcomes\n\n"
    << kRules << "\n\n";
  if (!options.chart.empty()) {
    std::string rel = options.chart;
    if (rel.rfind("docs/", 0) == 0) rel = rel.substr(5);
    o << "![stability map](" << rel << ")\n\n";
  }
  // A table of conditions (rows) x methods (columns), a cell's text from `text`.
  auto table = [&](const std::function<std::string(const Cell&)>& text) {
    o << "| condition |";
    for (const Method& m : meths) o << " " << m.name << " |";
    o << "\n|---|";
    for (std::size_t i = 0; i < meths.size(); ++i) o << "---|";
    o << "\n";
    for (std::size_t ci = 0; ci < conds.size(); ++ci) {
      o << "| " << conds[ci].name << " |";
      for (std::size_t mi = 0; mi < meths.size(); ++mi) o << " " << text(cells[ci][mi]) << " |";
      o << "\n";
    }
  };
  o << "## The map\n\nEach cell: right · within errors · warned · error · **silent**, out of "
    << options.seeds << " fits.\n\n";
  table(cell_text);
  o << "\n## Share of fits with at least one warning, and median time per fit\n\n";
  table([](const Cell& cell) -> std::string {
    if (cell.n() == 0) return "n/a";
    return format_percent(static_cast<double>(cell.warned) / std::max(cell.n(), 1)) + ", " +
           format_sig(1e3 * median_of(cell.seconds), 3) + " ms";
  });
  o << "\nTimes are wall-clock per fit on one thread (robust losses include their pilot fit), "
       "with "
    << options.jobs << " fits running at once; they vary with the machine's load.\n\n";
  o << "## Silent failures\n\n";
  bool any = false;
  for (std::size_t ci = 0; ci < conds.size(); ++ci) {
    for (std::size_t mi = 0; mi < meths.size(); ++mi) {
      const Cell& cell = cells[ci][mi];
      if (cell.silent_seeds.empty()) continue;
      any = true;
      o << "- " << conds[ci].name << ", " << meths[mi].name << ": seeds";
      for (std::uint64_t s : cell.silent_seeds) o << " " << s;
      o << " (`anisofit stability --conditions '" << conds[ci].name << "' --methods '"
        << meths[mi].name << "' --seeds " << cell.silent_seeds.back() << " --verbose`)\n";
    }
  }
  if (!any) o << "None.\n";
  if (!alarms.empty()) {
    o << "\n## False alarms on clean fits\n\nThe warnings that test the data, counted on "
         "clean, correctly specified default fits: model T data (a/c 0.1, b/c 0.4, ks 0.8, kd "
         "0.1, psi 0) with 3 % relative noise fitted by T, seeds 1 to "
      << options.alarm_seeds << " a design (`anisofit stability --false-alarms "
      << options.alarm_seeds
      << "`). Each cell: the fits that gave the code. Every test's rate is at most 5 % "
         "(`tests/study_false_alarm_test.cc` asserts it over 100 seeds); a code that cannot "
         "apply to a design (light_scale_differs without fixed lights, sigma_inconsistent "
         "without sigma) is 0 there by construction.\n\n"
      << alarms;
  }
  o << "\n## Conditions\n\n| condition | what | fitted by |\n|---|---|---|\n";
  for (const Condition& c : conds) {
    o << "| " << c.name << " | " << c.what << " | " << member_name(c.fitted) << " |\n";
  }
  o << "\nUnless a condition says otherwise the truth is model T (gauge c = 1, psi 0), the "
       "design 2000 random samples (light and view uniform in solid angle) and the noise 1 % "
       "relative; the file has no sigma.\n\n## Methods\n\n| method | what |\n|---|---|\n";
  for (const Method& m : meths) o << "| " << m.name << " | " << method_words(m) << " |\n";
  o << "\nThe start of `start` is the condition's: a plausible guess 30 % off in the shape, "
       "ks and kd (and 3° off in psi when psi is free), unless the condition gives another. Robust "
       "losses take their scale from the data, as `--loss huber:auto` does (docs/fitting.md): a "
       "fit without a loss first, then fits at 1.345 (Huber) or 2.385 (Cauchy) times the robust "
       "noise level (1.4826 times the median absolute deviation) of the previous fit's "
       "residuals, until the scale settles.\n";
  const std::string text = o.str();
  write_file_atomically(options.doc, [&](std::ostream& out) { out << text; });
}

}  // namespace anisofit::study
