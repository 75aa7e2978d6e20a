// Scene files as the CLI reads them: SCENE.md's JSON, plus what only a
// client on the user's machine can do, reading an image mask's PNG files
// ("amplitudeFile": "mask.png", "phaseFile") into the scene's bytes.
#pragma once

#include <string>

#include "fringe/base/status.h"
#include "fringe/v1/fringe.pb.h"

namespace fringe::client {

// Parses `path` into `scene` and reads every image mask's amplitudeFile and
// phaseFile (relative paths from the scene file's folder) into amplitude and
// phase. Errors (INVALID_ARGUMENT, NOT_FOUND) name the file and the field:
// an unreadable scene or PNG, invalid JSON, a file given beside its bytes.
Status ReadSceneFile(const std::string& path, v1::Scene* scene);

// A sweep file: {"scene": {...}, "axis": {...}} (a SweepRequest), or a bare
// scene (no axis: the caller gives it). Masks' files read as above.
Status ReadSweepFile(const std::string& path, v1::SweepRequest* request);

}  // namespace fringe::client
