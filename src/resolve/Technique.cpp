#include "deepimage/Technique.h"

#include <algorithm>
#include <cctype>

#include "deepimage/Error.h"

namespace deepimage {

std::string Technique::name() const {
  std::string n;
  if (sort == SortKind::Std) {
    n = "REFERENCE";
  } else if (sort == SortKind::Vq) {
    n = "BASE-VQ";
  } else if (sort == SortKind::RegisterBlockGlobal) {
    n = "RBS-G";  // sorts in LFB memory, so there is no local array for BMA to size
  } else {
    n = allocation == Allocation::Base ? "BASE-" : "BMA-";
    n += sort == SortKind::Insertion ? "IS" : sort == SortKind::InsertionMerge ? "IMS" : "RBS-L";
  }
  return presort ? n + "+PRESORT" : n;
}

Technique parseTechnique(const std::string& text) {
  std::string s = text;
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return char(std::toupper(c)); });
  Technique t;
  for (const char* suffix : {"+PRESORT", "-PRESORT"}) {
    const std::string suf(suffix);
    if (s.size() > suf.size() && s.compare(s.size() - suf.size(), suf.size(), suf) == 0) {
      t.presort = true;
      s.resize(s.size() - suf.size());
    }
  }
  struct Entry {
    const char* name;
    Allocation allocation;
    SortKind sort;
  };
  static constexpr Entry kEntries[] = {
      {"BASE-IS", Allocation::Base, SortKind::Insertion},
      {"BASE-IMS", Allocation::Base, SortKind::InsertionMerge},
      {"BASE-RBS-L", Allocation::Base, SortKind::RegisterBlockLocal},
      {"RBS-G", Allocation::Base, SortKind::RegisterBlockGlobal},
      {"BMA-IS", Allocation::Bma, SortKind::Insertion},
      {"BMA-IMS", Allocation::Bma, SortKind::InsertionMerge},
      {"BMA-RBS-L", Allocation::Bma, SortKind::RegisterBlockLocal},
      {"REFERENCE", Allocation::Base, SortKind::Std},
      {"BASE-VQ", Allocation::Base, SortKind::Vq},
  };
  for (const Entry& e : kEntries)
    if (s == e.name) {
      t.allocation = e.allocation;
      t.sort = e.sort;
      return t;
    }
  throw Error("unknown technique '" + text +
              "' (BASE-IS, BASE-IMS, BASE-RBS-L, RBS-G, BMA-IS, BMA-IMS, BMA-RBS-L or "
              "REFERENCE, optionally with +PRESORT)");
}

std::vector<Technique> allTechniques(bool withPresort) {
  std::vector<Technique> all;
  for (const char* n :
       {"BASE-IS", "BASE-IMS", "BASE-RBS-L", "RBS-G", "BMA-IS", "BMA-IMS", "BMA-RBS-L"}) {
    all.push_back(parseTechnique(n));
    if (withPresort) all.push_back(parseTechnique(std::string(n) + "+PRESORT"));
  }
  return all;
}

std::vector<Technique> peerTechniques() {
  return {parseTechnique("BASE-VQ")};
}

double ResolveStats::totalMs() const {
  double sum = 0.0;
  for (const StageTime& s : stages) sum += s.ms;
  return sum;
}

}  // namespace deepimage
