#include "amr/control/factory.hpp"

#include <stdexcept>

namespace amr::control {

std::vector<std::string> ControllerConfig::validate() const {
  std::vector<std::string> errors = common.validate();
  std::vector<std::string> more;
  switch (algorithm) {
    case Algorithm::kDapf:
      more = dapf.validate();
      break;
    case Algorithm::kApf:
      more = apf.validate();
      break;
    case Algorithm::kDwa:
      more = dwa.validate();
      break;
  }
  errors.insert(errors.end(), more.begin(), more.end());
  return errors;
}

std::optional<Algorithm> parseAlgorithm(std::string_view name) {
  for (const Algorithm a : {Algorithm::kDapf, Algorithm::kApf, Algorithm::kDwa}) {
    if (name == toString(a)) return a;
  }
  return std::nullopt;
}

std::unique_ptr<Controller> makeController(const ControllerConfig& config) {
  const auto errors = config.validate();
  if (!errors.empty()) throw std::invalid_argument("controller: " + errors.front());
  switch (config.algorithm) {
    case Algorithm::kDapf:
      return std::make_unique<DapfController>(config.common, config.dapf);
    case Algorithm::kApf:
      return std::make_unique<ApfController>(config.common, config.apf);
    case Algorithm::kDwa:
      return std::make_unique<DwaController>(config.common, config.dwa);
  }
  throw std::invalid_argument("controller: unknown algorithm");
}

}  // namespace amr::control
