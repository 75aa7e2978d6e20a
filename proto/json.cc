#include "json.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <optional>
#include <regex>
#include <string_view>
#include <vector>

#include "fringe/base/nearest_name.h"

namespace fringe::v1 {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;

// A field of `d` by its proto name or its JSON (lowerCamel) name.
const FieldDescriptor* FieldOf(const Descriptor* d, const std::string& name) {
  if (d == nullptr) return nullptr;
  if (const FieldDescriptor* f = d->FindFieldByName(name)) return f;
  return d->FindFieldByCamelcaseName(name);
}

std::vector<std::string> Split(const std::string& path) {
  std::vector<std::string> parts;
  std::size_t at = 0;
  while (at <= path.size() && !path.empty()) {
    const std::size_t dot = path.find('.', at);
    parts.push_back(path.substr(at, dot == std::string::npos ? std::string::npos : dot - at));
    if (dot == std::string::npos) break;
    at = dot + 1;
  }
  return parts;
}

// A path of the parser's ("sensor.pixels_x", "elements[1].focal_length")
// as the user wrote it ("sensor.pixelsX"), and the message type at its end
// (for a field of message type; else its parent's), with the last field.
struct Located {
  std::string json_path;
  const Descriptor* parent = nullptr;      // the message holding the last field
  const FieldDescriptor* field = nullptr;  // the last field (null for the root)
};

Located Locate(const Descriptor* root, const std::string& path) {
  Located l;
  l.parent = root;
  const Descriptor* d = root;
  for (const std::string& part : Split(path)) {
    const std::size_t bracket = part.find('[');
    const std::string name = part.substr(0, bracket);
    const std::string index = bracket == std::string::npos ? "" : part.substr(bracket);
    const FieldDescriptor* f = FieldOf(d, name);
    l.json_path += (l.json_path.empty() ? "" : ".") + (f ? f->json_name() : name) + index;
    l.parent = d;
    l.field = f;
    d = f != nullptr ? f->message_type() : nullptr;
  }
  return l;
}

// The keys of the JSON object at `path` in the user's text (each step's
// key matched in either spelling), or nullopt where there is none. A small
// scanner of our own: protobuf's Struct maps, read from code built with
// ThreadSanitizer, crash on the library's (uninstrumented) layout.
class KeyScanner {
 public:
  explicit KeyScanner(const std::string& text) : s_(text) {}

  std::optional<std::vector<std::string>> KeysAt(const Descriptor* d, const std::string& path) {
    at_ = 0;
    for (const std::string& part : Split(path)) {
      const FieldDescriptor* f = FieldOf(d, part);
      if (f == nullptr || part.find('[') != std::string::npos || !Into(*f)) return std::nullopt;
      d = f->message_type();
    }
    std::vector<std::string> keys;
    if (!Members([&](const std::string& key) {
          keys.push_back(key);
          return Skip();
        })) {
      return std::nullopt;
    }
    return keys;
  }

 private:
  void Space() {
    while (at_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[at_]))) ++at_;
  }
  bool Eat(char c) {
    Space();
    if (at_ >= s_.size() || s_[at_] != c) return false;
    ++at_;
    return true;
  }
  bool String(std::string* out) {
    Space();
    if (at_ >= s_.size() || s_[at_] != '"') return false;
    for (++at_; at_ < s_.size() && s_[at_] != '"'; ++at_) {
      if (s_[at_] == '\\') ++at_;
      if (out != nullptr && at_ < s_.size()) out->push_back(s_[at_]);
    }
    return at_++ < s_.size();
  }
  // Each member of the object here: on(key) reads (or skips) its value.
  template <class On>
  bool Members(On on) {
    if (!Eat('{')) return false;
    if (Eat('}')) return true;
    do {
      std::string key;
      if (!String(&key) || !Eat(':') || !on(key)) return false;
    } while (Eat(','));
    return Eat('}');
  }
  // Into the object value of field f (the last such member, as protobuf reads).
  bool Into(const FieldDescriptor& f) {
    std::size_t found = std::string::npos;
    if (!Members([&](const std::string& key) {
          if (key == f.json_name() || key == f.name()) {
            Space();
            found = at_;
          }
          return Skip();
        })) {
      return false;
    }
    if (found == std::string::npos) return false;
    at_ = found;
    return true;
  }
  bool Skip() {
    Space();
    if (at_ >= s_.size()) return false;
    if (s_[at_] == '"') return String(nullptr);
    if (s_[at_] == '{') return Members([&](const std::string&) { return Skip(); });
    if (s_[at_] == '[') {
      ++at_;
      if (Eat(']')) return true;
      do {
        if (!Skip()) return false;
      } while (Eat(','));
      return Eat(']');
    }
    const std::size_t start = at_;
    while (at_ < s_.size() &&
           std::string_view(",}] \t\r\n").find(s_[at_]) == std::string_view::npos) {
      ++at_;
    }
    return at_ > start;
  }

  const std::string& s_;
  std::size_t at_ = 0;
};

std::string List(const std::vector<std::string>& names, const char* last = " or ") {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    out += (i == 0 ? "" : i + 1 == names.size() ? last : ", ") + names[i];
  }
  return out;
}

std::string Where(const std::string& json_path) {
  return json_path.empty() ? "the top level" : json_path;
}

// The parser's message in the words of the user's JSON; "" where it is
// none of the forms below (the parser's own message is then kept).
std::string Explain(const std::string& json, const Descriptor* root, const std::string& text) {
  std::smatch m;
  static const std::regex kEnum(
      R"(^\(([\w.\[\]]*)\): invalid value (.*) for type type\.googleapis\.com/([\w.]+)$)");
  static const std::regex kScalar(
      R"(^\(([\w.\[\]]*)\): invalid value (.*) for type TYPE_([A-Z0-9]+)$)");
  static const std::regex kOneof(
      R"(^\(([\w.\[\]]*)\): invalid value oneof field '(\w+)' is already set\. Cannot set '(\w+)' for type oneof$)");
  static const std::regex kUnknown(R"(^(?:\(([\w.\[\]]*)\) )?([^:]+): Cannot find field\.$)");
  static const std::regex kNotList(
      R"(^(?:\(([\w.\[\]]*)\) )?([^:]+): Proto field is not repeating, cannot start list\.$)");
  if (std::regex_match(text, m, kEnum)) {
    const Located at = Locate(root, m[1]);
    const auto* pool = google::protobuf::DescriptorPool::generated_pool();
    if (pool->FindMessageTypeByName(m[3]) != nullptr) {
      return at.json_path + " must be an object ({...}), got " + m[2].str();
    }
    const auto* type = pool->FindEnumTypeByName(m[3]);
    if (type == nullptr) return "";
    std::vector<std::string> values;
    for (int i = 0; i < type->value_count(); ++i)
      values.push_back("\"" + type->value(i)->name() + "\"");
    return at.json_path + " must be " + List(values) + ", got " + m[2].str();
  }
  if (std::regex_match(text, m, kScalar)) {
    const Located at = Locate(root, m[1]);
    const std::string type = m[3], value = m[2];
    if (type == "INT32" || type == "INT64" || type == "UINT32" || type == "UINT64") {
      const bool is_unsigned = type[0] == 'U';
      const std::string bits = type.substr(is_unsigned ? 4 : 3);
      char* end = nullptr;
      const double v = std::strtod(value.c_str(), &end);
      const bool number = end != value.c_str() && *end == '\0';
      if (number && std::isfinite(v) && v == std::floor(v)) {
        return at.json_path + " must be " + (is_unsigned ? "a non-negative " : "a ") + bits +
               "-bit integer, got " + value + " (out of its range)";
      }
      return at.json_path + " must be " + (is_unsigned ? "a non-negative integer" : "an integer") +
             ", got " + value;
    }
    if (type == "DOUBLE" || type == "FLOAT")
      return at.json_path + " must be a number, got " + value;
    if (type == "BOOL") return at.json_path + " must be true or false, got " + value;
    if (type == "STRING") return at.json_path + " must be a string, got " + value;
    return "";
  }
  if (std::regex_match(text, m, kOneof)) {
    const Located at = Locate(root, m[1]);
    const Descriptor* d = at.field != nullptr ? at.field->message_type() : root;
    const auto* oneof = d != nullptr ? d->FindOneofByName(m[2]) : nullptr;
    if (oneof == nullptr) return "";
    std::vector<std::string> given, kinds;
    const std::optional<std::vector<std::string>> keys = KeyScanner(json).KeysAt(root, m[1]);
    const auto written = [&](const FieldDescriptor* f) {
      return keys && std::any_of(keys->begin(), keys->end(), [&](const std::string& k) {
               return k == f->json_name() || k == f->name();
             });
    };
    for (int i = 0; i < oneof->field_count(); ++i) {
      const FieldDescriptor* f = oneof->field(i);
      kinds.push_back(f->json_name());
      if (written(f)) given.push_back(f->json_name());
    }
    const std::string which = at.json_path.empty() ? "" : at.json_path + " ";
    return "give one " + which + std::string(m[2]) + ", got " +
           (given.size() >= 2 ? List(given, " and ") : "two") + " (one of " + List(kinds) + ")";
  }
  if (std::regex_match(text, m, kNotList)) {
    const std::string path = m[1].matched ? m[1].str() + "." + m[2].str() : m[2].str();
    return Locate(root, path).json_path + " takes one value, not a list";
  }
  if (std::regex_match(text, m, kUnknown)) {
    const std::string path = m[1].matched ? m[1].str() : "";
    const Located at = Locate(root, path);
    const Descriptor* d = path.empty() ? root : at.field ? at.field->message_type() : nullptr;
    if (d == nullptr) return "";
    const std::string name = m[2];
    std::vector<std::string> plain, kinds;
    for (int i = 0; i < d->field_count(); ++i) {
      const FieldDescriptor* f = d->field(i);
      (f->real_containing_oneof() != nullptr ? kinds : plain).push_back(f->json_name());
    }
    std::vector<std::string> all = plain;
    all.insert(all.end(), kinds.begin(), kinds.end());
    // A request's scene posted bare: its fields belong inside "scene" (or,
    // beside a "scene", that one field does).
    const std::optional<std::vector<std::string>> top = KeyScanner(json).KeysAt(d, "");
    const bool has_wrapper = top && std::find(top->begin(), top->end(), "scene") != top->end();
    for (int i = 0; path.empty() && i < d->field_count(); ++i) {
      const FieldDescriptor* f = d->field(i);
      if (f->message_type() != nullptr && FieldOf(f->message_type(), name) != nullptr) {
        if (has_wrapper) {
          return "\"" + name + "\" belongs inside \"" + f->json_name() +
                 "\", beside its other fields";
        }
        return "\"" + name + "\" is a field of \"" + f->json_name() +
               "\", not of the request: the body is {\"" + f->json_name() + "\": {...}" +
               (d->field_count() > 1 ? ", ...}" : "}");
      }
    }
    std::string out =
        Where(at.json_path) + " has no field \"" + name + "\"" + fringe::DidYouMean(name, all);
    if (!kinds.empty() && plain.empty()) {
      out += " (the kinds of " + Where(at.json_path) + ": " + List(kinds) + ")";
    } else {
      out += " (its fields: " + List(all) + ")";
    }
    return out;
  }
  if (text.ends_with("Root element must be a message.")) {
    return "the top level must be a JSON object ({...})";
  }
  return "";
}

}  // namespace

std::string ParseJson(const std::string& json, google::protobuf::Message* message) {
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  const auto status = google::protobuf::util::JsonStringToMessage(json, message, options);
  if (status.ok()) return "";
  std::string text(status.message());
  if (text.empty()) return "invalid JSON";
  if (const std::string explained = Explain(json, message->GetDescriptor(), text);
      !explained.empty()) {
    return explained;
  }
  // A syntax error comes with the text around it and a caret line: its
  // first line. Other messages are the parser's as they are.
  if (text.find('\n') == std::string::npos) return text;
  return "invalid JSON: " + text.substr(0, text.find('\n'));
}

std::string ToJson(const google::protobuf::Message& message, bool all_fields) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.always_print_primitive_fields = all_fields;
  std::string out;
  (void)google::protobuf::util::MessageToJsonString(message, &out, options);
  return out;
}

}  // namespace fringe::v1
