#include "amr/tf_ros/point_cloud.hpp"

#include <cmath>
#include <cstring>

#include "amr/dds/sequence.hpp"
#include "amr/runtime/time.hpp"

namespace amr::tf_ros {

std::string_view toString(CloudStatus status) {
  switch (status) {
    case CloudStatus::kOk:
      return "ok";
    case CloudStatus::kNoXyz:
      return "no_xyz_float32";
    case CloudStatus::kBigEndian:
      return "big_endian";
    case CloudStatus::kBadSize:
      return "bad_size";
  }
  return "unknown";
}

CloudStatus fromMsg(const msg::PointCloud2& m, Cloud& out) {
  out.frame_id = std::string(dds::view(m.header.frame_id));
  out.stamp_ns = toNanoseconds(m.header.stamp);
  out.points.clear();
  out.non_finite = 0;
  if (m.is_bigendian) return CloudStatus::kBigEndian;
  std::uint32_t offset[3] = {0, 0, 0};
  bool found[3] = {false, false, false};
  constexpr std::string_view kNames[3] = {"x", "y", "z"};
  for (const auto& f : dds::view(m.fields)) {
    for (int k = 0; k < 3; ++k) {
      if (dds::view(f.name) != kNames[k]) continue;
      if (f.datatype != msg::PointFieldConstants::FLOAT32 || f.count < 1)
        return CloudStatus::kNoXyz;
      offset[k] = f.offset;
      found[k] = true;
    }
  }
  if (!found[0] || !found[1] || !found[2]) return CloudStatus::kNoXyz;
  for (const std::uint32_t o : offset) {
    if (static_cast<std::uint64_t>(o) + sizeof(float) > m.point_step) return CloudStatus::kNoXyz;
  }
  const auto data = dds::view(m.data);
  if (m.point_step == 0 ||
      static_cast<std::uint64_t>(m.row_step) < static_cast<std::uint64_t>(m.width) * m.point_step ||
      static_cast<std::uint64_t>(data.size()) < static_cast<std::uint64_t>(m.row_step) * m.height)
    return CloudStatus::kBadSize;
  out.points.reserve(static_cast<std::size_t>(m.width) * m.height);
  for (std::size_t row = 0; row < m.height; ++row) {
    const std::uint8_t* base = data.data() + row * m.row_step;
    for (std::size_t i = 0; i < m.width; ++i) {
      const std::uint8_t* point = base + i * m.point_step;
      float v[3];
      for (int k = 0; k < 3; ++k)
        std::memcpy(&v[k], point + offset[k], sizeof(float));
      if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) {
        ++out.non_finite;
        continue;
      }
      out.points.emplace_back(v[0], v[1], v[2]);
    }
  }
  return CloudStatus::kOk;
}

}  // namespace amr::tf_ros
