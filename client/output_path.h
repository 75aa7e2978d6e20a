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

// The server makes files of at most this many bytes of pixels (a render's
// or a sweep's; over it, RESOURCE_EXHAUSTED before any work: ask for .f32),
// and the CLI takes files of at most that plus room for their headers.
inline constexpr long long kMaxServedFileBytes = 1LL << 30;
inline constexpr long long kMaxReceivedFileBytes = kMaxServedFileBytes + (64LL << 20);

// A sweep's plane file in a folder: "plane-0003.png" (the server names it,
// the CLI expects it).
std::string SweepPlaneName(int index);

// A file the server makes, received chunk by chunk and written as it comes
// to a temporary file in the target's folder (created exclusively, with
// mkstemp), renamed over the target by Commit once whole; an unfinished
// one's temporary is removed. Every chunk is checked: offsets contiguous,
// one size and one name throughout (the name the caller expects), the size
// within kMaxReceivedFileBytes, the last chunk ending at the size.
class ReceivedFile {
 public:
  // max_bytes: the largest size accepted (a known size, e.g. a .f32's
  // floats, needs no cap).
  ReceivedFile(std::string path, std::string expected_name = "",
               long long max_bytes = kMaxReceivedFileBytes);
  ~ReceivedFile();
  ReceivedFile(const ReceivedFile&) = delete;
  ReceivedFile& operator=(const ReceivedFile&) = delete;

  // DATA_LOSS saying what is wrong with the chunk; INTERNAL where the
  // temporary file cannot be made or written.
  Status Add(long long offset, std::string_view data, bool last, long long size,
             const std::string& name);
  bool started() const { return fd_ >= 0 || received_ > 0; }
  bool whole() const { return whole_; }
  // Renames the whole file over the path (FAILED_PRECONDITION if not whole,
  // or after any refused chunk).
  Status Commit();

 private:
  std::string path_, expected_name_, part_;
  int fd_ = -1;
  long long max_bytes_, received_ = 0, size_ = -1;
  bool whole_ = false, committed_ = false, failed_ = false;
};

}  // namespace fringe
