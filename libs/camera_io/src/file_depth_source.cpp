#include "amr/camera_io/file_depth_source.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <fstream>
#include <system_error>
#include <utility>

#include "amr/files/limits.hpp"
#include "amr/files/read_file.hpp"

namespace amr::camera_io {

namespace fs = std::filesystem;

std::string_view toString(FrameStatus status) noexcept {
  switch (status) {
    case FrameStatus::Frame:
      return "frame";
    case FrameStatus::NotYet:
      return "not yet";
    case FrameStatus::Rejected:
      return "rejected";
    case FrameStatus::EndOfStream:
      return "end of stream";
    case FrameStatus::DeviceLost:
      return "device lost";
  }
  return "?";
}

namespace {

bool isPgmName(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".pgm";
}

// A raw frame: exactly `count` bytes (the frame size) at `offset`.
bool readBytes(const fs::path& file, std::uintmax_t offset, std::uintmax_t count,
               std::vector<std::uint8_t>& out) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return false;
  in.seekg(static_cast<std::streamoff>(offset));
  out.resize(count);
  in.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(count));
  return static_cast<std::uintmax_t>(in.gcount()) == count;
}

bool isSpace(std::uint8_t c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

}  // namespace

bool decodePgm16(const std::vector<std::uint8_t>& bytes, std::uint32_t& width,
                 std::uint32_t& height, std::vector<std::uint16_t>& pixels, std::string& error) {
  std::size_t pos = 0;
  if (bytes.size() < 2 || bytes[0] != 'P' || bytes[1] != '5') {
    error = "not a binary PGM (P5)";
    return false;
  }
  pos = 2;
  std::uint64_t fields[3] = {0, 0, 0};
  for (auto& field : fields) {
    while (pos < bytes.size()) {
      if (isSpace(bytes[pos])) {
        ++pos;
      } else if (bytes[pos] == '#') {
        while (pos < bytes.size() && bytes[pos] != '\n')
          ++pos;
      } else {
        break;
      }
    }
    if (pos >= bytes.size() || bytes[pos] < '0' || bytes[pos] > '9') {
      error = "bad PGM header";
      return false;
    }
    while (pos < bytes.size() && bytes[pos] >= '0' && bytes[pos] <= '9') {
      field = field * 10 + (bytes[pos] - '0');
      if (field > 1'000'000) {
        error = "PGM header value too large";
        return false;
      }
      ++pos;
    }
  }
  if (pos >= bytes.size() || !isSpace(bytes[pos])) {
    error = "bad PGM header";
    return false;
  }
  ++pos;  // exactly one whitespace byte before the raster
  if (fields[2] < 256 || fields[2] > 65535) {
    error = "PGM maxval " + std::to_string(fields[2]) + " is not 16 bit (256..65535)";
    return false;
  }
  width = static_cast<std::uint32_t>(fields[0]);
  height = static_cast<std::uint32_t>(fields[1]);
  const std::size_t n = static_cast<std::size_t>(width) * height;
  if (width == 0 || height == 0 || bytes.size() - pos < 2 * n) {
    error = "PGM raster truncated";
    return false;
  }
  pixels.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    pixels[i] = static_cast<std::uint16_t>((bytes[pos + 2 * i] << 8) | bytes[pos + 2 * i + 1]);
  }
  return true;
}

std::vector<std::uint8_t> encodePgm16(std::uint32_t width, std::uint32_t height,
                                      const std::vector<std::uint16_t>& pixels) {
  const std::string header =
      "P5\n" + std::to_string(width) + " " + std::to_string(height) + "\n65535\n";
  std::vector<std::uint8_t> out(header.begin(), header.end());
  out.reserve(out.size() + 2 * pixels.size());
  for (std::uint16_t v : pixels) {
    out.push_back(static_cast<std::uint8_t>(v >> 8));
    out.push_back(static_cast<std::uint8_t>(v & 0xff));
  }
  return out;
}

io::Result<std::unique_ptr<FileDepthSource>> FileDepthSource::open(const FileSourceParams& params) {
  if (params.width == 0 || params.height == 0 || !(params.fps > 0.0)) {
    return io::IoError{EINVAL, "file depth source: width, height and fps must be positive"};
  }
  const std::uintmax_t frame_bytes = std::uintmax_t{2} * params.width * params.height;
  std::error_code ec;
  std::vector<Entry> entries;
  if (fs::is_directory(params.path, ec)) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(params.path, ec)) {
      if (e.is_regular_file(ec)) files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      Entry entry{f, 0, 0, isPgmName(f)};
      if (!entry.pgm) entry.bytes = fs::file_size(f, ec);
      entries.push_back(entry);
    }
  } else if (fs::is_regular_file(params.path, ec)) {
    if (isPgmName(params.path)) {
      entries.push_back({params.path, 0, 0, true});
    } else {
      const std::uintmax_t size = fs::file_size(params.path, ec);
      std::uintmax_t offset = 0;
      for (; offset + frame_bytes <= size; offset += frame_bytes)
        entries.push_back({params.path, offset, frame_bytes, false});
      if (offset < size) entries.push_back({params.path, offset, size - offset, false});
    }
  } else {
    return io::IoError{ENOENT, "file depth source '" + params.path.string() + "'"};
  }
  if (entries.empty()) {
    return io::IoError{ENOENT, "file depth source '" + params.path.string() + "' has no frames"};
  }
  return std::unique_ptr<FileDepthSource>(new FileDepthSource(params, std::move(entries)));
}

FileDepthSource::FileDepthSource(FileSourceParams params, std::vector<Entry> entries)
    : params_(std::move(params)),
      entries_(std::move(entries)),
      period_ns_(static_cast<std::int64_t>(1e9 / params_.fps)) {}

std::string FileDepthSource::describe() const {
  return "file:" + params_.path.string() + " (" + std::to_string(entries_.size()) + " frames)";
}

bool FileDepthSource::load(const Entry& entry, DepthFrame& frame) {
  const std::size_t n = static_cast<std::size_t>(params_.width) * params_.height;
  std::vector<std::uint8_t> bytes;
  if (entry.pgm) {
    // Bounded by the configured frame size: a wrong or growing file cannot exhaust memory.
    auto read = files::readFileBytes(entry.file,
                                     2 * std::uint64_t{n} + files::kDepthPgmHeaderAllowanceBytes);
    if (!read) {
      counters_.last_error = read.error().message("depth frame");
      return false;
    }
    bytes = std::move(read).value();
    std::uint32_t w = 0;
    std::uint32_t h = 0;
    std::string error;
    if (!decodePgm16(bytes, w, h, frame.depth, error)) {
      counters_.last_error = entry.file.string() + ": " + error;
      return false;
    }
    if (w != params_.width || h != params_.height) {
      counters_.last_error = entry.file.string() + ": " + std::to_string(w) + "x" +
                             std::to_string(h) + ", expected " + std::to_string(params_.width) +
                             "x" + std::to_string(params_.height);
      return false;
    }
    return true;
  }
  if (entry.bytes != 2 * n) {
    counters_.last_error = entry.file.string() + ": " + std::to_string(entry.bytes) +
                           " bytes, a frame is " + std::to_string(2 * n);
    return false;
  }
  if (!readBytes(entry.file, entry.offset, entry.bytes, bytes)) {
    counters_.last_error = entry.file.string() + ": cannot read";
    return false;
  }
  frame.depth.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    frame.depth[i] = static_cast<std::uint16_t>(bytes[2 * i] | (bytes[2 * i + 1] << 8));
  }
  return true;
}

FrameStatus FileDepthSource::next(const ReadContext& ctx, DepthFrame& frame) {
  if (!started_) {
    started_ = true;
    next_due_ns_ = ctx.now_ns;
  }
  if (index_ >= entries_.size()) {
    if (!params_.loop) return FrameStatus::EndOfStream;
    index_ = 0;
  }
  if (ctx.now_ns < next_due_ns_) return FrameStatus::NotYet;
  // A stall of more than a period restarts the schedule from now instead of bursting.
  const std::int64_t due = ctx.now_ns >= next_due_ns_ + period_ns_ ? ctx.now_ns : next_due_ns_;
  next_due_ns_ = due + period_ns_;
  const Entry& entry = entries_[index_++];
  if (!load(entry, frame)) {
    ++counters_.rejected;
    return FrameStatus::Rejected;
  }
  frame.width = params_.width;
  frame.height = params_.height;
  frame.stamp_ns = due;
  frame.sequence = sequence_++;
  ++counters_.frames;
  return FrameStatus::Frame;
}

}  // namespace amr::camera_io
