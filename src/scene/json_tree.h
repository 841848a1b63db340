// A JSON document as a compact tree that remembers where each value starts, so that
// every error about it, semantic ones included, can name its line and column.
// nlohmann-json does the lexing and the syntax checks, through its SAX interface.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/error.h"

namespace rowtrace {

enum class JsonKind : uint8_t { kNull, kBool, kNumber, kString, kArray, kObject, kKey };

// One JSON value (or object key), stored in document order: a container's descendants
// follow it, up to index `end`.
struct JsonNode {
  uint64_t offset = 0;  // byte offset of the value's first character
  double number = 0;    // numbers; booleans as 0 or 1
  float number_f = 0;   // numbers rounded once from their decimal text
  uint32_t end = 0;     // one past the last node inside this one
  uint32_t aux = 0;     // arrays: elements; objects: members; strings, keys: index in strings
  JsonKind kind = JsonKind::kNull;
  bool integer = false;  // the number was written without fraction or exponent
};

struct JsonDocument {
  std::vector<JsonNode> nodes;
  std::vector<std::string> strings;
};

// Parses `text`, read from `path`; throws InputError at the line and column of the first
// syntax error, or of a value past the nesting or size limits.
JsonDocument ParseJsonTree(const std::string& path, const std::string& text);

// "a number", "an object", ... for messages.
const char* KindName(JsonKind kind);

// Whether `c` can be part of a number's text.
bool IsJsonNumberChar(char c);

// The line and column (in characters) of byte `offset` of `text`.
FileLoc JsonLocation(const std::string& path, const std::string& text, uint64_t offset);

}  // namespace rowtrace
