#include "BenchFormat.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "BenchPeers.h"
#include "Report.h"
#include "util/Statistics.h"

namespace deepimage::cli {

// A row's (or an LFB column's) name in the tables: the technique (or view), and where the GL
// resolve ran when not in the thesis's fragment pass.
std::string rowLabel(const std::string& name, const std::string& glResolve) {
  return glResolve == "compute" ? name + " (compute)" : name;
}
std::string rowLabel(const BenchRow& r) {
  return rowLabel(r.technique, r.glResolve) + (r.shading.empty() ? "" : " " + r.shading);
}

std::string markdownTables(const std::vector<BenchRow>& rows) {
  std::vector<std::string> columns, techniques;
  for (const BenchRow& r : rows) {
    const std::string c = columnKey(r);
    if (std::find(columns.begin(), columns.end(), c) == columns.end()) columns.push_back(c);
    if (std::find(techniques.begin(), techniques.end(), rowLabel(r)) == techniques.end())
      techniques.push_back(rowLabel(r));
  }
  auto find = [&](const std::string& t, const std::string& c) -> const BenchRow* {
    for (const BenchRow& r : rows)
      if (rowLabel(r) == t && columnKey(r) == c) return &r;
    return nullptr;
  };
  std::ostringstream md;
  char buf[64];
  md << "Times in ms (medians), T = total (capture + resolve), R = resolve\n\n| technique |";
  for (const auto& c : columns) md << " " << c << " T | " << c << " R |";
  md << "\n| --- |";
  for (size_t i = 0; i < columns.size(); ++i) md << " ---: | ---: |";
  md << "\n";
  for (const auto& t : techniques) {
    md << "| " << t << " |";
    for (const auto& c : columns) {
      const BenchRow* r = find(t, c);
      if (!r || r->skipped) {
        md << (r ? " skipped | - |" : " - | - |");
        continue;
      }
      std::snprintf(buf, sizeof buf, " %.1f | %.1f |", r->totalMs, r->resolveMs);
      md << buf << (r->exact ? "" : " (NOT EXACT)");
    }
    md << "\n";
  }
  md << peersTable(rows, columns, find);
  if (std::none_of(rows.begin(), rows.end(),
                   [](const BenchRow& r) { return r.technique == "BASE-IS"; }))
    return md.str();
  md << "\nSpeedup over BASE-IS (Table 5.3 style), T / R\n\n| technique |";
  for (const auto& c : columns) md << " " << c << " |";
  md << " mean T | mean R |\n| --- |";
  for (size_t i = 0; i < columns.size() + 2; ++i) md << " ---: |";
  md << "\n";
  for (const auto& t : techniques) {
    md << "| " << t << " |";
    double sumT = 0, sumR = 0;
    int n = 0;
    for (const auto& c : columns) {
      const BenchRow* r = find(t, c);
      // Against BASE-IS in the same GL resolve stage and shading.
      BenchRow base = r ? *r : BenchRow{};
      base.technique = "BASE-IS";
      const BenchRow* b = r && !r->skipped ? find(rowLabel(base), c) : nullptr;
      if (!r || !b) {
        md << " - |";
        continue;
      }
      const double st = b->totalMs / r->totalMs, sr = b->resolveMs / r->resolveMs;
      sumT += st, sumR += sr, ++n;
      std::snprintf(buf, sizeof buf, " %.2f / %.2f |", st, sr);
      md << buf;
    }
    std::snprintf(buf, sizeof buf, " %.2f | %.2f |\n", n ? sumT / n : 0.0, n ? sumR / n : 0.0);
    md << buf;
  }
  return md.str();
}

std::string lfbTable(const std::vector<LfbColumn>& columns) {
  std::vector<std::string> stages, parts;
  for (const LfbColumn& c : columns) {
    for (const ColumnStage& s : c.stages)
      if (std::find(stages.begin(), stages.end(), s.label) == stages.end())
        stages.push_back(s.label);
  }
  // The order of the algorithm, whichever layout came first.
  static const std::vector<std::string> kOrder = {"short-allocation renders",
                                                  "zero tables",
                                                  "allocate tables",
                                                  "geometry",
                                                  "count render",
                                                  "prefix sums",
                                                  "block max + prefix scan",
                                                  "allocate",
                                                  "main render",
                                                  "count summary",
                                                  "resolve (BMA-RBS-L)",
                                                  "resolve: count summary",
                                                  "resolve: presort offsets",
                                                  "resolve: presort templates",
                                                  "resolve: stencil masks",
                                                  "resolve: interval lists",
                                                  "resolve: sort + composite"};
  auto rank = [](const std::string& s) {
    const auto it = std::find(kOrder.begin(), kOrder.end(), s);
    return it == kOrder.end() ? kOrder.size() : size_t(it - kOrder.begin());
  };
  std::stable_sort(stages.begin(), stages.end(),
                   [&](const std::string& a, const std::string& b) { return rank(a) < rank(b); });
  for (const LfbColumn& c : columns) {
    for (const MemoryPart& m : c.memory)
      if (std::find(parts.begin(), parts.end(), m.part) == parts.end()) parts.push_back(m.part);
  }
  std::ostringstream md;
  char buf[64];
  md << "LFB stages in ms (medians; capture, then one resolve) and memory in MiB (Table 3.1 "
        "style)\n\n| stage |";
  for (const LfbColumn& c : columns) md << " " << c.label << " |";
  md << "\n| --- |";
  for (size_t i = 0; i < columns.size(); ++i) md << " ---: |";
  md << "\n";
  auto row = [&](const std::string& name, auto value) {
    md << "| " << name << " |";
    for (const LfbColumn& c : columns) md << " " << value(c) << " |";
    md << "\n";
  };
  for (const std::string& s : stages)
    row(s, [&](const LfbColumn& c) -> std::string {
      const ColumnStage* stage = c.find(s);
      if (!stage) return "-";
      std::snprintf(buf, sizeof buf, "%.2f", util::median(stage->ms));
      return buf;
    });
  row("**total**", [&](const LfbColumn& c) {
    double t = 0;
    for (const ColumnStage& s : c.stages) t += util::median(s.ms);
    std::snprintf(buf, sizeof buf, "**%.1f**", t);
    return std::string(buf);
  });
  for (const std::string& p : parts)
    row("memory: " + p, [&](const LfbColumn& c) -> std::string {
      for (const MemoryPart& m : c.memory)
        if (m.part == p) {
          std::snprintf(buf, sizeof buf, "%.1f", double(m.bytes) / double(1 << 20));
          return buf;
        }
      return "-";
    });
  row("**memory total**", [&](const LfbColumn& c) {
    uint64_t t = 0;
    for (const MemoryPart& m : c.memory) t += m.bytes;
    std::snprintf(buf, sizeof buf, "**%.1f**", double(t) / double(1 << 20));
    return std::string(buf);
  });
  row("fragments", [&](const LfbColumn& c) { return withCommas(c.fragments); });
  return md.str();
}

std::string sortSweepTable(const std::vector<SortSweepPoint>& points) {
  std::vector<std::string> kernels;
  std::vector<int> sizes;
  for (const SortSweepPoint& p : points) {
    if (std::find(kernels.begin(), kernels.end(), p.kernel) == kernels.end())
      kernels.push_back(p.kernel);
    if (std::find(sizes.begin(), sizes.end(), p.n) == sizes.end()) sizes.push_back(p.n);
  }
  std::ostringstream md;
  char buf[64];
  md << "Sort kernels against depth complexity (Fig 3.12): ns per list of n random fragment "
        "keys (medians)\n\n| kernel |";
  for (int n : sizes) md << " " << n << " |";
  md << "\n| --- |";
  for (size_t i = 0; i < sizes.size(); ++i) md << " ---: |";
  md << "\n";
  for (const std::string& k : kernels) {
    md << "| " << k << " |";
    for (int n : sizes)
      for (const SortSweepPoint& p : points)
        if (p.kernel == k && p.n == n) {
          std::snprintf(buf, sizeof buf, " %.0f |", p.nsPerList);
          md << buf;
        }
    md << "\n";
  }
  return md.str();
}

std::string reportHeader(const BenchSetup& s) {
  std::ostringstream md;
  md << "# deepimage bench report\n\n"
     << s.width << "x" << s.height << ", " << s.threads << " threads, " << s.warmup << " warm-up + "
     << s.repeat << " timed runs per measurement; medians.\n\n";
  return md.str();
}

std::string figureLinks() {
  return "\n![techniques](techniques.png)\n\n![LFB time against fragments](lfb-time-vs-"
         "fragments.png)\n\n![sort kernels](sort-kernels.png)\n\n![depth-complexity "
         "histograms](depth-histograms.png)\n";
}

nlohmann::json benchJson(const BenchSetup& s, const BenchResults& results) {
  nlohmann::json j;
  j["width"] = s.width;
  j["height"] = s.height;
  j["backend"] = s.backend;
  if (s.backend == "gl")
    j["device"] = s.device;
  else
    j["threads"] = s.threads;
  j["repeat"] = s.repeat;
  j["warmup"] = s.warmup;
  for (const BenchRow& r : results.rows) {
    nlohmann::json jr{{"scene", r.scene},
                      {"view", r.view},
                      {"lfb", r.layout},
                      {"technique", r.technique},
                      {"capture_ms", r.captureMs},
                      {"resolve_ms", r.resolveMs},
                      {"total_ms", r.totalMs},
                      {"fragments", r.fragments},
                      {"peak", r.peak},
                      {"exact", r.exact},
                      {"presort_share", r.presortShare}};
    if (r.agreement >= 0.0) {
      jr.erase("exact");
      if (r.identical < 0) jr["agreement_within_2_255"] = r.agreement;
    }
    if (!r.shading.empty()) jr["shading"] = r.shading;
    if (r.cpuMs >= 0) jr["cpu_ms"] = r.cpuMs;
    for (const auto& [stage, ms] : r.frameStages) jr["stages_ms"][stage] = ms;
    if (r.buildMs >= 0) jr["bvh_build_ms"] = r.buildMs;
    if (r.skipped) jr["skipped"] = true;
    if (!r.note.empty()) jr["note"] = r.note;
    for (const auto& [stage, ms] : r.resolveStages) jr["resolve_stages_ms"][stage] = ms;
    if (r.identical >= 0) jr["identical_to_cpu"] = r.identical;
    if (!r.glResolve.empty()) jr["gl_resolve"] = r.glResolve;
    j["rows"].push_back(jr);
  }
  for (const LfbColumn& c : results.lfbColumns) {
    nlohmann::json jc{{"label", c.label},
                      {"scene", c.scene},
                      {"view", c.view},
                      {"lfb", c.layout},
                      {"fragments", c.fragments}};
    for (const ColumnStage& stage : c.stages) jc["stages_ms"][stage.label] = util::median(stage.ms);
    for (const MemoryPart& m : c.memory) jc["memory_bytes"][m.part] = m.bytes;
    j["lfb_columns"].push_back(jc);
  }
  for (const LfbColumn& c : results.lfbColumns) {
    // Fig 3.11's points: capture is every stage but the resolve.
    double capture = 0, resolve = 0;
    for (const ColumnStage& stage : c.stages)
      (stage.phase == StagePhase::Resolve ? resolve : capture) += util::median(stage.ms);
    j["lfb_points"].push_back({{"scene", c.scene},
                               {"view", c.view},
                               {"lfb", c.layout},
                               {"fragments", c.fragments},
                               {"capture_ms", capture},
                               {"resolve_ms", resolve}});
  }
  for (const Histogram& h : results.histograms)
    j["histograms"].push_back({{"scene", h.scene}, {"view", h.view}, {"pixels", h.pixels}});
  for (const SortSweepPoint& p : results.sortSweep)
    j["sort_sweep"].push_back({{"kernel", p.kernel}, {"n", p.n}, {"ns_per_list", p.nsPerList}});
  return j;
}

}  // namespace deepimage::cli
