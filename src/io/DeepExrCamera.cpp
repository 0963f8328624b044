#include "io/DeepExrCamera.h"

#include <ImfMatrixAttribute.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>
#include <ImfVecAttribute.h>

#include <cmath>
#include <cstring>

#include "deepimage/Error.h"

namespace deepimage::io {
namespace {

// Our eye space to OpenEXR's camera space: z flips.
const glm::mat4 kFlipZ(glm::vec4(1, 0, 0, 0), glm::vec4(0, 1, 0, 0), glm::vec4(0, 0, -1, 0),
                       glm::vec4(0, 0, 0, 1));

Imath::M44f toImath(const glm::mat4& m) {
  Imath::M44f out;
  std::memcpy(&out[0][0], &m[0][0], sizeof(float) * 16);  // m[c][r] is row c of the transpose
  return out;
}
glm::mat4 fromImath(const Imath::M44f& m) {
  glm::mat4 out;
  std::memcpy(&out[0][0], &m[0][0], sizeof(float) * 16);
  return out;
}
Imath::V3f toImath(glm::vec3 v) {
  return {v.x, v.y, v.z};
}
glm::vec3 fromImath(const Imath::V3f& v) {
  return {v.x, v.y, v.z};
}

}  // namespace

glm::mat4 exrWorldToCamera(const Camera& camera) {
  return kFlipZ * camera.viewMatrix();
}

glm::mat4 exrWorldToNdc(const Camera& camera, float aspect) {
  // GL's normalised device coordinates [-1, 1] (y up) to OpenEXR's [0, 1] (y down).
  const glm::mat4 toExr(glm::vec4(0.5f, 0, 0, 0), glm::vec4(0, -0.5f, 0, 0), glm::vec4(0, 0, 1, 0),
                        glm::vec4(0.5f, 0.5f, 0, 1));
  return toExr * camera.projectionMatrix(aspect) * camera.viewMatrix();
}

void writeCameraAttributes(Imf::Header& header, const Camera& camera, float aspect) {
  header.insert("worldToCamera", Imf::M44fAttribute(toImath(exrWorldToCamera(camera))));
  header.insert("worldToNDC", Imf::M44fAttribute(toImath(exrWorldToNdc(camera, aspect))));
  header.insert(
      "deepimage:projection",
      Imf::StringAttribute(camera.projection == Projection::Orthographic ? "orthographic"
                                                                         : "perspective"));
  header.insert("deepimage:eye", Imf::V3fAttribute(toImath(camera.eye)));
  header.insert("deepimage:target", Imf::V3fAttribute(toImath(camera.target)));
  header.insert("deepimage:up", Imf::V3fAttribute(toImath(camera.up)));
  header.insert("deepimage:fovY", Imf::FloatAttribute(camera.fovYDegrees));
  header.insert("deepimage:orthoHeight", Imf::FloatAttribute(camera.orthoHeight));
  header.insert("deepimage:near", Imf::FloatAttribute(camera.nearPlane));
  header.insert("deepimage:far", Imf::FloatAttribute(camera.farPlane));
}

std::optional<Camera> readCameraAttributes(const Imf::Header& header, const std::string& where) {
  const auto* projection = header.findTypedAttribute<Imf::StringAttribute>("deepimage:projection");
  if (!projection) return std::nullopt;
  auto v3 = [&](const char* name) {
    const auto* a = header.findTypedAttribute<Imf::V3fAttribute>(name);
    if (!a) throw FileError(where, std::string("the capture camera has no ") + name + " (v3f)");
    return fromImath(a->value());
  };
  auto f = [&](const char* name) {
    const auto* a = header.findTypedAttribute<Imf::FloatAttribute>(name);
    if (!a) throw FileError(where, std::string("the capture camera has no ") + name + " (float)");
    return a->value();
  };
  Camera c;
  if (projection->value() == "orthographic")
    c.projection = Projection::Orthographic;
  else if (projection->value() == "perspective")
    c.projection = Projection::Perspective;
  else
    throw FileError(where, "unknown capture projection '" + projection->value() + "'");
  c.eye = v3("deepimage:eye");
  c.target = v3("deepimage:target");
  c.up = v3("deepimage:up");
  c.fovYDegrees = f("deepimage:fovY");
  c.orthoHeight = f("deepimage:orthoHeight");
  c.nearPlane = f("deepimage:near");
  c.farPlane = f("deepimage:far");
  const glm::vec3 forward = c.target - c.eye;
  const bool finite = std::isfinite(glm::dot(forward, forward)) &&
                      std::isfinite(glm::dot(c.up, c.up)) && std::isfinite(c.fovYDegrees) &&
                      std::isfinite(c.orthoHeight);
  if (!finite || glm::length(forward) <= 0.0f || glm::length(glm::cross(forward, c.up)) <= 0.0f ||
      !(c.fovYDegrees > 0.0f && c.fovYDegrees < 180.0f) || !(c.orthoHeight > 0.0f))
    throw FileError(where, "the capture camera is degenerate");
  return c;
}

bool hasStandardCameraMatrices(const Imf::Header& header, glm::mat4* worldToCamera,
                               glm::mat4* worldToNdc) {
  const auto* cam = header.findTypedAttribute<Imf::M44fAttribute>("worldToCamera");
  const auto* ndc = header.findTypedAttribute<Imf::M44fAttribute>("worldToNDC");
  if (cam && worldToCamera) *worldToCamera = fromImath(cam->value());
  if (ndc && worldToNdc) *worldToNdc = fromImath(ndc->value());
  return cam && ndc;
}

}  // namespace deepimage::io
