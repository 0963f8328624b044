// LDR-FLIP from the paper (Andersson et al. 2020). Colour pipeline: linear RGB -> XYZ -> YyCxCz
// (linearised CIELAB), each channel filtered by the spatial form of its contrast sensitivity
// function, back to linear RGB clamped to [0, 1], -> CIELAB with the Hunt adjustment, HyAB
// distance to the power 0.7, compressed to [0, 1]. Feature pipeline: edges (first derivative of a
// Gaussian) and points (second derivative) of the achromatic channel Y / Yn; the larger
// difference, scaled by 1/sqrt(2), to the power 0.5, raises the colour error: e_c^(1 - e_f).
#include "util/Flip.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "deepimage/Error.h"

namespace deepimage::util {
namespace {

using std::numbers::pi;

// sRGB primaries, D65 (IEC 61966-2-1), linear RGB <-> XYZ.
glm::dvec3 rgbToXyz(glm::dvec3 c) {
  return {0.4124564 * c.r + 0.3575761 * c.g + 0.1804375 * c.b,
          0.2126729 * c.r + 0.7151522 * c.g + 0.0721750 * c.b,
          0.0193339 * c.r + 0.1191920 * c.g + 0.9503041 * c.b};
}
glm::dvec3 xyzToRgb(glm::dvec3 c) {
  return {3.2404542 * c.x - 1.5371385 * c.y - 0.4985314 * c.z,
          -0.9692660 * c.x + 1.8760108 * c.y + 0.0415560 * c.z,
          0.0556434 * c.x - 0.2040259 * c.y + 1.0572252 * c.z};
}
// The reference white: linear RGB (1, 1, 1).
const glm::dvec3 kWhite = rgbToXyz(glm::dvec3(1.0));

// YyCxCz (Zhang and Wandell's linearised CIELAB): L = 116 Y/Yn - 16, a = 500 (X/Xn - Y/Yn),
// b = 200 (Y/Yn - Z/Zn).
glm::dvec3 xyzToYcc(glm::dvec3 c) {
  const glm::dvec3 n = c / kWhite;
  return {116.0 * n.y - 16.0, 500.0 * (n.x - n.y), 200.0 * (n.y - n.z)};
}
glm::dvec3 yccToXyz(glm::dvec3 c) {
  const double y = (c.x + 16.0) / 116.0;
  return glm::dvec3(y + c.y / 500.0, y, y - c.z / 200.0) * kWhite;
}

double labF(double t) {
  constexpr double d = 6.0 / 29.0;
  return t > d * d * d ? std::cbrt(t) : t / (3.0 * d * d) + 4.0 / 29.0;
}

// The paper's constants.
constexpr double kQc = 0.7;              // exponent of the HyAB distance
constexpr double kPc = 0.4;              // share of the largest error below which the map is linear
constexpr double kPt = 0.95;             // the error that share maps to
constexpr double kQf = 0.5;              // exponent of the feature difference
constexpr double kFeatureWidth = 0.082;  // w, degrees: the edge/point detectors' sigma is w/2

// The largest colour error: green against blue, HyAB^0.7.
double maxColorError() {
  static const double cmax =
      std::pow(hyab(huntLab({0.0, 1.0, 0.0}), huntLab({0.0, 0.0, 1.0})), kQc);
  return cmax;
}

double compressColorError(double e) {
  const double cmax = maxColorError();
  if (e < kPc * cmax) return kPt / (kPc * cmax) * e;
  return std::min(1.0, kPt + (e - kPc * cmax) / (cmax - kPc * cmax) * (1.0 - kPt));
}

// One channel of a width x height image, row-major.
struct Plane {
  int width = 0, height = 0;
  std::vector<double> v;
  Plane(int w, int h) : width(w), height(h), v(size_t(w) * size_t(h), 0.0) {}
  double& at(int x, int y) { return v[size_t(y) * size_t(width) + size_t(x)]; }
  double at(int x, int y) const { return v[size_t(y) * size_t(width) + size_t(x)]; }
};

// A separable 2D filter: kernel kx along rows, then ky along columns, borders repeated.
Plane filter(const Plane& in, const std::vector<double>& kx, const std::vector<double>& ky) {
  const int rx = int(kx.size() / 2), ry = int(ky.size() / 2);
  const int w = in.width, h = in.height;
  Plane rows(w, h), out(w, h);
  tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& r) {
    for (int y = r.begin(); y != r.end(); ++y)
      for (int x = 0; x < w; ++x) {
        double s = 0.0;
        for (int i = -rx; i <= rx; ++i)
          s += kx[size_t(i + rx)] * in.at(std::clamp(x + i, 0, w - 1), y);
        rows.at(x, y) = s;
      }
  });
  tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& r) {
    for (int y = r.begin(); y != r.end(); ++y)
      for (int x = 0; x < w; ++x) {
        double s = 0.0;
        for (int i = -ry; i <= ry; ++i)
          s += ky[size_t(i + ry)] * rows.at(x, std::clamp(y + i, 0, h - 1));
        out.at(x, y) = s;
      }
  });
  return out;
}

// A contrast sensitivity function's spatial form, sum over terms of a sqrt(pi / b)
// exp(-pi^2 r^2 / b), r in degrees (the paper's eq for S(x) with x the distance from the centre),
// on a (2 radius + 1)^2 window, normalised to sum 1. Each term is a separable Gaussian.
struct CsfTerm {
  double a, b;
};
Plane csfFilter(const Plane& in, std::initializer_list<CsfTerm> terms, int radius, double ppd) {
  std::vector<Plane> parts;
  std::vector<double> weights;
  double total = 0.0;
  for (const CsfTerm& t : terms) {
    if (t.a == 0.0) continue;
    std::vector<double> g(size_t(2 * radius + 1));
    double sum = 0.0;
    for (int i = -radius; i <= radius; ++i) {
      const double x = double(i) / ppd;
      sum += g[size_t(i + radius)] = std::exp(-pi * pi * x * x / t.b);
    }
    const double amplitude = t.a * std::sqrt(pi / t.b);
    parts.push_back(filter(in, g, g));
    weights.push_back(amplitude);
    total += amplitude * sum * sum;  // the 2D window's sum of this term
  }
  Plane out(in.width, in.height);
  for (size_t p = 0; p < parts.size(); ++p)
    for (size_t i = 0; i < out.v.size(); ++i) out.v[i] += weights[p] / total * parts[p].v[i];
  return out;
}

// The feature detectors: a Gaussian of sigma = w/2 degrees and its first and second
// derivatives along one axis, each derivative's positive weights normalised to sum 1 and its
// negative ones to sum -1 (the Gaussian across it to sum 1), so the 2D kernel has that property.
struct FeatureKernels {
  std::vector<double> gauss, first, second;
};
FeatureKernels featureKernels(double ppd) {
  const double sigma = 0.5 * kFeatureWidth * ppd;
  const int radius = int(std::ceil(3.0 * sigma));
  FeatureKernels k;
  for (int i = -radius; i <= radius; ++i) {
    const double x = double(i), g = std::exp(-x * x / (2.0 * sigma * sigma));
    k.gauss.push_back(g);
    k.first.push_back(-x * g);
    k.second.push_back((x * x / (sigma * sigma) - 1.0) * g);
  }
  auto normalise = [](std::vector<double>& v, bool signedParts) {
    double pos = 0.0, neg = 0.0;
    for (double w : v) (w > 0 ? pos : neg) += w;
    for (double& w : v) w = !signedParts ? w / pos : w > 0 ? w / pos : w < 0 ? w / -neg : 0.0;
  };
  normalise(k.gauss, false);
  normalise(k.first, true);
  normalise(k.second, true);
  return k;
}

struct Prepared {
  std::vector<glm::dvec3> lab;  // Hunt-adjusted CIELAB of the filtered image
  Plane edges, points;          // feature magnitudes of Y / Yn
  Prepared(int w, int h) : edges(w, h), points(w, h) {}
};

Prepared prepare(const Image& image, double ppd) {
  const int w = image.width, h = image.height;
  Plane yy(w, h), cx(w, h), cz(w, h), achromatic(w, h);
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    const glm::dvec3 rgb = glm::clamp(glm::dvec3(glm::vec3(image.pixels[i])), 0.0, 1.0);
    const glm::dvec3 xyz = rgbToXyz(rgb);
    const glm::dvec3 ycc = xyzToYcc(xyz);
    yy.v[i] = ycc.x;
    cx.v[i] = ycc.y;
    cz.v[i] = ycc.z;
    achromatic.v[i] = xyz.y / kWhite.y;
  }
  // One radius for all three filters, from the widest term (b = 0.04).
  const int radius = int(std::ceil(3.0 * std::sqrt(0.04 / (2.0 * pi * pi)) * ppd));
  const Plane fy = csfFilter(yy, {{1.0, 0.0047}}, radius, ppd);
  const Plane fx = csfFilter(cx, {{1.0, 0.0053}}, radius, ppd);
  const Plane fz = csfFilter(cz, {{34.1, 0.04}, {13.5, 0.025}}, radius, ppd);
  Prepared p(w, h);
  p.lab.resize(image.pixels.size());
  for (size_t i = 0; i < p.lab.size(); ++i) {
    const glm::dvec3 rgb = glm::clamp(xyzToRgb(yccToXyz({fy.v[i], fx.v[i], fz.v[i]})), 0.0, 1.0);
    p.lab[i] = huntLab(rgb);
  }
  const FeatureKernels k = featureKernels(ppd);
  const Plane ex = filter(achromatic, k.first, k.gauss), ey = filter(achromatic, k.gauss, k.first);
  const Plane px = filter(achromatic, k.second, k.gauss),
              py = filter(achromatic, k.gauss, k.second);
  for (size_t i = 0; i < p.lab.size(); ++i) {
    p.edges.v[i] = std::hypot(ex.v[i], ey.v[i]);
    p.points.v[i] = std::hypot(px.v[i], py.v[i]);
  }
  return p;
}

}  // namespace

glm::dvec3 huntLab(glm::dvec3 linearRgb) {
  const glm::dvec3 n = rgbToXyz(linearRgb) / kWhite;
  const double fx = labF(n.x), fy = labF(n.y), fz = labF(n.z);
  const double l = 116.0 * fy - 16.0, a = 500.0 * (fx - fy), b = 200.0 * (fy - fz);
  return {l, 0.01 * l * a, 0.01 * l * b};
}

double hyab(glm::dvec3 a, glm::dvec3 b) {
  return std::abs(a.x - b.x) + std::hypot(a.y - b.y, a.z - b.z);
}

double flipColorError(glm::dvec3 a, glm::dvec3 b) {
  return compressColorError(std::pow(hyab(huntLab(a), huntLab(b)), kQc));
}

std::vector<float> flipErrorMap(const Image& reference, const Image& test,
                                const FlipOptions& options, std::vector<float>* colourOnly) {
  if (reference.width != test.width || reference.height != test.height)
    throw Error("FLIP: the images differ in size");
  if (!(options.pixelsPerDegree > 0.0)) throw Error("FLIP: pixels per degree must be positive");
  const Prepared r = prepare(reference, options.pixelsPerDegree);
  const Prepared t = prepare(test, options.pixelsPerDegree);
  std::vector<float> map(r.lab.size());
  if (colourOnly) colourOnly->resize(map.size());
  for (size_t i = 0; i < map.size(); ++i) {
    const double color = compressColorError(std::pow(hyab(r.lab[i], t.lab[i]), kQc));
    if (colourOnly) (*colourOnly)[i] = float(color);
    const double feature =
        std::max(std::abs(r.edges.v[i] - t.edges.v[i]), std::abs(r.points.v[i] - t.points.v[i]));
    const double ef = std::pow(feature / std::numbers::sqrt2, kQf);
    map[i] = float(std::pow(color, 1.0 - ef));
  }
  return map;
}

double meanFlip(const Image& reference, const Image& test, const FlipOptions& options) {
  const std::vector<float> map = flipErrorMap(reference, test, options);
  double sum = 0.0;
  for (float e : map) sum += e;
  return map.empty() ? 0.0 : sum / double(map.size());
}

}  // namespace deepimage::util
