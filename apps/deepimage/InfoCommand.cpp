// deepimage info: what a deep OpenEXR file holds: size and windows, samples, depth complexity,
// channels, state and compression, and a geometry capture's normals and camera. Only the sample
// counts are read, so a file of any size answers in memory that does not grow with its samples.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>

#include "Commands.h"
#include "Progress.h"
#include "deepimage/DeepExr.h"

namespace deepimage::cli {
namespace {

std::string vec3(glm::vec3 v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%g, %g, %g)", double(v.x), double(v.y), double(v.z));
  return buf;
}

// A matrix as OpenEXR stores it (row vectors): its four rows.
void printMatrix(const char* name, const glm::mat4& m) {
  std::printf("%s:", name);
  for (int r = 0; r < 4; ++r)
    std::printf(" [%g %g %g %g]", double(m[r][0]), double(m[r][1]), double(m[r][2]),
                double(m[r][3]));
  std::printf("\n");
}

struct InfoOptions {
  std::string path;
  bool quiet = false;
};

// A multi-part file (a `deepimage mipmap`'s levels): one line per part, its counts only.
void listParts(const InfoOptions& o, const DeepReadReport& first) {
  const bool levels = first.mipmapLevel.has_value();
  std::printf("%s: %d (%s)\n", levels ? "levels" : "parts", first.parts,
              levels ? ("mipmap " + first.mipmapMethod + ", one part each").c_str()
                     : "only part 0 is described above");
  for (int i = 0; i < first.parts; ++i) {
    DeepReadReport r;
    DeepReadOptions read;
    read.part = i;
    uint32_t peak = 0;
    readDeepExrCounts(
        o.path,
        [&](int, std::span<const uint32_t> row) {
          for (uint32_t n : row) peak = std::max(peak, n);
        },
        &r, read);
    std::printf("  %s %d \"%s\": %dx%d, %llu samples, peak %u, normals %s, camera %s\n",
                levels ? "level" : "part", r.mipmapLevel.value_or(i), r.partName.c_str(),
                r.dataWindow.width(), r.dataWindow.height(),
                static_cast<unsigned long long>(r.samples), peak, r.normals ? "yes" : "no",
                r.camera ? "yes" : "no");
  }
}

int runInfo(const InfoOptions& o) {
  DeepReadReport report;
  uint64_t covered = 0;
  uint32_t peak = 0;
  Progress progress(!o.quiet);
  progress.stage("reading the sample counts of " + o.path);
  DeepReadOptions read;
  read.progress = [&progress](double f) { progress.fraction(f); };
  readDeepExrCounts(
      o.path,
      [&](int, std::span<const uint32_t> row) {
        for (uint32_t n : row) {
          covered += n > 0;
          peak = std::max(peak, n);
        }
      },
      &report, read);
  progress.done();
  const uint64_t total = report.samples;
  const double pixels = double(report.dataWindow.width64()) * double(report.dataWindow.height64());
  std::printf("%s: deep %s OpenEXR, %dx%d\n", o.path.c_str(), report.tiled ? "tiled" : "scanline",
              report.dataWindow.width(), report.dataWindow.height());
  std::printf("data window: %s\n", describe(report.dataWindow).c_str());
  std::printf("display window: %s\n", describe(report.displayWindow).c_str());
  std::printf("samples: %llu\n", static_cast<unsigned long long>(total));
  std::printf("depth complexity: peak %u, mean %.2f over %llu covered pixels (%.2f over all)\n",
              peak, covered ? double(total) / double(covered) : 0.0,
              static_cast<unsigned long long>(covered), pixels > 0 ? double(total) / pixels : 0.0);
  std::string channels;
  for (const std::string& c : report.channels) channels += (channels.empty() ? "" : ", ") + c;
  std::printf("channels: %s\n", channels.c_str());
  std::printf("deepImageState: %s\n", report.deepImageState.c_str());
  std::printf("compression: %s\n", report.compression.c_str());
  std::printf("normals: %s\n", report.normals ? "N.X, N.Y, N.Z (world space)" : "none");
  if (report.camera) {
    const Camera& c = *report.camera;
    const bool ortho = c.projection == Projection::Orthographic;
    std::printf("capture camera: %s, eye %s, target %s, up %s, %s %g, near %g, far %g\n",
                ortho ? "orthographic" : "perspective", vec3(c.eye).c_str(), vec3(c.target).c_str(),
                vec3(c.up).c_str(), ortho ? "height" : "fov",
                double(ortho ? c.orthoHeight : c.fovYDegrees), double(c.nearPlane),
                double(c.farPlane));
  } else {
    std::printf("capture camera: none\n");
  }
  if (report.worldToCamera) printMatrix("worldToCamera", *report.worldToCamera);
  if (report.worldToNdc) printMatrix("worldToNDC", *report.worldToNdc);
  if (report.parts > 1) listParts(o, report);
  for (const std::string& note : report.notes) std::printf("note: %s\n", note.c_str());
  return 0;
}

}  // namespace

CommandRun addInfoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "Describe a deep OpenEXR file");
  auto o = std::make_shared<InfoOptions>();
  cmd->add_option("file", o->path, "A deep OpenEXR file (scanline or tiled)")->required();
  cmd->add_flag("-q,--quiet", o->quiet, "No progress line");
  return [o] { return runInfo(*o); };
}

}  // namespace deepimage::cli
