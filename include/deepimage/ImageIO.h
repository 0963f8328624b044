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

// 8-bit sRGB-free RGBA PNG (values are written as they are, clamped and rounded).
void writePng(const std::filesystem::path& path, const Image& image);
// Half-float RGBA OpenEXR, scanline, ZIP compression.
void writeExr(const std::filesystem::path& path, const Image& image);
// The same with the image as the pixels of dataWindow (its size) inside displayWindow.
void writeExr(const std::filesystem::path& path, const Image& image, const PixelWindow& dataWindow,
              const PixelWindow& displayWindow);
void writeImage(const std::filesystem::path& path, const Image& image);

// Reads an 8-bit PNG back (RGBA, values / 255); for tests and tools.
Image readPng(const std::filesystem::path& path);
// Reads a flat RGBA OpenEXR as stored (premultiplied); a missing channel reads as 0 (A as 1),
// pixels outside the data window as 0. A deep file is refused (flatten it first).
Image readExr(const std::filesystem::path& path);

}  // namespace deepimage
