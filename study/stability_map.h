// The outputs of the stability study: the counts of each (condition, method) cell as JSON,
// the map as a chart (SVG) and the doc (Markdown, docs/stability.md).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "io/json_util.h"
#include "report/svg.h"
#include "study/stability.h"
#include "study/stability_conditions.h"
#include "study/stability_verdict.h"

namespace anisofit::study {

// The trials of one condition by one method.
struct Cell {
  std::array<int, kNumOutcomes> counts{};  // by Outcome
  int warned = 0;                          // trials whose fit carried a warning
  std::vector<double> seconds;             // one per trial
  std::vector<std::uint64_t> silent_seeds;
  int n() const {
    int s = 0;
    for (int k : counts) s += k;
    return s;
  }
};

// cells[condition][method], in the order of the conditions and methods run.
using CellGrid = std::vector<std::vector<Cell>>;

// The median of `v` (the upper one of an even count); NaN when empty.
double median_of(std::vector<double> v);

// "right · within errors · warned · error · **silent**" counts, or "n/a" for a cell where
// the method does not apply.
std::string cell_text(const Cell& cell);

Json to_json(const std::vector<Condition>& conds, const std::vector<Method>& meths,
             const CellGrid& cells, int seeds);

// Conditions (rows) x methods (columns); each cell split left to right into the shares of
// the outcomes, coloured by outcome, with the number of silent fits written in it.
svg::Canvas draw_map(const std::vector<Condition>& conds, const std::vector<Method>& meths,
                     const CellGrid& cells, int seeds);

// Writes the doc to options.doc (atomically), linking options.chart when there is one, with
// the false-alarm table `alarms` (Markdown, study/false_alarms.h) when it is not empty.
void write_doc(const StabilityOptions& options, const std::vector<Condition>& conds,
               const std::vector<Method>& meths, const CellGrid& cells,
               const std::string& alarms = {});

}  // namespace anisofit::study
