#include "output_path.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace fringe {

std::string OutputExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext;
}

Status CheckOutputPath(const std::string& path, bool spectral,
                       const std::vector<std::string>& known) {
  const std::string ext = OutputExtension(path);
  if (std::find(known.begin(), known.end(), ext) == known.end()) {
    std::string list;
    for (std::size_t i = 0; i < known.size(); ++i)
      list += (i == 0 ? "" : i + 1 == known.size() ? " or " : ", ") + known[i];
    return InvalidArgumentError("output " + path + ": the extension must be " + list +
                                (ext.empty() ? " (it has none)" : ", got " + ext));
  }
  if (spectral && ext == ".png") {
    return InvalidArgumentError(
        "output " + path +
        ": a SPECTRAL image has one channel per wavelength, which PNG cannot hold; write .exr "
        "or .tif, or set the scene's output to RGB or INTENSITY");
  }
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  const std::filesystem::path folder = parent.empty() ? std::filesystem::path(".") : parent;
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) {
    return InvalidArgumentError("output " + path + ": the folder " + folder.string() +
                                " does not exist");
  }
  if (access(folder.c_str(), W_OK | X_OK) != 0) {
    return InvalidArgumentError("output " + path + ": the folder " + folder.string() +
                                " is not writable");
  }
  return OkStatus();
}

Status WriteFileAtomically(const std::string& path, std::string_view bytes) {
  const std::filesystem::path target(path);
  const std::filesystem::path part =
      target.parent_path() / (".fringe-" + std::to_string(getpid()) + "-" +
                              target.filename().string() + ".part");
  std::ofstream f(part, std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  f.close();
  std::error_code ec;
  if (!f) {
    const int error = errno;
    std::filesystem::remove(part, ec);
    return InternalError("cannot write " + path + ": " + std::strerror(error));
  }
  std::filesystem::rename(part, target, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(part, ignored);
    return InternalError("cannot write " + path + ": " + ec.message());
  }
  return OkStatus();
}

}  // namespace fringe
