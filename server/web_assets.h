// Files the HTTP gateway serves from the binary itself (generated at build
// time from server/web/ and examples/ by server/embed_assets.cmake), so the
// dashboard needs nothing at run time.
#pragma once

#include <span>
#include <string_view>

namespace fringe::server {

struct WebAsset {
  const char* path;          // "/" (index.html), "/dashboard.js", ...; for examples the name
  const char* content_type;  // "text/html; charset=utf-8", ...
  std::string_view body;
};

std::span<const WebAsset> WebAssets();
// examples/*.json by name ("slit", "talbot-binary-grating", ...).
std::span<const WebAsset> ExampleScenes();

}  // namespace fringe::server
