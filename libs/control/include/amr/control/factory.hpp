#pragma once

// One configuration for every algorithm, and the one place that builds the chosen controller
// (the node's `algorithm` parameter: dapf, apf or dwa).

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "amr/control/controller.hpp"
#include "amr/control/dwa.hpp"
#include "amr/control/potential_field.hpp"

namespace amr::control {

struct ControllerConfig {
  Algorithm algorithm = Algorithm::kDapf;
  ControllerParams common;
  DapfParams dapf;
  ApfParams apf;
  DwaParams dwa;

  /// The common parameters and the chosen algorithm's.
  std::vector<std::string> validate() const;
};

std::optional<Algorithm> parseAlgorithm(std::string_view name);

/// Throws std::invalid_argument when config.validate() reports errors.
std::unique_ptr<Controller> makeController(const ControllerConfig& config);

}  // namespace amr::control
