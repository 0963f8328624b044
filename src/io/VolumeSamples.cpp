#include "io/VolumeSamples.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace deepimage::io {
namespace {

// The part of a volume sample over [z0, z1] (inside [front, back]).
DeepSample piece(const DeepSample& s, float z0, float z1) {
  const double r = (double(z1) - double(z0)) / (double(s.back) - double(s.front));
  DeepSample p{z0, z1, 0.0f, 0.0f, 0.0f, 0.0f};
  double alpha;
  double colourScale;
  if (s.a >= 1.0f) {
    alpha = 1.0;  // an opaque volume stays opaque in every part
    colourScale = 1.0;
  } else if (s.a > 0.0f) {
    alpha = -std::expm1(r * std::log1p(-double(s.a)));
    colourScale = alpha / double(s.a);
  } else {
    alpha = 0.0;  // pure emission: colour spreads evenly over the length
    colourScale = r;
  }
  p.a = float(alpha);
  p.r = float(double(s.r) * colourScale);
  p.g = float(double(s.g) * colourScale);
  p.b = float(double(s.b) * colourScale);
  return p;
}

// Merges samples over one interval: optical depths u = -log(1 - alpha) add, and each colour is
// weighted by u / alpha, so the result equals any order of merging them two at a time.
DeepSample merge(const DeepSample* first, const DeepSample* last) {
  DeepSample m = *first;
  if (last - first == 1) return m;
  int opaque = 0;
  double opaqueSum[3] = {0.0, 0.0, 0.0};
  double u = 0.0;
  double weighted[3] = {0.0, 0.0, 0.0};
  for (const DeepSample* s = first; s != last; ++s) {
    if (s->a >= 1.0f) {
      ++opaque;
      opaqueSum[0] += s->r, opaqueSum[1] += s->g, opaqueSum[2] += s->b;
      continue;
    }
    const double ui = -std::log1p(-double(std::max(s->a, 0.0f)));
    const double vi = s->a > 0.0f ? ui / double(s->a) : 1.0;
    u += ui;
    weighted[0] += s->r * vi, weighted[1] += s->g * vi, weighted[2] += s->b * vi;
  }
  if (opaque > 0) {
    // Opaque samples hide the colour of the others over the same interval; several average.
    m.a = 1.0f;
    m.r = float(opaqueSum[0] / opaque);
    m.g = float(opaqueSum[1] / opaque);
    m.b = float(opaqueSum[2] / opaque);
    return m;
  }
  const double alpha = -std::expm1(-u);
  const double w = u > 0.0 ? alpha / u : 1.0;
  m.a = float(alpha);
  m.r = float(weighted[0] * w);
  m.g = float(weighted[1] * w);
  m.b = float(weighted[2] * w);
  return m;
}

}  // namespace

std::vector<DeepSample> tidyVolumeSamples(const std::vector<DeepSample>& samples,
                                          uint64_t maxPieces) {
  std::vector<float> bounds;
  std::vector<float> points;
  bounds.reserve(samples.size() * 2);
  for (const DeepSample& s : samples) {
    bounds.push_back(s.front);
    if (s.isVolume())
      bounds.push_back(s.back);
    else
      points.push_back(s.front);
  }
  std::sort(bounds.begin(), bounds.end());
  bounds.erase(std::unique(bounds.begin(), bounds.end()), bounds.end());
  std::sort(points.begin(), points.end());

  std::vector<DeepSample> out;
  std::vector<DeepSample> pieces;  // volume pieces, to be merged per interval
  for (const DeepSample& s : samples) {
    if (!s.isVolume()) {
      out.push_back(s);
      continue;
    }
    auto b = std::lower_bound(bounds.begin(), bounds.end(), s.front);
    const auto end = std::lower_bound(b, bounds.end(), s.back);
    if (uint64_t(end - b) > maxPieces - std::min<uint64_t>(maxPieces, pieces.size()))
      throw std::length_error("volume samples split into more than " + std::to_string(maxPieces) +
                              " pieces");
    for (; b != end; ++b) pieces.push_back(piece(s, *b, *(b + 1)));
  }
  std::sort(pieces.begin(), pieces.end(),
            [](const DeepSample& x, const DeepSample& y) { return x.front < y.front; });
  for (size_t i = 0; i < pieces.size();) {
    size_t j = i + 1;
    while (j < pieces.size() && pieces[j].front == pieces[i].front) ++j;
    DeepSample m = merge(pieces.data() + i, pieces.data() + j);
    if (std::binary_search(points.begin(), points.end(), m.front))
      m.front = std::nextafter(m.front, std::numeric_limits<float>::infinity());
    out.push_back(m);
    i = j;
  }
  return out;
}

void sortSamples(std::vector<DeepSample>& samples) {
  std::stable_sort(samples.begin(), samples.end(), [](const DeepSample& x, const DeepSample& y) {
    return x.front < y.front || (x.front == y.front && x.back < y.back);
  });
}

std::vector<DeepSample> tidyDeepPixel(std::vector<DeepSample> samples, uint64_t maxPieces) {
  if (std::any_of(samples.begin(), samples.end(), [](const DeepSample& s) { return s.isVolume(); }))
    samples = tidyVolumeSamples(samples, maxPieces);
  sortSamples(samples);
  size_t kept = 0;
  for (size_t i = 0; i < samples.size();) {
    size_t j = i + 1;
    while (j < samples.size() && samples[j].front == samples[i].front &&
           samples[j].back == samples[i].back)
      ++j;
    samples[kept++] = merge(samples.data() + i, samples.data() + j);
    i = j;
  }
  samples.resize(kept);
  return samples;
}

}  // namespace deepimage::io
