#pragma once

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace amr::launch {

// Thrown at start-up for malformed launch files and unusable descriptions. what() is all
// messages joined by newlines; each one starts with "file:line:column: ".
class LaunchError : public std::runtime_error {
 public:
  explicit LaunchError(std::vector<std::string> errors);
  explicit LaunchError(const std::string& error) : LaunchError(std::vector<std::string>{error}) {}
  const std::vector<std::string>& errors() const noexcept { return errors_; }

 private:
  std::vector<std::string> errors_;
};

struct NodeDescription {
  // Plain name: looked up in LauncherOptions::exec_dir. Absolute path: used as is. A relative path
  // with a '/' is resolved against the launch file's directory by the parser.
  std::string executable;
  std::string name;         // defaults to the executable's file name
  std::string ns;           // "" or "/a/b" (normalised: leading '/', no trailing '/')
  std::string params_file;  // absolute after parsing (relative paths: against the launch file dir)
  // "key" -> value text as passed in "--param key:=value" (nested maps flattened as "a.b").
  std::vector<std::pair<std::string, std::string>> parameters;
  std::vector<std::string> args;
  std::vector<std::pair<std::string, std::string>> env;  // added to / overriding the launcher's
  bool respawn = false;
  double respawn_delay_s = 1.0;  // initial back-off, doubled per consecutive crash
  bool required = false;         // its exit stops the whole launch
  int line = 0;                  // 1-based line of the entry in the launch file, 0 if unknown

  std::string fullName() const;  // "/ns/name" or "/name"
};

struct LaunchDescription {
  std::string source;  // launch file path (or a label) used in messages
  std::vector<NodeDescription> nodes;
  std::optional<double> grace_period_s;  // SIGTERM -> SIGKILL delay
};

// Parses and validates; throws LaunchError listing every problem found.
LaunchDescription parseLaunchFile(const std::filesystem::path& file);
// `source` labels messages; relative paths in the text resolve against `base_dir`.
LaunchDescription parseLaunchString(std::string_view yaml, const std::string& source,
                                    const std::filesystem::path& base_dir);

// Sets one parameter of one node from "NODE:KEY:=VALUE" (`amr launch --param`): NODE is a node's
// name or full name, KEY a parameter name; replaces the launch file's value of KEY or adds it
// last. Throws LaunchError when the text is malformed or no node has that name.
void applyParameterOverride(LaunchDescription& description, std::string_view spec);

// Argument vector (without argv[0]) a node is started with:
// --name N [--namespace NS] [--params-file F] [--param k:=v]... args...
std::vector<std::string> nodeArguments(const NodeDescription& node);

}  // namespace amr::launch
