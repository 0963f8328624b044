#include "ViewerPanel.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <vector>

namespace deepimage::viewer {
namespace {

constexpr size_t kHistory = 120;

// A combo over names; returns whether the choice changed.
bool combo(const char* label, std::string& value, const std::vector<std::string>& names) {
  bool changed = false;
  if (ImGui::BeginCombo(label, value.c_str())) {
    for (const std::string& n : names) {
      const bool selected = n == value;
      if (ImGui::Selectable(n.c_str(), selected) && !selected) {
        value = n;
        changed = true;
      }
      if (selected) ImGui::SetItemDefaultFocus();
    }
    ImGui::EndCombo();
  }
  return changed;
}

void plot(const char* label, const std::deque<float>& values) {
  std::vector<float> v(values.begin(), values.end());
  const float top = v.empty() ? 1.0f : *std::max_element(v.begin(), v.end());
  const std::string overlay = v.empty() ? "" : std::to_string(int(v.back() + 0.5f)) + " ms";
  ImGui::PlotLines(label, v.data(), int(v.size()), 0, overlay.c_str(), 0.0f, top * 1.1f + 1e-3f,
                   ImVec2(ImGui::GetContentRegionAvail().x - 64.0f, 40.0f));
}

std::string bytes(uint64_t b) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f MiB", double(b) / (1024.0 * 1024.0));
  return text;
}

void settings(PanelState& p) {
  ViewerSettings& s = p.settings;
  std::string backend = s.backend == BackendKind::Gl ? "gl" : "cpu";
  if (combo("backend", backend, {"cpu", "gl"}))
    s.backend = backend == "gl" ? BackendKind::Gl : BackendKind::Cpu;
  combo("LFB layout", s.layout, layoutNames());
  combo("technique", s.technique, techniqueNames());
  ImGui::Checkbox("PRESORT", &s.presort);
  int maxFrags = int(s.maxFrags);
  if (ImGui::InputInt("MAX_FRAGS (0: all)", &maxFrags))
    s.maxFrags = uint32_t(std::clamp(maxFrags, 0, 1 << 24));
  combo("shading", s.shading, shadingNames());
  combo("composite", s.composite, compositeNames());
  if (s.backend == BackendKind::Cpu) {
    int threads = s.threads;
    if (ImGui::InputInt("threads (0: all)", &threads)) s.threads = std::clamp(threads, 0, 1024);
  }
  ImGui::Checkbox("depth-complexity overlay", &s.overlay);
  if (s.overlay) {
    int scale = int(s.overlayScale);
    if (ImGui::InputInt("overlay scale (0: peak)", &scale))
      s.overlayScale = uint32_t(std::clamp(scale, 0, 1 << 24));
  }
  ImGui::Checkbox("continuous", &p.continuous);
}

void frameStats(const PanelState& p, const FrameResult& r) {
  if (!r.error.empty()) {
    ImGui::TextColored(ImVec4(1, 0.35f, 0.3f, 1), "not rendered: %s", r.error.c_str());
    return;
  }
  ImGui::TextWrapped("%s", r.describe.c_str());
  if (!r.device.empty()) ImGui::TextWrapped("%s", r.device.c_str());
  ImGui::Text("%dx%d  frame %.1f ms  (%.1f frames/s shown)", r.request.width, r.request.height,
              r.frameMs, p.shownFps);
  ImGui::Text("fragments %llu  peak depth complexity %u",
              static_cast<unsigned long long>(r.frame.lfb.fragments), r.peakDepth);
  if (r.frame.lfb.droppedFragments > 0)
    ImGui::Text("MAX_FRAGS/layers dropped %llu fragments",
                static_cast<unsigned long long>(r.frame.lfb.droppedFragments));
  plot("capture", p.captureMs);
  plot("resolve", p.resolveMs);
  if (ImGui::BeginTable("stages", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingFixedFit)) {
    for (const auto& [name, ms] : r.stages) {
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(name.c_str());
      ImGui::TableNextColumn();
      ImGui::Text("%9.2f ms", ms);
    }
    ImGui::EndTable();
  }
  if (!r.frame.lfb.memory.empty() &&
      ImGui::BeginTable("memory", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingFixedFit)) {
    for (const MemoryPart& m : r.frame.lfb.memory) {
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(m.part.c_str());
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(bytes(m.bytes).c_str());
    }
    ImGui::TableNextColumn();
    ImGui::TextUnformatted("LFB total");
    ImGui::TableNextColumn();
    ImGui::TextUnformatted(bytes(r.frame.lfb.memoryBytes()).c_str());
    ImGui::EndTable();
  }
}

}  // namespace

void recordFrame(PanelState& p, const FrameResult& r) {
  if (!r.error.empty()) return;
  p.captureMs.push_back(float(r.frame.captureMs));
  p.resolveMs.push_back(float(r.frame.resolveMs));
  while (p.captureMs.size() > kHistory) p.captureMs.pop_front();
  while (p.resolveMs.size() > kHistory) p.resolveMs.pop_front();
}

PanelActions drawPanel(PanelState& p, CameraRig& rig, const FrameResult* last,
                       const FrameWorker& worker, const std::string& title) {
  PanelActions a;
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
  // As tall as its content, up to the window's height (then it scrolls).
  ImGui::SetNextWindowSizeConstraints(ImVec2(360, 0),
                                      ImVec2(360, ImGui::GetIO().DisplaySize.y - 16.0f));
  ImGui::SetNextWindowBgAlpha(0.8f);
  ImGui::Begin(title.c_str(), nullptr, ImGuiWindowFlags_AlwaysAutoResize);
  ImGui::PushItemWidth(ImGui::GetFontSize() * 9.0f);  // room for the labels
  if (worker.busy())
    ImGui::TextColored(ImVec4(1, 0.8f, 0.2f, 1), "frame in flight: %.1f s (capture %d%%)",
                       worker.inFlightMs() / 1000.0, int(worker.captureProgress() * 100.0f));
  else
    ImGui::TextDisabled("idle");
  if (ImGui::CollapsingHeader("settings", ImGuiTreeNodeFlags_DefaultOpen)) settings(p);
  if (ImGui::CollapsingHeader("camera", ImGuiTreeNodeFlags_DefaultOpen)) {
    int mode = rig.mode == CameraMode::Fly ? 0 : 1;
    ImGui::RadioButton("fly", &mode, 0);
    ImGui::SameLine();
    ImGui::RadioButton("orbit", &mode, 1);
    rig.mode = mode == 0 ? CameraMode::Fly : CameraMode::Orbit;
    ImGui::SameLine();
    a.resetCamera = ImGui::Button("reset (R)");
    const Camera& c = rig.camera();
    ImGui::Text("eye %.3g %.3g %.3g", c.eye.x, c.eye.y, c.eye.z);
    ImGui::TextDisabled("WASD, Q/E, drag to turn, wheel, Tab: fly/orbit");
  }
  if (last && ImGui::CollapsingHeader("frame", ImGuiTreeNodeFlags_DefaultOpen))
    frameStats(p, *last);
  if (ImGui::CollapsingHeader("save", ImGuiTreeNodeFlags_DefaultOpen)) {
    ImGui::InputText("file base", &p.saveBase);
    a.saveImagePng = ImGui::Button("image .png");
    ImGui::SameLine();
    a.saveImageExr = ImGui::Button("image .exr");
    ImGui::SameLine();
    a.saveDeep = ImGui::Button("deep .exr");
    ImGui::SameLine();
    a.saveView = ImGui::Button("view .json");
    if (!p.message.empty()) ImGui::TextWrapped("%s", p.message.c_str());
  }
  ImGui::PopItemWidth();
  ImGui::End();
  return a;
}

}  // namespace deepimage::viewer
