#include <stb_image.h>

#include <sys/stat.h>

#include <climits>
#include <fstream>
#include <system_error>
#include <vector>

#include "deepimage/Error.h"
#include "deepimage/SceneLoader.h"
#include "scene/loaders/LoaderDetail.h"

namespace deepimage {

namespace fs = std::filesystem;

namespace {

std::string stbReason() {
  const char* reason = stbi_failure_reason();
  return reason ? reason : "unknown reason";
}

}  // namespace

namespace detail {

std::string fileIdentity(const fs::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0)
    return std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
  return "path:" + path.lexically_normal().string();
}

std::string readFileBytes(const fs::path& path) {
  requireRegularFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path.string(), "cannot open for reading");
  std::string bytes;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw FileError(path.string(), "cannot determine the file size");
  bytes.resize(static_cast<size_t>(size));
  in.seekg(0, std::ios::beg);
  if (!in.read(bytes.data(), size)) throw FileError(path.string(), "read failed");
  return bytes;
}

Texture decodeTexture(const std::string& name, const uint8_t* bytes, size_t size) {
  if (size == 0) throw FileError(name, "empty image file");
  if (size > static_cast<size_t>(INT_MAX)) throw FileError(name, "image file too large");
  int width = 0, height = 0, channels = 0;
  // The header first: a few hundred compressed bytes can claim gigabytes of texels.
  if (!stbi_info_from_memory(bytes, static_cast<int>(size), &width, &height, &channels))
    throw FileError(name, "cannot decode image: " + stbReason());
  if (width > kMaxTextureSide || height > kMaxTextureSide ||
      uint64_t(width) * uint64_t(height) > kMaxTexturePixels)
    throw FileError(name, "the image is " + std::to_string(width) + "x" +
                              std::to_string(height) + " texels; textures are limited to " +
                              std::to_string(kMaxTextureSide) + " on a side and " +
                              std::to_string(kMaxTexturePixels >> 20) + " M texels");
  // Four channels whatever the file has, so every texture has the same layout.
  stbi_uc* pixels =
      stbi_load_from_memory(bytes, static_cast<int>(size), &width, &height, &channels, 4);
  if (!pixels) throw FileError(name, "cannot decode image: " + stbReason());
  std::vector<uint8_t> rgba(pixels, pixels + static_cast<size_t>(width) * height * 4);
  stbi_image_free(pixels);
  return Texture(name, width, height, std::move(rgba));
}

}  // namespace detail

Texture loadTexture(const fs::path& path) {
  const std::string bytes = detail::readFileBytes(path);
  return detail::decodeTexture(path.string(), reinterpret_cast<const uint8_t*>(bytes.data()),
                               bytes.size());
}

}  // namespace deepimage
