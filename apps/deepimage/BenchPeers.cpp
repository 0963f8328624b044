#include "BenchPeers.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "BenchFormat.h"
#include "deepimage/Error.h"
#include "util/ImageCompare.h"
#include "util/Statistics.h"

extern char** environ;

namespace deepimage::cli {
namespace {

namespace fs = std::filesystem;

// The peers bench knows, one line each, in the order of their rows and table columns.
constexpr std::array kPeerModes{
    PeerMode{"EMBREE static", BackendKind::Embree, PeerRun::BuildOnce,
             "the Embree peer on a static scene (a moving camera, the thesis's benchmark): the "
             "BVH built once before the timed frames (its build is the BVH column, not in T); "
             "T = trace + shade + sort + composite, one ray per pixel collecting every hit, "
             "shaded with the rasterizer's SIMD shading"},
    PeerMode{"EMBREE dynamic", BackendKind::Embree, PeerRun::EveryFrame,
             "the Embree peer on a dynamic scene: T = BVH build + trace + shade + sort + "
             "composite, a BVH built every frame"},
    PeerMode{"GL software", BackendKind::Gl, PeerRun::ChildProcess,
             "the GL backend's GLSL pipeline on Mesa's llvmpipe (software rendering on the CPU, "
             "LIBGL_ALWAYS_SOFTWARE=1, not a GPU) with the view's fastest CPU technique, in a "
             "child process stopped at --gl-peer-limit; T = capture + resolve"},
};

// Embree agrees with the reference to within this per channel (it cannot to the bit).
constexpr float kPeerTolerance = 2.0f / 255.0f;

const char* shadingSuffix(const std::string& shading) {
  return shading.empty() ? "" : " constant";
}

std::string peerLabel(const PeerMode& p, const std::string& shading) {
  return std::string(p.label) + shadingSuffix(shading);
}

// A row's T in the peers table, with its CPU time where measured: "4354.5 (CPU 7901)".
std::string timeCell(const BenchRow& r) {
  char buf[64];
  if (r.cpuMs >= 0)
    std::snprintf(buf, sizeof buf, "%.1f (CPU %.0f)", r.totalMs, r.cpuMs);
  else
    std::snprintf(buf, sizeof buf, "%.1f", r.totalMs);
  return buf;
}

// An Embree peer's row: frames after warm-up, T each frame's capture and resolve. BuildOnce:
// first an untimed capture that builds the BVH (or finds this scene's), reported as buildMs.
BenchRow measureEmbree(const PeerMode& peer, Backend& backend, const PeerView& v,
                       FrameOptions options, const Image& reference) {
  options.readCounts = false;
  options.reuseBvh = peer.run == PeerRun::BuildOnce;
  BenchRow row{v.names.scene, v.names.view, v.names.layout, peer.label};
  Frame frame;
  if (options.reuseBvh) {
    backend.capture(v.scene, v.view, options, frame);
    row.buildMs = frame.embree ? frame.embree->buildMs : 0.0;
  }
  std::vector<double> totals, resolves, cpu;
  std::map<std::string, std::vector<double>> stages;
  for (int i = 0; i < v.repeats.warmup + v.repeats.repeat; ++i) {
    const double cpuStart = processCpuMs();
    backend.capture(v.scene, v.view, options, frame);
    backend.resolve(v.scene.background, options, frame);
    if (i < v.repeats.warmup) continue;
    cpu.push_back(processCpuMs() - cpuStart);
    totals.push_back(frame.captureMs + frame.resolveMs);
    resolves.push_back(frame.resolveMs);
    for (const FrameStage& s : frame.stages)
      if (!s.transfer) stages[s.name].push_back(s.ms);
  }
  row.totalMs = util::median(totals);
  row.resolveMs = util::median(resolves);
  row.captureMs = row.totalMs - row.resolveMs;
  row.cpuMs = util::median(cpu);
  for (const auto& [name, ms] : stages) row.frameStages[name] = util::median(ms);
  row.fragments = frame.lfb.fragments;
  row.peak = frame.resolve.peak;
  row.agreement = util::pixelAgreement(reference, frame.image, kPeerTolerance).withinShare();
  return row;
}

bool isSoftwareGl(const std::string& device) {
  for (const char* name : {"llvmpipe", "softpipe", "swrast", "lavapipe"})
    if (device.find(name) != std::string::npos) return true;
  return false;
}

std::string lastLine(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

// Runs argv with LIBGL_ALWAYS_SOFTWARE=1, its output into log; kills it after limitS seconds.
// Returns its exit status, or -1 when it was killed at the limit (seconds: how long it ran).
int runLimited(const std::vector<std::string>& args, const fs::path& log, double limitS,
               double& seconds) {
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e)
    if (std::string_view(*e).rfind("LIBGL_ALWAYS_SOFTWARE=", 0) != 0) env.emplace_back(*e);
  env.emplace_back("LIBGL_ALWAYS_SOFTWARE=1");
  std::vector<char*> argv, envp;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  for (const std::string& e : env) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&files, 1, 2);
  pid_t pid = 0;
  const auto start = std::chrono::steady_clock::now();
  const int err = posix_spawn(&pid, argv[0], &files, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&files);
  if (err != 0) throw Error("cannot start " + args[0] + " for the GL peer");
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  int status = 0;
  for (;;) {
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (elapsed() > limitS) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      seconds = elapsed();
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  seconds = elapsed();
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

// The GL peer's row: `deepimage bench --backend gl` on this view alone in a child process
// (its own GL context, the scene loaded again), stopped at the time limit.
BenchRow measureGlPeer(const PeerMode& peer, const PeerView& v, const std::string& technique) {
  BenchRow row{v.names.scene, v.names.view, v.names.layout, peer.label};
  row.agreement = 0.0;
  const fs::path dir =
      fs::temp_directory_path() / ("deepimage-gl-peer-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path json = dir / "peer.json", log = dir / "peer.log";
  fs::remove(json);
  std::vector<std::string> args{
      fs::read_symlink("/proc/self/exe").string(),
      "bench",
      "--backend",
      "gl",
      "--scene",
      v.scenePath,
      "--view",
      v.view.name,
      "--size",
      std::to_string(v.frame.width) + "x" + std::to_string(v.frame.height),
      "--layouts",
      v.names.layout,
      "--technique",
      technique,
      "--repeat",
      std::to_string(v.repeats.repeat),
      "--warmup",
      std::to_string(v.repeats.warmup),
      "--json",
      json.string(),
      "-q"};
  if (!v.lfb.maxMemory.empty()) args.insert(args.end(), {"--max-memory", v.lfb.maxMemory});
  const std::pair<const char*, const std::string*> overrides[] = {
      {"--opacity", &v.overrides.opacity},
      {"--color", &v.overrides.color},
      {"--eye", &v.overrides.eye},
      {"--target", &v.overrides.target},
      {"--fov", &v.overrides.fov}};
  for (const auto& [option, value] : overrides)
    if (!value->empty()) args.insert(args.end(), {option, *value});
  double seconds = 0.0;
  const int rc = runLimited(args, log, v.options.glPeerLimitS, seconds);
  char buf[160];
  if (rc < 0) {
    std::snprintf(buf, sizeof buf, "over %g s", v.options.glPeerLimitS);
    row.skipped = true;
    row.note = std::string(buf) + " (" + technique + "; stopped after " +
               std::to_string(int(seconds)) + " s)";
    fs::remove_all(dir);
    return row;
  }
  nlohmann::json j;
  if (std::ifstream in(json); in) j = nlohmann::json::parse(in, nullptr, false);
  const nlohmann::json* found = nullptr;
  if (j.is_object() && j.contains("rows"))
    for (const nlohmann::json& r : j.at("rows"))
      if (r.value("technique", "") == technique) found = &r;
  if (!found) {
    row.skipped = true;
    row.note = "did not run (" + technique + ", exit " + std::to_string(rc) + "): " + lastLine(log);
    fs::remove_all(dir);
    return row;
  }
  const std::string device = j.value("device", "");
  row.totalMs = found->value("total_ms", 0.0);
  row.resolveMs = found->value("resolve_ms", 0.0);
  row.captureMs = found->value("capture_ms", 0.0);
  row.fragments = found->value("fragments", uint64_t(0));
  row.peak = found->value("peak", uint32_t(0));
  row.agreement = found->value("identical_to_cpu", 0.0);
  row.identical = row.agreement;
  row.note = technique + " on " + device + (isSoftwareGl(device) ? "" : " (NOT software)");
  fs::remove_all(dir);
  return row;
}

Backend& peerBackend(const PeerView& v, BackendKind kind) {
  std::unique_ptr<Backend>& b = v.backends[kind];
  if (!b) b = makeBackend(kind);
  return *b;
}

}  // namespace

std::span<const PeerMode> peerModes() {
  return kPeerModes;
}

void PeerOptions::add(CLI::App& cmd) {
  cmd.add_flag("--embree", embree,
               "--table techniques: add the Embree peer's rows, EMBREE static (BVH built once, "
               "apart) and EMBREE dynamic (a BVH every frame): every hit of one ray per pixel "
               "(always in --out reports)");
  cmd.add_flag("--visibility", visibility,
               "Also every view with constant-colour shading on both sides (rows '... "
               "constant'): visibility alone, the rasterizer against the Embree peers");
  cmd.add_flag("--gl-peer", glPeer,
               "Add the GL backend on Mesa's llvmpipe (software rendering) as a peer, running "
               "each view's fastest CPU technique");
  cmd.add_option("--gl-peer-limit", glPeerLimitS,
                 "Seconds the GL peer may take on one view (default 120): past it the view "
                 "reads 'over N s'");
}

void PeerOptions::check(BackendKind measured) const {
  if (!(glPeerLimitS > 0.0)) throw Error("--gl-peer-limit must be a positive number of seconds");
  if (measured != BackendKind::Cpu && (embree || visibility || glPeer))
    throw Error(
        "--embree, --visibility and --gl-peer report the CPU backend beside its peers; leave "
        "out --backend");
}

void measurePeerRows(const PeerView& v, std::vector<BenchRow>& rows) {
  const bool embree = v.options.embree || v.options.visibility || v.report;
  const std::string view = v.names.scene + " " + v.names.view;
  auto embreeRows = [&](const FrameOptions& frame, const Image& reference,
                        const std::string& shading) {
    if (!embree) return;
    for (const PeerMode& peer : kPeerModes) {
      if (peer.backend != BackendKind::Embree) continue;
      v.progress.stage(view + " " + peerLabel(peer, shading));
      BenchRow row = measureEmbree(peer, peerBackend(v, peer.backend), v, frame, reference);
      row.shading = shading;
      rows.push_back(std::move(row));
    }
  };
  embreeRows(v.frame, v.reference, "");
  if (v.options.glPeer) {
    const PeerMode& gl = kPeerModes[2];
    // The CPU's fastest technique the GL backend can run (the registry's check needs no GL).
    std::string technique = "BMA-RBS-L";
    std::vector<const BenchRow*> candidates;
    for (const BenchRow& r : rows)
      if (!r.peer() && r.exact && r.shading.empty() && r.scene == v.names.scene &&
          r.view == v.names.view && r.layout == v.names.layout)
        candidates.push_back(&r);
    std::sort(candidates.begin(), candidates.end(),
              [](const BenchRow* a, const BenchRow* b) { return a->totalMs < b->totalMs; });
    for (const BenchRow* r : candidates) {
      FrameOptions o = v.frame;
      o.resolve.technique = parseTechnique(r->technique);
      try {
        checkBackendOptions(BackendKind::Gl, o);
      } catch (const Error&) {
        continue;
      }
      technique = r->technique;
      break;
    }
    v.progress.stage(view + " " + gl.label + " (" + technique + ", up to " +
                     std::to_string(int(v.options.glPeerLimitS)) + " s)");
    rows.push_back(measureGlPeer(gl, v, technique));
  }
  if (!v.options.visibility) return;
  FrameOptions constant = v.frame;
  constant.shading = Shading::Constant;
  v.progress.stage("capturing " + view + " with constant shading");
  Reference reference;
  for (BenchRow& row : measureSharedCapture(v.cpu, v.scene, v.view, constant, v.techniques,
                                            v.repeats, v.names, reference)) {
    row.shading = "constant";
    rows.push_back(std::move(row));
  }
  embreeRows(constant, reference.image, "constant");
}

std::string columnKey(const BenchRow& r) {
  return r.scene + " " + r.view + (r.layout != "linearized" ? " " + r.layout : "");
}

std::string peersTable(const std::vector<BenchRow>& rows, const std::vector<std::string>& columns,
                       const std::function<const BenchRow*(const std::string& label,
                                                           const std::string& column)>& find) {
  std::ostringstream md;
  char buf[128];
  std::vector<const PeerMode*> described;
  for (const std::string shading : {"", "constant"}) {
    std::vector<const PeerMode*> peers;
    for (const PeerMode& p : kPeerModes)
      if (std::any_of(rows.begin(), rows.end(), [&](const BenchRow& r) {
            return r.peer() && r.technique == p.label && r.shading == shading;
          }))
        peers.push_back(&p);
    if (peers.empty()) continue;
    for (const PeerMode* p : peers)
      if (std::find(described.begin(), described.end(), p) == described.end()) {
        md << "\n" << p->label << ": " << p->description << "\n";
        described.push_back(p);
      }
    if (shading.empty())
      md << "\nPeers: deepimage's fastest exact technique against each peer (peer T / "
            "fastest T: how many times faster deepimage is; in brackets the process's CPU "
            "time, every thread, and its ratio), each side with the views' shading\n";
    else
      md << "\nVisibility only: the same, with constant-colour shading (--shading constant) on "
            "both sides\n";
    md << "\n| view | fastest technique | T |";
    for (const PeerMode* p : peers) {
      const std::string l = peerLabel(*p, shading);
      md << " " << l << " T | " << l << " / fastest |";
      if (p->run == PeerRun::BuildOnce) md << " " << l << " BVH build (once) |";
      md << " " << l
         << (p->run == PeerRun::ChildProcess ? " pixels identical to the CPU |"
                                             : " pixels within 2/255 |");
    }
    md << "\n| --- | --- | ---: |";
    for (const PeerMode* p : peers)
      md << (p->run == PeerRun::BuildOnce ? " ---: | ---: | ---: | ---: |"
                                          : " ---: | ---: | ---: |");
    md << "\n";
    std::vector<std::string> notes;
    for (const std::string& c : columns) {
      const BenchRow* best = nullptr;
      for (const BenchRow& r : rows)
        if (!r.peer() && r.exact && r.shading == shading && columnKey(r) == c &&
            (!best || r.totalMs < best->totalMs))
          best = &r;
      bool anyPeer = false;
      for (const PeerMode* p : peers) anyPeer = anyPeer || find(peerLabel(*p, shading), c);
      if (!best || !anyPeer) continue;
      md << "| " << c << " | " << rowLabel(*best) << " | " << timeCell(*best) << " |";
      for (const PeerMode* p : peers) {
        const BenchRow* e = find(peerLabel(*p, shading), c);
        const bool build = p->run == PeerRun::BuildOnce;
        if (!e) {
          md << (build ? " - | - | - | - |" : " - | - | - |");
          continue;
        }
        if (!e->note.empty()) notes.push_back(peerLabel(*p, shading) + ", " + c + ": " + e->note);
        if (e->skipped) {
          const std::string why = e->note.substr(0, e->note.find(" ("));
          md << " " << why << " | - |" << (build ? " - |" : "") << " - |";
          continue;
        }
        std::snprintf(buf, sizeof buf, " %.2fx", e->totalMs / best->totalMs);
        md << " " << timeCell(*e) << " |" << buf;
        if (e->cpuMs > 0 && best->cpuMs > 0) {
          std::snprintf(buf, sizeof buf, " (CPU %.2fx)", e->cpuMs / best->cpuMs);
          md << buf;
        }
        md << " |";
        if (build) {
          std::snprintf(buf, sizeof buf, " %.1f |", e->buildMs);
          md << buf;
        }
        std::snprintf(buf, sizeof buf, " %.2f%% |", 100.0 * e->agreement);
        md << buf;
      }
      md << "\n";
    }
    if (!notes.empty()) {
      md << "\n";
      for (const std::string& n : notes) md << "- " << n << "\n";
    }
  }
  return md.str();
}

}  // namespace deepimage::cli
