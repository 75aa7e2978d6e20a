// Writes the image-mask cases (mask_cases.h) as the CLI's user has them:
// for case k, mask-k-amplitude.png and/or mask-k-phase.png, mask-k.json
// naming them by amplitudeFile / phaseFile (relative paths), and twin-k.json
// with the built-in grating. cli_test.sh renders each pair through the CLI.
// Usage: fringe_mask_fixtures DIR   (prints the number of cases)
#include <fstream>
#include <iostream>

#include "json.h"
#include "mask_cases.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: fringe_mask_fixtures DIR\n";
    return 2;
  }
  const std::string dir = argv[1];
  const auto write = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(dir + "/" + name, std::ios::binary) << bytes;
  };
  const std::vector<fringe::testing::MaskCase> cases = fringe::testing::MaskCases();
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const std::string id = std::to_string(k);
    fringe::v1::Scene mask = cases[k].mask;
    fringe::v1::ImageMask* m = mask.mutable_grating()->mutable_image();
    m->clear_amplitude();
    m->clear_phase();
    if (!cases[k].amplitude_png.empty()) {
      write("mask-" + id + "-amplitude.png", cases[k].amplitude_png);
      m->set_amplitude_file("mask-" + id + "-amplitude.png");
    }
    if (!cases[k].phase_png.empty()) {
      write("mask-" + id + "-phase.png", cases[k].phase_png);
      m->set_phase_file("mask-" + id + "-phase.png");
    }
    write("mask-" + id + ".json", fringe::v1::ToJson(mask));
    write("twin-" + id + ".json", fringe::v1::ToJson(cases[k].twin));
  }
  std::cout << cases.size() << "\n";
  return 0;
}
