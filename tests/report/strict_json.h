// A strict RFC 8259 JSON parser for the tests of every tool's JSON (DESIGN.md
// "Command-line tools": JSON that any JSON reader accepts). Strict where
// lenient readers are not, so that what passes here passes everywhere:
//   - exactly one value, then only whitespace (space, tab, LF, CR);
//   - literals true, false, null only; no NaN, Infinity, .Nan, .Inf;
//   - numbers by the grammar of §6 (no leading '+', no leading zeros, no
//     "1.", no ".5", no hexadecimal);
//   - strings: no raw control character (U+0000–U+001F), escapes only
//     \" \\ \/ \b \f \n \r \t and \uXXXX (a surrogate only as a pair; §7),
//     so \' is an error; well-formed UTF-8 only (§8.1);
//   - no duplicate key within an object (§4 "SHOULD be unique": interoperable
//     only when they are), no trailing comma, nesting at most 256 deep.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace omniform::testing {

struct JsonValue {
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };
  Type type = Type::kNull;
  bool boolean = false;
  double number = 0.0;
  std::string number_text;  ///< the number as written: integers can be checked exactly
  std::string text;         ///< a string's value, escapes decoded to UTF-8
  std::vector<JsonValue> items;                            ///< an array's
  std::vector<std::pair<std::string, JsonValue>> members;  ///< an object's, in order

  bool IsInteger() const {
    return type == Type::kNumber && number_text.find_first_of(".eE") == std::string::npos;
  }
  /// The member `key` of an object, nullptr when absent or not an object.
  const JsonValue* Find(const std::string& key) const {
    if (type != Type::kObject) return nullptr;
    for (const auto& [name, value] : members) {
      if (name == key) return &value;
    }
    return nullptr;
  }
};

namespace strict_json_detail {

class Parser {
 public:
  explicit Parser(const std::string& text) : text_(text) {}

  bool Document(JsonValue* value, std::string* error) {
    SkipWhitespace();
    if (!Value(value, 0)) return Fail(error);
    SkipWhitespace();
    if (at_ != text_.size()) {
      error_ = "content after the value";
      return Fail(error);
    }
    return true;
  }

 private:
  bool Fail(std::string* error) const {
    if (error != nullptr) *error = "offset " + std::to_string(at_) + ": " + error_;
    return false;
  }
  bool Error(const std::string& what) {
    error_ = what;
    return false;
  }
  bool End() const { return at_ >= text_.size(); }
  char Peek() const { return End() ? '\0' : text_[at_]; }
  void SkipWhitespace() {
    while (!End() && (Peek() == ' ' || Peek() == '\t' || Peek() == '\n' || Peek() == '\r')) ++at_;
  }
  bool Literal(const char* word) {
    const std::string expected(word);
    if (text_.compare(at_, expected.size(), expected) != 0) return Error("invalid literal");
    at_ += expected.size();
    return true;
  }
  static bool IsDigit(char c) { return c >= '0' && c <= '9'; }

  bool Value(JsonValue* value, int depth) {
    if (depth > 256) return Error("nested too deep");
    switch (Peek()) {
      case '{': return Object(value, depth);
      case '[': return Array(value, depth);
      case '"': value->type = JsonValue::Type::kString; return String(&value->text);
      case 't': value->type = JsonValue::Type::kBool; value->boolean = true; return Literal("true");
      case 'f': value->type = JsonValue::Type::kBool; value->boolean = false; return Literal("false");
      case 'n': value->type = JsonValue::Type::kNull; return Literal("null");
      default: return Number(value);
    }
  }

  bool Object(JsonValue* value, int depth) {
    value->type = JsonValue::Type::kObject;
    ++at_;  // '{'
    SkipWhitespace();
    if (Peek() == '}') {
      ++at_;
      return true;
    }
    for (;;) {
      SkipWhitespace();
      if (Peek() != '"') return Error("expected a key string");
      std::string key;
      if (!String(&key)) return false;
      if (value->Find(key) != nullptr) return Error("duplicate key \"" + key + "\"");
      SkipWhitespace();
      if (Peek() != ':') return Error("expected ':'");
      ++at_;
      SkipWhitespace();
      JsonValue member;
      if (!Value(&member, depth + 1)) return false;
      value->members.emplace_back(std::move(key), std::move(member));
      SkipWhitespace();
      if (Peek() == ',') {
        ++at_;
        continue;
      }
      if (Peek() == '}') {
        ++at_;
        return true;
      }
      return Error("expected ',' or '}'");
    }
  }

  bool Array(JsonValue* value, int depth) {
    value->type = JsonValue::Type::kArray;
    ++at_;  // '['
    SkipWhitespace();
    if (Peek() == ']') {
      ++at_;
      return true;
    }
    for (;;) {
      SkipWhitespace();
      JsonValue item;
      if (!Value(&item, depth + 1)) return false;
      value->items.push_back(std::move(item));
      SkipWhitespace();
      if (Peek() == ',') {
        ++at_;
        continue;
      }
      if (Peek() == ']') {
        ++at_;
        return true;
      }
      return Error("expected ',' or ']'");
    }
  }

  bool Number(JsonValue* value) {
    const size_t start = at_;
    if (Peek() == '-') ++at_;
    if (Peek() == '0') {
      ++at_;
    } else if (IsDigit(Peek())) {
      while (IsDigit(Peek())) ++at_;
    } else {
      return Error(start == at_ ? "expected a value" : "expected a digit");
    }
    if (Peek() == '.') {
      ++at_;
      if (!IsDigit(Peek())) return Error("expected a digit after '.'");
      while (IsDigit(Peek())) ++at_;
    }
    if (Peek() == 'e' || Peek() == 'E') {
      ++at_;
      if (Peek() == '+' || Peek() == '-') ++at_;
      if (!IsDigit(Peek())) return Error("expected a digit in the exponent");
      while (IsDigit(Peek())) ++at_;
    }
    value->type = JsonValue::Type::kNumber;
    value->number_text = text_.substr(start, at_ - start);
    value->number = std::stod(value->number_text);
    return true;
  }

  bool Hex4(uint32_t* code) {
    if (at_ + 4 > text_.size()) return Error("short \\u escape");
    *code = 0;
    for (int k = 0; k < 4; ++k) {
      const char c = text_[at_++];
      const uint32_t digit = c >= '0' && c <= '9'   ? static_cast<uint32_t>(c - '0')
                             : c >= 'a' && c <= 'f' ? static_cast<uint32_t>(c - 'a' + 10)
                             : c >= 'A' && c <= 'F' ? static_cast<uint32_t>(c - 'A' + 10)
                                                    : 16u;
      if (digit == 16u) return Error("bad hex digit in \\u escape");
      *code = *code * 16 + digit;
    }
    return true;
  }

  static void AppendUtf8(uint32_t code, std::string* out) {
    if (code < 0x80) {
      *out += static_cast<char>(code);
    } else if (code < 0x800) {
      *out += static_cast<char>(0xc0 | (code >> 6));
      *out += static_cast<char>(0x80 | (code & 0x3f));
    } else if (code < 0x10000) {
      *out += static_cast<char>(0xe0 | (code >> 12));
      *out += static_cast<char>(0x80 | ((code >> 6) & 0x3f));
      *out += static_cast<char>(0x80 | (code & 0x3f));
    } else {
      *out += static_cast<char>(0xf0 | (code >> 18));
      *out += static_cast<char>(0x80 | ((code >> 12) & 0x3f));
      *out += static_cast<char>(0x80 | ((code >> 6) & 0x3f));
      *out += static_cast<char>(0x80 | (code & 0x3f));
    }
  }

  /// One UTF-8 encoded character at at_ (RFC 3629: shortest form, no surrogates, ≤ U+10FFFF).
  bool Utf8(std::string* out) {
    const auto byte = [this](size_t k) { return static_cast<unsigned char>(text_[k]); };
    const unsigned char lead = byte(at_);
    size_t length = 0;
    uint32_t code = 0;
    if (lead >= 0xc2 && lead <= 0xdf) {
      length = 2, code = lead & 0x1fu;
    } else if (lead >= 0xe0 && lead <= 0xef) {
      length = 3, code = lead & 0x0fu;
    } else if (lead >= 0xf0 && lead <= 0xf4) {
      length = 4, code = lead & 0x07u;
    } else {
      return Error("invalid UTF-8 lead byte");
    }
    if (at_ + length > text_.size()) return Error("truncated UTF-8");
    for (size_t k = 1; k < length; ++k) {
      if ((byte(at_ + k) & 0xc0u) != 0x80u) return Error("invalid UTF-8 continuation byte");
      code = (code << 6) | (byte(at_ + k) & 0x3fu);
    }
    if ((length == 3 && code < 0x800) || (length == 4 && (code < 0x10000 || code > 0x10ffff))) {
      return Error("overlong or out-of-range UTF-8");
    }
    if (code >= 0xd800 && code <= 0xdfff) return Error("UTF-8 encoded surrogate");
    out->append(text_, at_, length);
    at_ += length;
    return true;
  }

  bool String(std::string* out) {
    ++at_;  // '"'
    for (;;) {
      if (End()) return Error("unterminated string");
      const auto c = static_cast<unsigned char>(Peek());
      if (c == '"') {
        ++at_;
        return true;
      }
      if (c < 0x20) return Error("raw control character in a string");
      if (c >= 0x80) {
        if (!Utf8(out)) return false;
        continue;
      }
      ++at_;
      if (c != '\\') {
        *out += static_cast<char>(c);
        continue;
      }
      const char escape = Peek();
      ++at_;
      switch (escape) {
        case '"': *out += '"'; break;
        case '\\': *out += '\\'; break;
        case '/': *out += '/'; break;
        case 'b': *out += '\b'; break;
        case 'f': *out += '\f'; break;
        case 'n': *out += '\n'; break;
        case 'r': *out += '\r'; break;
        case 't': *out += '\t'; break;
        case 'u': {
          uint32_t code = 0;
          if (!Hex4(&code)) return false;
          if (code >= 0xdc00 && code <= 0xdfff) return Error("lone low surrogate");
          if (code >= 0xd800 && code <= 0xdbff) {
            uint32_t low = 0;
            if (text_.compare(at_, 2, "\\u") != 0) return Error("high surrogate without its low half");
            at_ += 2;
            if (!Hex4(&low)) return false;
            if (low < 0xdc00 || low > 0xdfff) return Error("high surrogate without its low half");
            code = 0x10000 + ((code - 0xd800) << 10) + (low - 0xdc00);
          }
          AppendUtf8(code, out);
          break;
        }
        default: --at_; return Error(std::string("invalid escape \\") + escape);
      }
    }
  }

  const std::string& text_;
  size_t at_ = 0;
  std::string error_;
};

}  // namespace strict_json_detail

/// Parses `text` as one JSON text; false, with `*error` giving the offset and
/// what is wrong there, for anything RFC 8259 (as above) does not allow.
inline bool ParseStrictJson(const std::string& text, JsonValue* value, std::string* error) {
  *value = JsonValue{};
  return strict_json_detail::Parser(text).Document(value, error);
}

}  // namespace omniform::testing
