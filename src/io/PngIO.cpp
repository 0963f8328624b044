#include <png.h>
#include <zlib.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "deepimage/AtomicFile.h"
#include "deepimage/Error.h"
#include "deepimage/Fragment.h"
#include "deepimage/ImageIO.h"
#include "io/SrgbEncodeFast.h"

namespace deepimage {
namespace {

struct FileCloser {
  void operator()(FILE* f) const { std::fclose(f); }
};

[[noreturn]] void pngError(png_structp png, png_const_charp message) {
  auto* path = static_cast<const std::string*>(png_get_error_ptr(png));
  // libpng's "Write Error" is a failed fwrite: say why (a full disk, a quota).
  std::string why;
  if (std::string(message) == "Write Error" && errno != 0) why = ": " + io::systemReason("");
  throw FileError(*path, std::string("PNG: ") + message + why);
}

void pngWarning(png_structp, png_const_charp) {}

// A linear premultiplied pixel as PNG's straight sRGB RGBA8 (R in the low byte): colour over
// alpha where 0 < alpha < 1, none where alpha is 0 (or NaN).
uint32_t straightSrgb8(glm::vec4 c) {
  const float a = c.a;
  glm::vec4 straight(0.0f, 0.0f, 0.0f, a);
  if (a >= 1.0f)
    straight = c;
  else if (a > 0.0f)
    straight = glm::vec4(glm::vec3(c) / a, a);
  // packSrgb8Alpha8, with the bulk encoder.
  const uint32_t alpha = uint32_t(glm::clamp(a, 0.0f, 1.0f) * 255.0f + 0.5f);
  return encodeSrgb8Fast(straight.r) | (encodeSrgb8Fast(straight.g) << 8) |
         (encodeSrgb8Fast(straight.b) << 16) | (alpha << 24);
}

}  // namespace

void writePng(const std::filesystem::path& path, const Image& image) {
  io::writeAtomically(path, [&](const std::filesystem::path& temp) {
    const std::string name = path.string();
    std::unique_ptr<FILE, FileCloser> file(std::fopen(temp.c_str(), "wb"));
    if (!file) throw FileError(name, "cannot open for writing: " + io::systemReason("unknown"));
    errno = 0;
    png_structp png = png_create_write_struct(
        PNG_LIBPNG_VER_STRING, const_cast<std::string*>(&name), pngError, pngWarning);
    png_infop info = png_create_info_struct(png);
    struct Guard {
      png_structp& p;
      png_infop& i;
      ~Guard() { png_destroy_write_struct(&p, &i); }
    } guard{png, info};
    png_init_io(png, file.get());
    // Speed over the last few per cent of size: zlib's default level 6 and libpng's trial of
    // every filter on every row took most of a 1080p render's write time. One filter (Sub:
    // flat regions become runs of zeros) and run-length matching write a 1080p atrium in
    // about 0.4x the time of level 3 with every filter, for a file 7% larger.
    png_set_compression_level(png, 3);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_compression_strategy(png, Z_RLE);
    png_set_IHDR(png, info, png_uint_32(image.width), png_uint_32(image.height), 8,
                 PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
    png_write_info(png, info);
    std::vector<uint8_t> row(size_t(image.width) * 4);
    for (int y = 0; y < image.height; ++y) {
      for (int x = 0; x < image.width; ++x) {
        const glm::vec4& c = image.at(x, y);
        const uint32_t code = straightSrgb8(c);
        std::memcpy(&row[size_t(x) * 4], &code, 4);
      }
      png_write_row(png, row.data());
    }
    png_write_end(png, nullptr);
    if (std::fflush(file.get()) != 0)
      throw FileError(name, "cannot write: " + io::systemReason("write failed"));
  });
}

namespace {

// The file's RGBA8 codes, R in the low byte of each word.
std::vector<uint32_t> readPngWords(const std::filesystem::path& path, int& width, int& height) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str()))
    throw FileError(path.string(), std::string("cannot read PNG: ") + img.message);
  img.format = PNG_FORMAT_RGBA;
  std::vector<uint32_t> words(size_t(img.width) * size_t(img.height));
  if (!png_image_finish_read(&img, nullptr, words.data(), 0, nullptr))
    throw FileError(path.string(), std::string("cannot read PNG: ") + img.message);
  width = int(img.width);
  height = int(img.height);
  return words;
}

}  // namespace

Image readPng(const std::filesystem::path& path) {
  int w = 0, h = 0;
  const std::vector<uint32_t> words = readPngWords(path, w, h);
  Image out(w, h);
  for (size_t i = 0; i < out.pixels.size(); ++i) {
    const glm::vec4 c = unpackSrgb8Alpha8(words[i]);
    out.pixels[i] = glm::vec4(glm::vec3(c) * c.a, c.a);
  }
  return out;
}

Image readPngCodes(const std::filesystem::path& path) {
  int w = 0, h = 0;
  const std::vector<uint32_t> words = readPngWords(path, w, h);
  Image out(w, h);
  for (size_t i = 0; i < out.pixels.size(); ++i) out.pixels[i] = unpackRgba8(words[i]);
  return out;
}

}  // namespace deepimage
