#pragma once
// `deepimage bench --table dof`: each depth-of-field method timed on each view's one deep image,
// and its distance (PSNR, SSIM) from the ray-traced reference (thesis Table 8.1, and the
// quality the thesis shows only as pictures).
#include <string>
#include <utility>
#include <vector>

#include "BenchMeasure.h"

namespace deepimage::cli {

struct DofBenchOptions {
  std::vector<std::pair<std::string, std::string>> views;  // scene, view ("": the first)
  int width = 0;
  int height = 0;
  int threads = 0;
  int spp = 64;  // the reference's lens samples a pixel
  Repeats repeats;
  std::string json;
  std::string markdown;
  bool quiet = false;
};

int runDofBench(const DofBenchOptions& options);

}  // namespace deepimage::cli
