#include "output_path.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <limits>
#include <cstdio>
#include <cstdlib>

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

std::string SweepPlaneName(int index) {
  char name[32];
  std::snprintf(name, sizeof name, "plane-%04d.png", index);
  return name;
}

Status WriteFileAtomically(const std::string& path, std::string_view bytes) {
  ReceivedFile file(path, "", std::numeric_limits<long long>::max());  // our own bytes
  FRINGE_RETURN_IF_ERROR(file.Add(0, bytes, true, static_cast<long long>(bytes.size()), ""));
  return file.Commit();
}

ReceivedFile::ReceivedFile(std::string path, std::string expected_name, long long max_bytes)
    : path_(std::move(path)), expected_name_(std::move(expected_name)), max_bytes_(max_bytes) {}

ReceivedFile::~ReceivedFile() {
  if (fd_ >= 0) close(fd_);
  if (!part_.empty() && !committed_) std::remove(part_.c_str());
}

Status ReceivedFile::Add(long long offset, std::string_view data, bool last, long long size,
                         const std::string& name) {
  const auto lost = [&](const std::string& why) {
    failed_ = true;  // and never committed
    return Status(StatusCode::kDataLoss, "the server's file for " + path_ + ": " + why);
  };
  if (whole_) return lost("a chunk after its last");
  if (name != expected_name_) {
    return lost("named '" + name + "' where '" + expected_name_ + "' was expected");
  }
  if (size < 0 || size > max_bytes_) {
    return lost("a size of " + std::to_string(size) + " bytes, over the " +
                std::to_string(max_bytes_ >> 20) + " MiB a file may have");
  }
  if (size_ >= 0 && size != size_) return lost("its size changed between chunks");
  size_ = size;
  if (offset != received_) return lost("a chunk out of order");
  const long long end = received_ + static_cast<long long>(data.size());
  if (end > size_ || (last && end != size_)) {
    return lost("chunks that do not end at its size (" + std::to_string(end) + " of " +
                std::to_string(size_) + " bytes)");
  }
  if (fd_ < 0) {
    // Created exclusively (no file, and no link, of that name is followed),
    // in the target's folder so that the rename stays on one file system.
    const std::filesystem::path target(path_);
    const std::filesystem::path folder =
        target.parent_path().empty() ? std::filesystem::path(".") : target.parent_path();
    std::string part = (folder / (".fringe-" + target.filename().string() + "-XXXXXX")).string();
    fd_ = mkstemp(part.data());
    if (fd_ < 0) {
      failed_ = true;
      return InternalError("cannot write " + path_ + ": " + std::strerror(errno));
    }
    part_ = std::move(part);
    const mode_t mask = umask(0);
    umask(mask);
    (void)fchmod(fd_, 0666 & ~mask);  // mkstemp's 0600, as a plain file would be
  }
  for (std::size_t at = 0; at < data.size();) {
    const ssize_t n = write(fd_, data.data() + at, data.size() - at);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      failed_ = true;
      return InternalError("cannot write " + path_ + ": " + std::strerror(errno));
    }
    at += static_cast<std::size_t>(n);
  }
  received_ = end;
  whole_ = last;
  return OkStatus();
}

Status ReceivedFile::Commit() {
  if (failed_) {
    return Status(StatusCode::kFailedPrecondition,
                  "the server's file for " + path_ + " was refused: not written");
  }
  if (!whole_) {
    return Status(StatusCode::kFailedPrecondition,
                  "the server's file for " + path_ + " did not arrive whole (" +
                      std::to_string(received_) + " of " + std::to_string(size_) + " bytes)");
  }
  if (close(fd_) != 0) {
    fd_ = -1;
    return InternalError("cannot write " + path_ + ": " + std::strerror(errno));
  }
  fd_ = -1;
  if (std::rename(part_.c_str(), path_.c_str()) != 0) {
    return InternalError("cannot write " + path_ + ": " + std::strerror(errno));
  }
  committed_ = true;
  return OkStatus();
}

}  // namespace fringe
