// The fringe CLI's output files, made on the server (issue 21): the CLI
// writes the bytes it receives and links no image library. Each file is
// what `fringe render|sweep|wdf -o OUT` wrote before (pixels, channels,
// attributes; image_file.h says which are now stored uncompressed): EXR and
// TIFF hold the float channels (EXR also the axes as fringe:* attributes),
// PNG is the display image.
#pragma once

#include <string>
#include <vector>

#include "fringe/base/image.h"
#include "fringe/base/status.h"
#include "fringe/v1/fringe.pb.h"

namespace fringe::server {

// Whether a request's `field` (e.g. "fileFormat") may ask for `format`:
// one of `allowed`, and not PNG for a SPECTRAL image. INVALID_ARGUMENT
// naming the field and the formats otherwise.
Status CheckFileFormat(const std::string& format, const std::vector<std::string>& allowed,
                       bool spectral, const std::string& field);

// A rendered image of `scene` as a file: the sensor's axes as attributes
// (fringe:sensorWidth, fringe:sensorHeight, fringe:xFirst, fringe:xPitch
// from the left; fringe:yFirst, fringe:yPitch from the top, negative).
// (Its attributes are set on `image`.)
StatusOr<std::string> RenderFile(const v1::Scene& scene, Image* image, const std::string& format);

// A sweep's planes gathered into the file of SweepRequest.file_format: a
// line scene's carpet (a row a plane; PNG: a figure with both axes and a
// colour bar) or a 2D scene's EXR stack (a subimage a plane).
class SweepFile {
 public:
  SweepFile(const v1::SweepRequest& request, const v1::SweepInfo& info);
  // The next plane (in order).
  void Add(Image plane);
  StatusOr<std::string> Finish();

 private:
  const v1::SweepRequest& request_;
  const v1::SweepInfo& info_;
  bool line_;
  std::vector<Image> planes_;
};

// One plane of a sweep as a folder's PNG (named by output_path.h's
// SweepPlaneName).
StatusOr<std::string> SweepPlanePng(const Image& plane);

// The WDF reply's float data as a file with its axes as attributes
// (fringe:samplesX, xOrigin, xPitch, samplesU, ...): 2D x across and u up;
// 4D the (u, v) tiles of each (x, y) sample, x right and y up.
StatusOr<std::string> WdfFile(const v1::WdfResponse& response, bool four_d,
                              const std::string& format);

}  // namespace fringe::server
