#include <algorithm>
#include <cctype>
#include <cstdint>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "amr/files/limits.hpp"
#include "amr/files/read_file.hpp"
#include "amr/maps/image.hpp"
#include "amr/maps/map_error.hpp"

namespace amr::maps {

namespace {

namespace fs = std::filesystem;

std::string quoted(const fs::path& p) {
  return "'" + p.string() + "'";
}

std::vector<std::uint8_t> readFileBytes(const fs::path& path) {
  auto bytes = files::readFileBytes(path, files::kMaxMapImageBytes);
  if (!bytes) {
    const files::ReadError& e = bytes.error();
    throw MapError(
        e.kind == files::ReadErrorKind::kTooLarge ? MapErrorKind::kBadImage : MapErrorKind::kIo,
        e.message("image file"));
  }
  return std::move(bytes).value();
}

std::string lowerExtension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::uint32_t bigEndian32(const std::vector<std::uint8_t>& b, std::size_t at) {
  return (static_cast<std::uint32_t>(b[at]) << 24) | (static_cast<std::uint32_t>(b[at + 1]) << 16) |
         (static_cast<std::uint32_t>(b[at + 2]) << 8) | b[at + 3];
}

bool isPng(const std::vector<std::uint8_t>& b) {
  static constexpr std::uint8_t kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return b.size() >= 8 && std::equal(std::begin(kSig), std::end(kSig), b.begin());
}

// The IHDR chunk must come first; checking it keeps the decoder from allocating for a
// hostile header.
void checkPngHeader(const std::vector<std::uint8_t>& b, const fs::path& path) {
  if (b.size() < 33 || b[12] != 'I' || b[13] != 'H' || b[14] != 'D' || b[15] != 'R') {
    throw MapError(MapErrorKind::kBadImage, "PNG " + quoted(path) + ": truncated or missing IHDR");
  }
  const std::uint32_t w = bigEndian32(b, 16);
  const std::uint32_t h = bigEndian32(b, 20);
  if (w == 0 || h == 0 || w > kMaxImageDimension || h > kMaxImageDimension) {
    throw MapError(MapErrorKind::kBadImage, "PNG " + quoted(path) + ": size " + std::to_string(w) +
                                                "x" + std::to_string(h) + " outside 1.." +
                                                std::to_string(kMaxImageDimension));
  }
  if (static_cast<std::uint64_t>(w) * h > kMaxImagePixels) {
    throw MapError(MapErrorKind::kBadImage, "PNG " + quoted(path) + ": " + std::to_string(w) + "x" +
                                                std::to_string(h) + " is more than " +
                                                std::to_string(kMaxImagePixels) + " pixels");
  }
}

Image fromMat(const cv::Mat& mat, const fs::path& path) {
  if (mat.dims != 2 || mat.cols <= 0 || mat.rows <= 0 ||
      mat.cols > static_cast<int>(kMaxImageDimension) ||
      mat.rows > static_cast<int>(kMaxImageDimension)) {
    throw MapError(MapErrorKind::kBadImage, "image " + quoted(path) + ": size " +
                                                std::to_string(mat.cols) + "x" +
                                                std::to_string(mat.rows) + " not accepted");
  }
  const int depth = mat.depth();
  if (depth != CV_8U && depth != CV_16U) {
    throw MapError(MapErrorKind::kBadImage,
                   "image " + quoted(path) + ": only 8- and 16-bit samples are supported");
  }
  const int ch = mat.channels();
  if (ch < 1 || ch > 4) {
    throw MapError(MapErrorKind::kBadImage,
                   "image " + quoted(path) + ": " + std::to_string(ch) + " channels not supported");
  }
  Image img;
  img.width = static_cast<std::uint32_t>(mat.cols);
  img.height = static_cast<std::uint32_t>(mat.rows);
  img.channels = static_cast<std::uint32_t>(ch);
  img.maxval = depth == CV_8U ? 255 : 65535;
  img.samples.resize(static_cast<std::size_t>(img.width) * img.height * img.channels);
  std::size_t k = 0;
  for (int r = 0; r < mat.rows; ++r) {
    const auto per_row = static_cast<std::size_t>(mat.cols) * static_cast<std::size_t>(ch);
    if (depth == CV_8U) {
      const std::uint8_t* row = mat.ptr<std::uint8_t>(r);
      for (std::size_t i = 0; i < per_row; ++i)
        img.samples[k++] = row[i];
    } else {
      const std::uint16_t* row = mat.ptr<std::uint16_t>(r);
      for (std::size_t i = 0; i < per_row; ++i)
        img.samples[k++] = row[i];
    }
  }
  return img;
}

void writeBytes(const std::vector<std::uint8_t>& bytes, const fs::path& path) {
  // Write beside the target and rename, so a reader never sees half a file.
  fs::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw MapError(MapErrorKind::kIo, "cannot create " + quoted(tmp));
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw MapError(MapErrorKind::kIo, "cannot write " + quoted(tmp));
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw MapError(MapErrorKind::kIo, "cannot rename to " + quoted(path));
  }
}

}  // namespace

Image readImage(const fs::path& path) {
  const std::vector<std::uint8_t> bytes = readFileBytes(path);
  if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == '2' || bytes[1] == '5')) {
    return decodePgm(bytes, path.string());
  }
  if (lowerExtension(path) == ".pgm") {
    return decodePgm(bytes, path.string());  // reports the bad magic
  }
  if (bytes.empty()) throw MapError(MapErrorKind::kBadImage, "image " + quoted(path) + " is empty");
  if (isPng(bytes)) checkPngHeader(bytes, path);

  cv::Mat mat;
  try {
    mat = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw MapError(MapErrorKind::kBadImage,
                   "image " + quoted(path) + " cannot be decoded: " + e.what());
  }
  if (mat.empty()) {
    throw MapError(MapErrorKind::kBadImage,
                   "image " + quoted(path) + " is corrupt or in an unsupported format");
  }
  return fromMat(mat, path);
}

void writeImage(const Image& image, const fs::path& path, ImageFormat format) {
  const std::uint64_t count = static_cast<std::uint64_t>(image.width) * image.height;
  if (image.width == 0 || image.height == 0 || image.width > kMaxImageDimension ||
      image.height > kMaxImageDimension || image.channels < 1 || image.channels > 4 ||
      image.samples.size() != count * image.channels) {
    throw MapError(MapErrorKind::kBadGrid, "writeImage " + quoted(path) + ": inconsistent image");
  }
  if (format == ImageFormat::kPgm) {
    writeBytes(encodePgm(image, true), path);
    return;
  }
  // PNG holds 8 or 16 bits; rescale anything else to 8 bits. OpenCV has no grey+alpha
  // writer, so that case goes out as colour+alpha with equal colour channels.
  const bool wide = image.maxval > 255;
  const std::uint32_t in_ch = image.channels;
  const std::uint32_t out_ch = in_ch == 2 ? 4 : in_ch;
  const int type = CV_MAKETYPE(wide ? CV_16U : CV_8U, static_cast<int>(out_ch));
  cv::Mat mat(static_cast<int>(image.height), static_cast<int>(image.width), type);
  const std::uint32_t full = wide ? 65535 : 255;
  auto scaled = [&](std::uint16_t v) -> std::uint64_t {
    if (image.maxval == full) return v;
    const std::uint64_t s =
        (static_cast<std::uint64_t>(v) * full + image.maxval / 2) / image.maxval;
    return std::min<std::uint64_t>(s, full);
  };
  for (std::uint32_t r = 0; r < image.height; ++r) {
    for (std::uint32_t c = 0; c < image.width; ++c) {
      for (std::uint32_t o = 0; o < out_ch; ++o) {
        const std::uint32_t src = in_ch == 2 ? (o == 3 ? 1 : 0) : o;
        const std::uint64_t v = scaled(image.sample(c, r, src));
        const std::size_t at = static_cast<std::size_t>(c) * out_ch + o;
        if (wide) {
          mat.ptr<std::uint16_t>(static_cast<int>(r))[at] = static_cast<std::uint16_t>(v);
        } else {
          mat.ptr<std::uint8_t>(static_cast<int>(r))[at] = static_cast<std::uint8_t>(v);
        }
      }
    }
  }
  std::vector<std::uint8_t> encoded;
  try {
    if (!cv::imencode(".png", mat, encoded)) {
      throw MapError(MapErrorKind::kIo, "PNG encoding failed for " + quoted(path));
    }
  } catch (const cv::Exception& e) {
    throw MapError(MapErrorKind::kIo, "PNG encoding failed for " + quoted(path) + ": " + e.what());
  }
  writeBytes(encoded, path);
}

}  // namespace amr::maps
