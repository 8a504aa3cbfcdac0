// The size limit of every kind of file we read, in one place (docs/architecture.md, "Files we
// read"). A file over its limit is refused with a message; the read never allocates more than
// limit + 1 bytes. The limits are far above any real file of the kind, and low enough that a
// wrong path (a log, a disk image, /dev/zero) fails at once instead of exhausting memory.
#pragma once

#include <cstdint>

namespace amr::files {

inline constexpr std::uint64_t kKiB = 1024;
inline constexpr std::uint64_t kMiB = 1024 * kKiB;

// YAML written by hand: our largest (config/launch, config/params) are a few KiB.
inline constexpr std::uint64_t kMaxLaunchFileBytes = 1 * kMiB;
inline constexpr std::uint64_t kMaxParamsFileBytes = 1 * kMiB;
inline constexpr std::uint64_t kMaxScenarioFileBytes = 1 * kMiB;
// A map_server map YAML has seven keys.
inline constexpr std::uint64_t kMaxMapYamlBytes = 1 * kMiB;
// A ROS camera_info YAML is under 1 KiB.
inline constexpr std::uint64_t kMaxCameraInfoFileBytes = 1 * kMiB;
// Generated (xacro) URDF of large robots reaches some hundred KiB; meshes are separate files.
inline constexpr std::uint64_t kMaxUrdfFileBytes = 4 * kMiB;
// The map image (PGM or PNG). A binary 8-bit PGM of 8192 x 8192 cells (410 m a side at 5 cm)
// is 64 MiB, an ASCII PGM of 4000 x 4000 about 64 MB; PNG is smaller. The decoded grid is as
// large again, so this also bounds the memory a map costs.
inline constexpr std::uint64_t kMaxMapImageBytes = 128 * kMiB;
// A recorded depth frame (PGM, camera playback) is 2 bytes a pixel of the configured size plus
// its header; this is the allowance for the header and comments.
inline constexpr std::uint64_t kDepthPgmHeaderAllowanceBytes = 4 * kKiB;

}  // namespace amr::files
