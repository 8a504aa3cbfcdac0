// ROS 2 name resolution: node namespaces prefix relative topic names, and a ROS topic /a/b goes
// on the wire as DDS topic rt/a/b.
#pragma once

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace amr {

// An invalid topic name or namespace, typically from a parameter or the command line: a
// configuration error (exit code 2 when a node starts), not a programming one.
class InvalidNameError : public std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// Checks a ROS name (topic or namespace): '/'-separated tokens of [A-Za-z0-9_], no token
// starting with a digit, no '//' and no trailing '/'. `~` is allowed as the first token.
bool isValidName(std::string_view name);

// "/" or "/robot1" (leading slash added, trailing slash removed). Throws InvalidNameError.
std::string normalizeNamespace(std::string_view ns);

// Resolves `name` for a node: absolute names stay, relative ones get the namespace, "~/x"
// becomes <ns>/<node>/x; `remaps` (resolved from -> to) is applied afterwards.
// Throws InvalidNameError on an invalid name.
std::string resolveTopicName(std::string_view name, std::string_view node_namespace,
                             std::string_view node_name,
                             const std::map<std::string, std::string>& remaps = {});

// "/scan" -> "rt/scan" (ROS 2 topic prefix).
std::string toDdsTopicName(std::string_view ros_name);
// "rt/scan" -> "/scan"; nullopt for DDS topics that are not ROS topics.
std::optional<std::string> fromDdsTopicName(std::string_view dds_name);

// "sensor_msgs::msg::dds_::LaserScan_" -> "sensor_msgs/msg/LaserScan" (input returned as is
// when it does not follow the ROS 2 pattern).
std::string rosTypeName(std::string_view dds_type_name);

}  // namespace amr
