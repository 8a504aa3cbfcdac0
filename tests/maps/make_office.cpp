// Writes the office map: amr_make_office <output basename>, e.g.
//   amr_make_office config/maps/office   -> office.yaml + office.pgm
#include <exception>
#include <iostream>

#include "amr/maps/map_io.hpp"
#include "office_layout.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: " << argv[0] << " <output basename>\n";
    return 2;
  }
  try {
    const auto files = amr::maps::saveMap(amr::maps::office::buildGrid(), argv[1],
                                          amr::maps::office::saveParams());
    std::cout << "wrote " << files.yaml_path.string() << " and " << files.image_path.string()
              << "\n";
  } catch (const std::exception& e) {
    std::cerr << "amr_make_office: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
