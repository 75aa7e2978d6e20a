// proto3 JSON for the fringe.v1 messages (SCENE.md's format): parsing
// accepts the lowerCamelCase JSON names and the snake_case proto names;
// an unknown field is an error that names it.
#pragma once

#include <google/protobuf/message.h>

#include <string>

namespace fringe::v1 {

// Returns "" on success, else the parser's message (e.g. "invalid JSON in
// fringe.v1.Scene @ distance: ...").
std::string ParseJson(const std::string& json, google::protobuf::Message* message);

// Pretty-printed JSON with lowerCamelCase names; fields at their defaults
// are printed too when `all_fields`.
std::string ToJson(const google::protobuf::Message& message, bool all_fields = false);

}  // namespace fringe::v1
