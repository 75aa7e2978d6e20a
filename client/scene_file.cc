#include "scene_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "json.h"

namespace fringe::client {
namespace {

StatusOr<std::string> ReadBytes(const std::filesystem::path& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return Status(errno == ENOENT ? StatusCode::kNotFound : StatusCode::kInvalidArgument,
                  "cannot read " + what + " " + path.string() + ": " + std::strerror(errno));
  }
  std::stringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

// One file field of a mask into its bytes field.
Status Inline(std::string* file, std::string* bytes, const std::string& field,
              const std::filesystem::path& dir) {
  if (file->empty()) return OkStatus();
  if (!bytes->empty()) {
    return InvalidArgumentError(field + "File and " + field + " are both given: keep one");
  }
  const std::filesystem::path path = dir / *file;  // an absolute file replaces dir
  FRINGE_ASSIGN_OR_RETURN(*bytes, ReadBytes(path, field + "File"));
  file->clear();
  return OkStatus();
}

Status InlineMask(v1::Grating* g, const std::string& at, const std::filesystem::path& dir) {
  if (!g->has_image()) return OkStatus();
  v1::ImageMask* m = g->mutable_image();
  FRINGE_RETURN_IF_ERROR(
      Inline(m->mutable_amplitude_file(), m->mutable_amplitude(), at + ".image.amplitude", dir));
  return Inline(m->mutable_phase_file(), m->mutable_phase(), at + ".image.phase", dir);
}

// Every image mask's files of `scene` read into its bytes.
Status InlineMasks(v1::Scene* scene, const std::filesystem::path& dir) {
  if (scene->has_grating())
    FRINGE_RETURN_IF_ERROR(InlineMask(scene->mutable_grating(), "grating", dir));
  for (int i = 0; i < scene->elements_size(); ++i) {
    v1::Element* e = scene->mutable_elements(i);
    if (e->has_grating()) {
      FRINGE_RETURN_IF_ERROR(
          InlineMask(e->mutable_grating(), "elements[" + std::to_string(i) + "].grating", dir));
    }
  }
  return OkStatus();
}

}  // namespace

Status ReadSceneFile(const std::string& path, v1::Scene* scene) {
  FRINGE_ASSIGN_OR_RETURN(const std::string text, ReadBytes(path, "scene file"));
  if (const std::string error = v1::ParseJson(text, scene); !error.empty()) {
    return InvalidArgumentError(path + " is not a valid scene: " + error);
  }
  return InlineMasks(scene, std::filesystem::path(path).parent_path());
}

Status ReadSweepFile(const std::string& path, v1::SweepRequest* request) {
  FRINGE_ASSIGN_OR_RETURN(const std::string text, ReadBytes(path, "sweep file"));
  v1::SweepRequest parsed;
  if (v1::ParseJson(text, &parsed).empty() && parsed.has_scene()) {
    *request = std::move(parsed);
    return InlineMasks(request->mutable_scene(), std::filesystem::path(path).parent_path());
  }
  // A bare scene (the axis then comes from the command line).
  request->clear_axis();
  return ReadSceneFile(path, request->mutable_scene());
}

}  // namespace fringe::client
