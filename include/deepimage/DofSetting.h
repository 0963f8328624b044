#pragma once
// A view's named depth-of-field setting (thesis section 8.3): the thin lens's aperture, by
// f-number or by diameter, and its focus distance. ThinLens.h turns it into circles of confusion.
#include <optional>
#include <string>

namespace deepimage {

// A view's depth-of-field setting as scenes name it: the aperture by f-number or by diameter.
struct DofSetting {
  std::optional<float> fNumber;           // N: aperture diameter A = f / N (eq 8.2 gives f)
  std::optional<float> apertureDiameter;  // A in scene units; wins over fNumber when both set
  float focusDistance = 1.0f;             // F: eye-space distance of the in-focus plane
  float sensorHeight = 0.024f;            // h in scene units (24 mm if units are metres)
};

// Checks a setting's numbers; returns an empty string when valid, else the problem in words.
std::string validateDofSetting(const DofSetting& setting);

}  // namespace deepimage
