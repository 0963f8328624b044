#include "deepimage/ImageIO.h"

#include <algorithm>
#include <cctype>

#include "deepimage/Error.h"

namespace deepimage {

ImageFormat imageFormatFor(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".png") return ImageFormat::Png;
  if (ext == ".exr") return ImageFormat::Exr;
  throw FileError(path.string(), "unsupported image format '" + ext + "' (use .png or .exr)");
}

void writeImage(const std::filesystem::path& path, const Image& image) {
  if (imageFormatFor(path) == ImageFormat::Png)
    writePng(path, image);
  else
    writeExr(path, image);
}

}  // namespace deepimage
