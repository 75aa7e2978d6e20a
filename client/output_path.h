// Output paths, without an image library (the thin CLI's half of
// image_file.h): extensions, the checks made before any request, and
// writing received bytes whole.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "fringe/base/status.h"

namespace fringe {

// The image files the CLI writes (the server encodes them; image_file.h).
inline const std::vector<std::string> kImageExtensions = {".exr", ".tif", ".tiff", ".png"};

// `path`'s extension, lower-cased (".exr"; "" where it has none).
std::string OutputExtension(const std::string& path);

// Whether an output can be written to `path`, checked before any request:
// its extension one of `known` (e.g. kImageExtensions and ".f32"), PNG not
// for a SPECTRAL image (a channel per wavelength), its folder there and
// writable. INVALID_ARGUMENT saying what to change.
Status CheckOutputPath(const std::string& path, bool spectral,
                       const std::vector<std::string>& known);

// `bytes` to `path` through a temporary file in the same folder, renamed
// over `path` only once whole: a failed write leaves what was there.
// INTERNAL naming the path and the reason where it cannot.
Status WriteFileAtomically(const std::string& path, std::string_view bytes);

}  // namespace fringe
