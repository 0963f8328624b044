// Parsing and describing the approximate techniques: names, memory, passes.
#include <algorithm>
#include <cctype>
#include <charconv>

#include "approx/ApproxMethods.h"
#include "deepimage/Error.h"

namespace deepimage {
namespace {

std::string upper(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return char(std::toupper(c)); });
  return s;
}

const char* weightName(WboitWeight w) {
  switch (w) {
    case WboitWeight::Eq7: return "eq7";
    case WboitWeight::Eq8: return "eq8";
    case WboitWeight::Eq9: return "eq9";
    case WboitWeight::Eq10: return "eq10";
  }
  return "?";
}

std::string methodName(const std::string& s) {
  return s.substr(0, s.find(':'));
}

}  // namespace

std::string ApproxTechnique::name() const {
  switch (method) {
    case ApproxMethod::Wboit: return std::string("WBOIT:weight=") + weightName(weight);
    case ApproxMethod::Mlab: return "MLAB:k=" + std::to_string(k);
    case ApproxMethod::KBuffer: return "KBUFFER:k=" + std::to_string(k);
    case ApproxMethod::Adaptive: return "AT:nodes=" + std::to_string(k);
    case ApproxMethod::Moments:
      return (trigonometric ? "MBOIT:trig=" : "MBOIT:moments=") + std::to_string(k);
  }
  return "?";
}

uint32_t ApproxTechnique::memoryPerPixel() const {
  switch (method) {
    case ApproxMethod::Wboit: return 8 + 1;  // RGBA16F accumulation, R8 revealage
    case ApproxMethod::Mlab: return 8 * k;   // per layer RGBA8 (colour, transmittance), R32F
    case ApproxMethod::KBuffer:
      return 8 * k + 8;  // k 8-byte fragments, an RGBA16F tail
    // Per node R32F depth and transmittance; RGBA16F colour in pass two.
    case ApproxMethod::Adaptive: return 8 * k + 8;
    // R32F b0, an R32F per real moment (2 per trigonometric one), RGBA16F colour.
    case ApproxMethod::Moments: return 4 + 4 * (trigonometric ? 2 * k : k) + 8;
  }
  return 0;
}

uint32_t ApproxTechnique::geometryPasses() const {
  return method == ApproxMethod::Adaptive || method == ApproxMethod::Moments ? 2 : 1;
}

bool ApproxTechnique::orderDependent() const {
  return method != ApproxMethod::Wboit && method != ApproxMethod::Moments;
}

bool isApproxTechnique(const std::string& text) {
  const std::string m = methodName(upper(text));
  return m == "WBOIT" || m == "MLAB" || m == "KBUFFER" || m == "AT" || m == "MBOIT";
}

ApproxTechnique parseApproxTechnique(const std::string& text) {
  const std::string s = upper(text);
  const std::string m = methodName(s);
  ApproxTechnique t;
  std::string key;  // the one parameter each method takes, as written in messages
  if (m == "WBOIT") {
    t.method = ApproxMethod::Wboit;
    key = "weight";
  } else if (m == "MBOIT") {
    t.method = ApproxMethod::Moments;
    key = "moments";
  } else if (m == "MLAB" || m == "KBUFFER" || m == "AT") {
    t.method = m == "MLAB" ? ApproxMethod::Mlab
               : m == "AT" ? ApproxMethod::Adaptive
                           : ApproxMethod::KBuffer;
    t.k = m == "AT" ? 8 : 4;
    key = m == "AT" ? "nodes" : "k";
  } else {
    throw Error("unknown approximate technique '" + text +
                "' (WBOIT:weight=eq7|eq8|eq9|eq10, MLAB:k=N, KBUFFER:k=N, AT:nodes=N or "
                "MBOIT:moments=4|6|8 or MBOIT:trig=2|3|4)");
  }
  size_t pos = m.size();
  while (pos < s.size()) {
    const size_t end = std::min(s.find(',', pos + 1), s.size());
    const std::string part = s.substr(pos + 1, end - pos - 1);
    pos = end;
    const size_t eq = part.find('=');
    const std::string name = part.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : part.substr(eq + 1);
    const std::string what = "technique '" + text + "': ";
    if (t.method == ApproxMethod::Moments && name == "TRIG" && !value.empty()) {
      if (value != "2" && value != "3" && value != "4")
        throw Error(what + "trig (trigonometric moments) must be 2, 3 or 4");
      t.trigonometric = true;
      t.k = uint32_t(value[0] - '0');
      continue;
    }
    if (name != upper(key) || value.empty())
      throw Error(what + "expected " + m + ":" + key + "=<value>, got '" + part + "'");
    if (t.method == ApproxMethod::Wboit) {
      const WboitWeight all[] = {WboitWeight::Eq7, WboitWeight::Eq8, WboitWeight::Eq9,
                                 WboitWeight::Eq10};
      const auto it = std::find_if(std::begin(all), std::end(all),
                                   [&](WboitWeight w) { return upper(weightName(w)) == value; });
      if (it == std::end(all)) throw Error(what + "weight must be eq7, eq8, eq9 or eq10");
      t.weight = *it;
      continue;
    }
    if (t.method == ApproxMethod::Moments) {
      if (value != "4" && value != "6" && value != "8")
        throw Error(what + "moments (power moments) must be 4, 6 or 8");
      t.trigonometric = false;
      t.k = uint32_t(value[0] - '0');
      continue;
    }
    uint32_t k = 0;
    const auto [ptr, ec] = std::from_chars(value.data(), value.data() + value.size(), k);
    if (ec != std::errc() || ptr != value.data() + value.size() || k < 1 || k > approx::kMaxK)
      throw Error(what + key + " must be a whole number from 1 to " +
                  std::to_string(approx::kMaxK));
    t.k = k;
  }
  return t;
}

std::vector<ApproxTechnique> allApproxTechniques() {
  std::vector<ApproxTechnique> all;
  for (const char* name :
       {"WBOIT:weight=eq7", "WBOIT:weight=eq8", "WBOIT:weight=eq9", "WBOIT:weight=eq10", "MLAB:k=4",
        "MLAB:k=8", "KBUFFER:k=4", "KBUFFER:k=8", "KBUFFER:k=16", "AT:nodes=4", "AT:nodes=8",
        "AT:nodes=16", "MBOIT:moments=4", "MBOIT:moments=6", "MBOIT:moments=8", "MBOIT:trig=2",
        "MBOIT:trig=3", "MBOIT:trig=4"})
    all.push_back(parseApproxTechnique(name));
  return all;
}

glm::vec4 resolveApproxPixel(const ApproxTechnique& t, std::span<const Fragment> arrival,
                             glm::vec4 background) {
  switch (t.method) {
    case ApproxMethod::Wboit: return approx::resolveWboit(t, arrival, background);
    case ApproxMethod::Mlab: return approx::resolveMlab(t.k, arrival, background);
    case ApproxMethod::KBuffer: return approx::resolveKBuffer(t.k, arrival, background);
    case ApproxMethod::Adaptive: return approx::resolveAdaptive(t.k, arrival, background);
    case ApproxMethod::Moments: return approx::resolveMoments(t, arrival, background);
  }
  return background;
}

}  // namespace deepimage
