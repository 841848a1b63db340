#include "scene/json_tree.h"

#include <algorithm>
#include <charconv>
#include <nlohmann/json.hpp>
#include <string_view>

namespace rowtrace {
namespace {

// Deeper nesting than any scene needs; the limit keeps hostile input from exhausting
// memory or the stack.
constexpr size_t kMaxDepth = 64;

bool IsJsonSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

// Builds the JsonDocument from nlohmann's SAX events. Events arrive in token order and every
// token but ':' and ',' yields one, so each value's start is found by skipping blanks and
// separators from the end of the previous token.
class TreeBuilder final : public nlohmann::json_sax<nlohmann::json> {
 public:
  TreeBuilder(const std::string& text, JsonDocument* doc) : text_(text), doc_(doc) {
    if (text_.compare(0, 3, "\xEF\xBB\xBF") == 0) pos_ = 3;  // nlohmann skips a BOM too
  }

  bool null() override { return Scalar(JsonKind::kNull, 0, 4); }
  bool boolean(bool v) override { return Scalar(JsonKind::kBool, v ? 1 : 0, v ? 4 : 5); }
  bool number_integer(number_integer_t v) override { return Number(static_cast<double>(v), true); }
  bool number_unsigned(number_unsigned_t v) override {
    return Number(static_cast<double>(v), true);
  }
  bool number_float(number_float_t v, const string_t&) override { return Number(v, false); }
  bool string(string_t& v) override { return Text(JsonKind::kString, v); }
  bool binary(binary_t&) override { return false; }  // never produced by JSON text
  bool key(string_t& v) override { return Text(JsonKind::kKey, v); }
  bool start_object(std::size_t) override { return Open(JsonKind::kObject); }
  bool start_array(std::size_t) override { return Open(JsonKind::kArray); }
  bool end_object() override { return Close(); }
  bool end_array() override { return Close(); }

  bool parse_error(std::size_t position, const std::string& last_token,
                   const nlohmann::detail::exception& ex) override {
    // Inside a string nlohmann's position is the precise one (`position` counts the
    // characters read, the offending one included); elsewhere it lies past a lookahead
    // character, and the start of the bad token is what a reader wants to see.
    const std::string what = ex.what();
    const bool in_string = what.find("invalid string") != std::string::npos;
    error_offset_ = in_string && position > 0 ? position - 1 : TokenStart();
    const size_t column = what.find("column ");
    const size_t colon = what.find(": ", column == std::string::npos ? 0 : column);
    if (ex.id == 406) {
      error_ = "number " + last_token + " is out of range";
    } else {
      std::string detail = colon == std::string::npos ? what : what.substr(colon + 2);
      // Outside strings nlohmann's "last read" may hold earlier tokens too; the location says
      // enough.
      const size_t last_read = detail.find("; last read:");
      if (!in_string && last_read != std::string::npos) detail.erase(last_read);
      error_ = detail.rfind("syntax error", 0) == 0 ? detail : "syntax error: " + detail;
    }
    return false;
  }

  const std::string& error() const { return error_; }
  uint64_t error_offset() const { return error_offset_; }

 private:
  // Skips blanks, at most one separator, blanks: so that in "[1,,2]" an error points at
  // the second comma.
  size_t TokenStart() const {
    size_t i = pos_;
    while (i < text_.size() && IsJsonSpace(text_[i])) ++i;
    if (i < text_.size() && (text_[i] == ',' || text_[i] == ':')) ++i;
    while (i < text_.size() && IsJsonSpace(text_[i])) ++i;
    return i;
  }

  bool Fail(uint64_t offset, std::string message) {
    error_offset_ = offset;
    error_ = std::move(message);
    return false;
  }

  // Appends a node starting at the next token; counts it in its container.
  bool Push(JsonKind kind, size_t start) {
    if (doc_->nodes.size() >= std::numeric_limits<uint32_t>::max() - 1)
      return Fail(start, "too many values in one file");
    if (!stack_.empty()) {
      JsonNode& parent = doc_->nodes[stack_.back()];
      if (parent.kind == JsonKind::kArray || kind == JsonKind::kKey) ++parent.aux;
    }
    JsonNode n;
    n.offset = start;
    n.kind = kind;
    n.end = static_cast<uint32_t>(doc_->nodes.size() + 1);
    doc_->nodes.push_back(n);
    return true;
  }

  bool Scalar(JsonKind kind, double value, size_t length) {
    const size_t start = TokenStart();
    if (!Push(kind, start)) return false;
    doc_->nodes.back().number = value;
    pos_ = start + length;
    return true;
  }

  bool Number(double value, bool integer) {
    const size_t start = TokenStart();
    size_t end = start;
    while (end < text_.size() && IsJsonNumberChar(text_[end])) ++end;
    if (!Push(JsonKind::kNumber, start)) return false;
    JsonNode& n = doc_->nodes.back();
    n.number = value;
    n.integer = integer;
    // Rounding the decimal text straight to float, not through double, gives the value a
    // C++ float literal with the same digits has.
    float f = 0;
    const auto r = std::from_chars(text_.data() + start, text_.data() + end, f);
    n.number_f = r.ec == std::errc() ? f : (std::abs(value) > 1 ? INFINITY : 0.0f);
    if (value < 0 && r.ec != std::errc()) n.number_f = -n.number_f;
    pos_ = end;
    return true;
  }

  bool Text(JsonKind kind, string_t& value) {
    const size_t start = TokenStart();
    size_t i = start + 1;
    while (i < text_.size() && text_[i] != '"') i += text_[i] == '\\' ? 2 : 1;
    if (!Push(kind, start)) return false;
    doc_->nodes.back().aux = static_cast<uint32_t>(doc_->strings.size());
    doc_->strings.push_back(std::move(value));
    pos_ = i + 1;
    return true;
  }

  bool Open(JsonKind kind) {
    const size_t start = TokenStart();
    if (stack_.size() >= kMaxDepth)
      return Fail(start, "nesting deeper than " + std::to_string(kMaxDepth) + " levels");
    if (!Push(kind, start)) return false;
    stack_.push_back(static_cast<uint32_t>(doc_->nodes.size() - 1));
    pos_ = start + 1;
    return true;
  }

  bool Close() {
    pos_ = TokenStart() + 1;
    doc_->nodes[stack_.back()].end = static_cast<uint32_t>(doc_->nodes.size());
    stack_.pop_back();
    return true;
  }

  const std::string& text_;
  JsonDocument* doc_;
  size_t pos_ = 0;  // just past the previous token
  std::vector<uint32_t> stack_;
  std::string error_;
  uint64_t error_offset_ = 0;
};

}  // namespace

JsonDocument ParseJsonTree(const std::string& path, const std::string& text) {
  JsonDocument doc;
  TreeBuilder builder(text, &doc);
  if (!nlohmann::json::sax_parse(text, &builder, nlohmann::json::input_format_t::json, true, false))
    throw InputError(JsonLocation(path, text, builder.error_offset()), builder.error());
  return doc;
}

const char* KindName(JsonKind k) {
  switch (k) {
    case JsonKind::kNull:
      return "null";
    case JsonKind::kBool:
      return "a boolean";
    case JsonKind::kNumber:
      return "a number";
    case JsonKind::kString:
    case JsonKind::kKey:
      return "a string";
    case JsonKind::kArray:
      return "an array";
    case JsonKind::kObject:
      return "an object";
  }
  return "a value";
}

bool IsJsonNumberChar(char c) {
  return (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.' || c == 'e' || c == 'E';
}

FileLoc JsonLocation(const std::string& path, const std::string& text, uint64_t offset) {
  offset = std::min<uint64_t>(offset, text.size());
  FileLoc loc{path, 1, 1};
  for (uint64_t i = 0; i < offset; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      ++loc.line;
      loc.column = 1;
    } else if ((c & 0xC0) != 0x80) {  // columns count characters, not UTF-8 bytes
      ++loc.column;
    }
  }
  return loc;
}

}  // namespace rowtrace
