#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace amr::maps {

// Largest accepted image side, and largest pixel count (a 1 km x 0.4 km floor at 5 cm): checked
// in the PNG header before decoding, so a tiny file declaring a huge image allocates nothing,
// and the decode stays under 1 GiB even at 16-bit RGBA.
inline constexpr std::uint32_t kMaxImageDimension = 20000;
inline constexpr std::uint64_t kMaxImagePixels = 160'000'000;

// Decoded raster as it is stored in the file: row 0 is the TOP row.
struct Image {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint32_t channels = 1;  // 1 grey, 2 grey+alpha, 3 colour, 4 colour+alpha (alpha last)
  std::uint32_t maxval = 255;  // sample value meaning full intensity / opaque (1..65535)
  std::vector<std::uint16_t> samples;  // width * height * channels, interleaved

  bool hasAlpha() const { return channels == 2 || channels == 4; }
  std::uint16_t sample(std::uint32_t col, std::uint32_t row, std::uint32_t channel) const {
    return samples[(static_cast<std::size_t>(row) * width + col) * channels + channel];
  }
};

enum class ImageFormat { kPgm, kPng };

// Netpbm grey map, P2 (ASCII) or P5 (binary, 8-bit, or 16-bit big-endian when maxval > 255).
// `source_name` only appears in error messages. Throws MapError(kBadImage).
Image decodePgm(std::span<const std::uint8_t> bytes, const std::string& source_name);
// Single-channel image to P5 (binary) or P2 (ASCII). Throws MapError(kBadGrid) on a bad image.
std::vector<std::uint8_t> encodePgm(const Image& image, bool binary = true);

// Reads P2/P5 with decodePgm, anything else (PNG, BMP, ...) with OpenCV imgcodecs.
Image readImage(const std::filesystem::path& path);
// Writes PGM (P5, grey only) or PNG (1..4 channels, 8/16 bit). Throws MapError(kIo/kBadGrid).
void writeImage(const Image& image, const std::filesystem::path& path, ImageFormat format);

}  // namespace amr::maps
