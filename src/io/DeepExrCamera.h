#pragma once
// A capture camera in an OpenEXR header: OpenEXR's standard worldToCamera and worldToNDC
// matrices (what other tools read), and the camera itself as deepimage: attributes (what
// rebuilds it exactly: the matrices alone lose the look-at target and round the field of view).
#include <ImfHeader.h>

#include <glm/glm.hpp>
#include <optional>
#include <string>
#include <vector>

#include "deepimage/Camera.h"

namespace deepimage::io {

// OpenEXR's camera space is left-handed, +z forward, and its matrices take row vectors: ours is
// right-handed looking down -z with column vectors. These are the matrices as OpenEXR means them,
// stored so that reading their 16 floats as a glm::mat4 gives the column-vector form.
glm::mat4 exrWorldToCamera(const Camera& camera);
// NDC as OpenEXR means it: (0, 0) the display window's top-left corner, (1, 1) its bottom-right.
glm::mat4 exrWorldToNdc(const Camera& camera, float aspect);

void writeCameraAttributes(Imf::Header& header, const Camera& camera, float aspect);
// The camera from the deepimage: attributes; none when they are absent. Throws FileError (with
// where) when they are present but do not make a camera.
std::optional<Camera> readCameraAttributes(const Imf::Header& header, const std::string& where);
// Whether the header has OpenEXR's worldToCamera and worldToNDC (what `info` shows).
bool hasStandardCameraMatrices(const Imf::Header& header, glm::mat4* worldToCamera = nullptr,
                               glm::mat4* worldToNdc = nullptr);

// The deep channels of a geometry capture's normals: world-space unit vectors (what Nuke's
// relighting and point-cloud nodes, and renderers' N passes, use), float so a normal read back
// encodes to the same octahedral bits.
inline constexpr const char* kNormalChannels[3] = {"N.X", "N.Y", "N.Z"};
// Every channel a deep file of ours may hold, in the order written: colour, depths, normals.
inline constexpr const char* kDeepChannels[9] = {"R",     "G",   "B",   "A",  "Z",
                                                 "ZBack", "N.X", "N.Y", "N.Z"};

}  // namespace deepimage::io
