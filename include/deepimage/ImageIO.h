#pragma once
// Writing flat images. Files appear whole or not at all: data goes to a temporary file beside
// the target, which is renamed into place only once it is complete.
#include <filesystem>

#include "deepimage/Image.h"
#include "deepimage/PixelWindow.h"

namespace deepimage {

enum class ImageFormat { Png, Exr };

// From the extension (.png, .exr); throws FileError for anything else.
ImageFormat imageFormatFor(const std::filesystem::path& path);

// Images hold linear light with premultiplied alpha, as a resolve produces them.
// 8-bit RGBA PNG as PNG means it: straight alpha (colour divided by alpha where alpha < 1) and
// sRGB-encoded colour (the nearest code, encodeSrgb8), tagged with an sRGB chunk.
void writePng(const std::filesystem::path& path, const Image& image);
// Half-float RGBA OpenEXR, scanline, ZIP compression: linear and premultiplied, as stored.
void writeExr(const std::filesystem::path& path, const Image& image);
// The same with the image as the pixels of dataWindow (its size) inside displayWindow.
void writeExr(const std::filesystem::path& path, const Image& image, const PixelWindow& dataWindow,
              const PixelWindow& displayWindow);
void writeImage(const std::filesystem::path& path, const Image& image);

// Reads an 8-bit PNG back as writePng's inverse: sRGB decoded, alpha premultiplied.
Image readPng(const std::filesystem::path& path);
// The PNG's stored values as they are (codes / 255, straight alpha, nothing decoded): what
// tools that measure files, such as ImageMagick's compare, see.
Image readPngCodes(const std::filesystem::path& path);
// Reads a flat RGBA OpenEXR as stored (premultiplied); a missing channel reads as 0 (A as 1),
// pixels outside the data window as 0. A deep file is refused (flatten it first).
Image readExr(const std::filesystem::path& path);

}  // namespace deepimage
