#include "dof/LensSamples.h"

#include <cmath>
#include <numbers>
#include <utility>

namespace deepimage::dof {

glm::vec2 concentricDisc(glm::vec2 u) {
  const glm::vec2 s = 2.0f * u - 1.0f;
  if (s.x == 0.0f && s.y == 0.0f) return {0.0f, 0.0f};
  constexpr float kQuarter = std::numbers::pi_v<float> / 4.0f;
  float r, theta;
  if (std::abs(s.x) > std::abs(s.y)) {
    r = s.x, theta = kQuarter * (s.y / s.x);
  } else {
    r = s.y, theta = 2.0f * kQuarter - kQuarter * (s.x / s.y);
  }
  return r * glm::vec2(std::cos(theta), std::sin(theta));
}

void lensSamples(uint64_t seed, int count, std::vector<glm::vec2>& out) {
  out.resize(size_t(count));
  PixelRandom random(seed);
  const int side = int(std::lround(std::sqrt(double(count))));
  if (side * side == count) {
    for (int j = 0; j < side; ++j)
      for (int i = 0; i < side; ++i) {
        const glm::vec2 u((float(i) + random.uniform()) / float(side),
                          (float(j) + random.uniform()) / float(side));
        out[size_t(j * side + i)] = concentricDisc(u);
      }
    return;
  }
  // One sample in each row and each column of a count x count grid, columns shuffled.
  std::vector<int> column(static_cast<size_t>(count));
  for (int i = 0; i < count; ++i) column[size_t(i)] = i;
  for (int i = count - 1; i > 0; --i)
    std::swap(column[size_t(i)], column[size_t(random.next() % uint64_t(i + 1))]);
  for (int i = 0; i < count; ++i) {
    const glm::vec2 u((float(i) + random.uniform()) / float(count),
                      (float(column[size_t(i)]) + random.uniform()) / float(count));
    out[size_t(i)] = concentricDisc(u);
  }
}

}  // namespace deepimage::dof
