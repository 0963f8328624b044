#pragma once
// LDR-FLIP (Andersson, Nilsson, Akenine-Moller, Oskarsson, Astrom and Fairchild 2020, "FLIP: A
// Difference Evaluator for Alternating Images"), written from the paper: a per-pixel error in
// [0, 1] from a colour pipeline (contrast sensitivity filtering in YyCxCz, Hunt-adjusted
// CIELAB, HyAB distance) and a feature pipeline (edges and points of the achromatic channel).
// docs/COMPARE.md lists each step and the constants.
#include <glm/glm.hpp>
#include <vector>

#include "deepimage/Image.h"

namespace deepimage::util {

struct FlipOptions {
  // Pixels per degree of visual angle: the paper's default, a 0.7 m wide 3840-pixel monitor
  // seen from 0.7 m (0.7 * 3840 / 0.7 * pi / 180 = 67.02).
  double pixelsPerDegree = 67.0206;
};

// FLIP's per-pixel error map of test against reference, each a linear RGB image in [0, 1] (the
// colour a viewer sees over black: premultiplied RGB, clamped; alpha is not read). Images the
// same size (throws Error otherwise). Edges are handled by repeating the border pixels.
// colourOnly, if given, receives the colour pipeline's map alone (before the features raise it).
std::vector<float> flipErrorMap(const Image& reference, const Image& test,
                                const FlipOptions& options = {},
                                std::vector<float>* colourOnly = nullptr);
// The mean of the error map: the figure FLIP's paper reports per image pair.
double meanFlip(const Image& reference, const Image& test, const FlipOptions& options = {});

// The colour pipeline's pieces, for tests against values worked out from the paper by hand.
// Linear RGB to Hunt-adjusted CIELAB (L, 0.01 L a, 0.01 L b), D65 white of linear RGB (1,1,1).
glm::dvec3 huntLab(glm::dvec3 linearRgb);
// The HyAB distance |dL| + sqrt(da^2 + db^2) of two Hunt-adjusted colours.
double hyab(glm::dvec3 a, glm::dvec3 b);
// The colour error of two colours with no spatial filtering: HyAB^0.7 mapped to [0, 1] by the
// paper's compression (p_c = 0.4, p_t = 0.95, against the largest error, green against blue).
double flipColorError(glm::dvec3 linearRgbA, glm::dvec3 linearRgbB);

}  // namespace deepimage::util
