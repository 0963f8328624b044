#pragma once
// deepimage bench's formatting side: the Markdown tables and the JSON of what BenchMeasure
// measured. Nothing here runs a backend.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "BenchMeasure.h"
#include "BenchResults.h"

namespace deepimage::cli {

// A row's (or an LFB column's) name in the tables: the technique (or view), and where the GL
// resolve ran when not in the thesis's fragment pass.
std::string rowLabel(const std::string& name, const std::string& glResolve);
std::string rowLabel(const BenchRow& r);

// Tables 5.2 (times), the peers against the fastest technique, and 5.3 (speedups over BASE-IS).
std::string markdownTables(const std::vector<BenchRow>& rows);
// Table 3.1: the LFB stages and memory, one column a layout.
std::string lfbTable(const std::vector<LfbColumn>& columns);
// Fig 3.12: ns per list against n for each sort kernel.
std::string sortSweepTable(const std::vector<SortSweepPoint>& points);
// The --out report's heading and its figure links.
std::string reportHeader(const BenchSetup& setup);
std::string figureLinks();
// Everything, as bench.json: the setup, rows, LFB columns and points, histograms, sort sweep.
nlohmann::json benchJson(const BenchSetup& setup, const BenchResults& results);

}  // namespace deepimage::cli
