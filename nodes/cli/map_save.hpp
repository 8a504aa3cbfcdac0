#pragma once

#include <CLI/CLI.hpp>

#include <string>

namespace amr::cli {

// amr map save NAME: the current /map as NAME.yaml + NAME.pgm, in Nav2 map_server's format.
struct MapSaveOptions {
  std::string name;           // output path without extension
  std::string topic = "map";  // relative names are from the root, as `amr topic`
  double timeout_s = 10.0;    // 0: wait until Ctrl-C
  bool force = false;         // overwrite existing files
};

// Adds `save` to the `map` subcommand; returns the subcommand (parsed() tells whether it ran).
CLI::App* addMapSave(CLI::App& map, MapSaveOptions& options);
int runMapSave(const MapSaveOptions& options);

}  // namespace amr::cli
