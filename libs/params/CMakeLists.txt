# YAML parameters into plain structs. yaml-cpp stays private: the public header has no YAML.
# Debian 12's yaml-cpp 0.7 exports the plain target name `yaml-cpp` (no namespace).
amr_add_library(amr_params
  SOURCES src/format.cpp src/registry.cpp src/loader.cpp
  PRIVATE_DEPS amr::amr_files yaml-cpp
)
