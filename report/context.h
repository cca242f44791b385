// What every part of the comparison report shares: the selection as the report sees it
// (each sample's region, the main rival, the floor of relative residuals), the one order
// in which tables, charts and renders list the candidates, and each candidate's colour and
// stroke. Figures (report/figures.h), renders (report/renders.h), report.json
// (report/report_json.h) and the page (report/page.h) are all made from a Context.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "fit/selection.h"
#include "report/charts.h"
#include "report/report.h"
#include "samples/dataset.h"
#include "samples/regions.h"

namespace anisofit::report {

struct Context {
  const ReportInput& in;
  const Dataset& data;
  const Selection& sel;
  std::vector<Region> region;  // of each sample
  std::array<std::size_t, kNumRegions> region_count{};
  int rival = -1;
  double residual_floor = 0.0;  // intensity units, mean over channels
  std::vector<int> order;       // report_order(sel)

  Context(const ReportInput& input);

  // What the report says about the data before any model: the reader's warnings and fit
  // domain (ReportInput::csv_warnings), then what limited the candidates (Selection::notes).
  std::vector<std::string> data_notes() const;

  // The candidate's label, with " [selected]" or " [main rival]".
  std::string display(int i) const;
  double measured_mean(std::size_t i) const;
};

// The one order of candidates in every table, chart and render of the report: the order of
// the selection (complexity: lambert, takagi-iso, takagi, takagi (psi free), ohira, ...).
std::vector<int> report_order(const Selection& sel);

bool has_lobe(const Candidate& c);
// The fitted model, ready to evaluate (lambert: no lobe, ks = 0).
ModelParams evaluable(const Candidate& c);

struct Style {
  charts::Colour colour;
  charts::Stroke stroke;
  double thickness;
};

// Solid lines are 3 units wide, dashed ones 2 and drawn after them, so that a dashed curve
// lying on a solid one (psi free finding psi = 0) leaves both visible.
Style candidate_style(const Candidate& c, bool selected);

// "R", "G", "B" for three channels, "" for one.
std::string channel_name(int channels, int c);

}  // namespace anisofit::report
