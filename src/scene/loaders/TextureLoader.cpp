#include <png.h>
#include <stb_image.h>
#include <sys/stat.h>

#include <climits>
#include <cstring>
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

// PNG through libpng, row by row into the texture's own buffer: stb_image would hold the
// inflated file and its own RGBA copy, and that copy be copied once more into the texture.
// The transformations are stb's: palette and low bit depths expanded, 16 bits cut to the high
// byte, grey replicated, opaque alpha added; no gamma conversion.
struct PngSource {
  const uint8_t* bytes;
  size_t size;
  size_t at;
  const std::string* name;
};

[[noreturn]] void pngFail(png_structp png, png_const_charp message) {
  const auto* src = static_cast<const PngSource*>(png_get_io_ptr(png));
  throw FileError(*src->name, std::string("cannot decode image: ") + message);
}

void pngIgnore(png_structp, png_const_charp) {}

void pngRead(png_structp png, png_bytep out, png_size_t n) {
  auto* src = static_cast<PngSource*>(png_get_io_ptr(png));
  if (n > src->size - src->at) png_error(png, "truncated PNG");
  std::memcpy(out, src->bytes + src->at, n);
  src->at += n;
}

void checkTextureSize(const std::string& name, uint64_t width, uint64_t height) {
  using detail::kMaxTexturePixels;
  using detail::kMaxTextureSide;
  if (width > uint64_t(kMaxTextureSide) || height > uint64_t(kMaxTextureSide) ||
      width * height > kMaxTexturePixels)
    throw FileError(name, "the image is " + std::to_string(width) + "x" + std::to_string(height) +
                              " texels; textures are limited to " +
                              std::to_string(kMaxTextureSide) + " on a side and " +
                              std::to_string(kMaxTexturePixels >> 20) + " M texels");
}

Texture decodePng(const std::string& name, const uint8_t* bytes, size_t size) {
  PngSource src{bytes, size, 0, &name};
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, pngFail, pngIgnore);
  if (!png) throw FileError(name, "cannot decode image: out of memory");
  png_infop info = png_create_info_struct(png);
  struct Guard {
    png_structp& p;
    png_infop& i;
    ~Guard() { png_destroy_read_struct(&p, &i, nullptr); }
  } guard{png, info};
  // pngFail reads the name through the io pointer, so set it before anything can fail.
  png_set_read_fn(png, &src, pngRead);
  png_set_error_fn(png, &src, pngFail, pngIgnore);
  png_read_info(png, info);
  const png_uint_32 width = png_get_image_width(png, info);
  const png_uint_32 height = png_get_image_height(png, info);
  checkTextureSize(name, width, height);  // from the header: nothing allocated yet
  const int colorType = png_get_color_type(png, info);
  png_set_expand(png);
  png_set_strip_16(png);
  if (colorType == PNG_COLOR_TYPE_GRAY || colorType == PNG_COLOR_TYPE_GRAY_ALPHA)
    png_set_gray_to_rgb(png);
  if (!(colorType & PNG_COLOR_MASK_ALPHA) && !png_get_valid(png, info, PNG_INFO_tRNS))
    png_set_add_alpha(png, 0xff, PNG_FILLER_AFTER);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  if (png_get_rowbytes(png, info) != size_t(width) * 4)
    throw FileError(name, "cannot decode image: unexpected PNG layout");
  std::vector<uint8_t> rgba(size_t(width) * height * 4);
  std::vector<png_bytep> rows(height);
  for (png_uint_32 y = 0; y < height; ++y) rows[y] = rgba.data() + size_t(y) * width * 4;
  png_read_image(png, rows.data());
  return Texture(name, int(width), int(height), std::move(rgba));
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
  if (size >= 8 && png_sig_cmp(bytes, 0, 8) == 0) return decodePng(name, bytes, size);
  int width = 0, height = 0, channels = 0;
  // The header first: a few hundred compressed bytes can claim gigabytes of texels.
  if (!stbi_info_from_memory(bytes, static_cast<int>(size), &width, &height, &channels))
    throw FileError(name, "cannot decode image: " + stbReason());
  checkTextureSize(name, uint64_t(width), uint64_t(height));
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
