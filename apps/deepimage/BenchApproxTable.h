#pragma once
// `deepimage bench --table approx`: every approximate OIT technique against the exact resolve
// of the same capture, view by view (issue 21). BenchApproxTable.cpp measures and writes it.
#include <string>
#include <utility>
#include <vector>

#include "SceneOverrides.h"

namespace deepimage::cli {

struct ApproxTableRequest {
  std::vector<std::pair<std::string, std::string>> views;  // scene, view ("" for the first)
  int width = 1920;
  int height = 1080;
  int warmup = 1;
  int repeat = 3;
  int threads = 0;
  std::vector<std::string> techniques;  // approximations; empty: allApproxTechniques()
  std::string json, markdown;
  std::string out;  // a folder: approx.json, approx.md and the plots
  const SceneOverrides* overrides = nullptr;
  bool quiet = false;
};

int runApproxTable(const ApproxTableRequest& request);

}  // namespace deepimage::cli
