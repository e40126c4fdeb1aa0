#include "omniform/report/json_writer.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace omniform::report {

namespace {

[[noreturn]] void Misuse(const char* what) {
  std::fprintf(stderr, "JsonWriter: %s\n", what);
  std::abort();
}

/// The length of the well-formed UTF-8 character at text[at] (RFC 3629:
/// shortest form, no surrogates, at most U+10FFFF), 0 if it is not one.
size_t Utf8Length(std::string_view text, size_t at) {
  const auto byte = [&text](size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char lead = byte(at);
  size_t length = 0;
  unsigned char low = 0x80, high = 0xbf;  // the range of the second byte
  if (lead >= 0xc2 && lead <= 0xdf) {
    length = 2;
  } else if (lead >= 0xe0 && lead <= 0xef) {
    length = 3;
    if (lead == 0xe0) low = 0xa0;   // overlong
    if (lead == 0xed) high = 0x9f;  // surrogates
  } else if (lead >= 0xf0 && lead <= 0xf4) {
    length = 4;
    if (lead == 0xf0) low = 0x90;   // overlong
    if (lead == 0xf4) high = 0x8f;  // above U+10FFFF
  } else {
    return 0;
  }
  if (at + length > text.size()) return 0;
  if (byte(at + 1) < low || byte(at + 1) > high) return 0;
  for (size_t k = 2; k < length; ++k) {
    if ((byte(at + k) & 0xc0u) != 0x80u) return 0;
  }
  return length;
}

}  // namespace

std::string JsonString(std::string_view text) {
  std::string out = "\"";
  out.reserve(text.size() + 2);
  for (size_t at = 0; at < text.size();) {
    const auto c = static_cast<unsigned char>(text[at]);
    if (c >= 0x80) {
      const size_t length = Utf8Length(text, at);
      if (length == 0) {
        out += "\xef\xbf\xbd";  // U+FFFD REPLACEMENT CHARACTER for the byte that is not UTF-8
        ++at;
      } else {
        out.append(text, at, length);
        at += length;
      }
      continue;
    }
    ++at;
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (c < 0x20) {
          char escape[8];
          std::snprintf(escape, sizeof(escape), "\\u%04x", static_cast<unsigned>(c));
          out += escape;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out + "\"";
}

std::string JsonNumber(double value) {
  if (!std::isfinite(value)) return "null";
  char text[64];
  const auto [end, error] = std::to_chars(text, text + sizeof(text), value);
  if (error != std::errc()) Misuse("a double does not fit 64 characters");
  std::string number(text, end);
  if (number.find_first_of(".e") == std::string::npos) number += ".0";
  return number;
}

void JsonWriter::BeforeValue(const char* what) {
  if (done_) Misuse("a value after the document's end");
  if (levels_.empty()) {
    if (!text_.empty()) Misuse("a second top-level value");
    return;
  }
  Level& level = levels_.back();
  if (level.object) {
    if (!key_pending_) Misuse(what);
    key_pending_ = false;
    return;  // Key() wrote the separator
  }
  if (level.count++ > 0) text_ += ',';
  text_ += '\n';
  text_.append(2 * levels_.size(), ' ');
}

JsonWriter& JsonWriter::Key(std::string_view key) {
  if (levels_.empty() || !levels_.back().object) Misuse("a key outside an object");
  if (key_pending_) Misuse("a key after a key, without its value");
  Level& level = levels_.back();
  if (level.count++ > 0) text_ += ',';
  text_ += '\n';
  text_.append(2 * levels_.size(), ' ');
  text_ += JsonString(key);
  text_ += ": ";
  key_pending_ = true;
  return *this;
}

JsonWriter& JsonWriter::BeginObject() {
  BeforeValue("an object without its key");
  text_ += '{';
  levels_.push_back({true, 0});
  return *this;
}

JsonWriter& JsonWriter::BeginArray() {
  BeforeValue("an array without its key");
  text_ += '[';
  levels_.push_back({false, 0});
  return *this;
}

void JsonWriter::Close(bool object) {
  if (levels_.empty() || levels_.back().object != object) {
    Misuse(object ? "EndObject outside an object" : "EndArray outside an array");
  }
  if (key_pending_) Misuse("a key without its value");
  const bool empty = levels_.back().count == 0;
  levels_.pop_back();
  if (!empty) {
    text_ += '\n';
    text_.append(2 * levels_.size(), ' ');
  }
  text_ += object ? '}' : ']';
  if (levels_.empty()) done_ = true;
}

JsonWriter& JsonWriter::EndObject() {
  Close(true);
  return *this;
}

JsonWriter& JsonWriter::EndArray() {
  Close(false);
  return *this;
}

JsonWriter& JsonWriter::Value(std::string_view text) {
  BeforeValue("a string without its key");
  text_ += JsonString(text);
  if (levels_.empty()) done_ = true;
  return *this;
}

JsonWriter& JsonWriter::Value(bool value) {
  BeforeValue("a boolean without its key");
  text_ += value ? "true" : "false";
  if (levels_.empty()) done_ = true;
  return *this;
}

JsonWriter& JsonWriter::Value(long long value) {
  BeforeValue("an integer without its key");
  text_ += std::to_string(value);
  if (levels_.empty()) done_ = true;
  return *this;
}

JsonWriter& JsonWriter::Value(unsigned long long value) {
  BeforeValue("an integer without its key");
  text_ += std::to_string(value);
  if (levels_.empty()) done_ = true;
  return *this;
}

JsonWriter& JsonWriter::Value(double value) {
  BeforeValue("a number without its key");
  text_ += JsonNumber(value);
  if (levels_.empty()) done_ = true;
  return *this;
}

JsonWriter& JsonWriter::Null() {
  BeforeValue("null without its key");
  text_ += "null";
  if (levels_.empty()) done_ = true;
  return *this;
}

const std::string& JsonWriter::Text() const {
  if (!done_) Misuse("Text() of an unfinished document");
  return text_;
}

bool WriteJsonFile(const JsonWriter& json, const std::string& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return false;
  out << json.Text() << '\n';
  out.close();
  return static_cast<bool>(out);
}

}  // namespace omniform::report
