#include "omniform/messages/lcm_schema.h"

#include <array>
#include <cctype>
#include <cstring>
#include <mutex>
#include <stdexcept>

const char* OmniformMessageSchemaText();  // generated from src/messages/*.lcm

namespace omniform::messages {

const char* ToString(DecodeStatus status) {
  switch (status) {
    case DecodeStatus::kOk: return "ok";
    case DecodeStatus::kTruncated: return "truncated";
    case DecodeStatus::kWrongFingerprint: return "wrong fingerprint";
    case DecodeStatus::kBadLength: return "bad length";
    case DecodeStatus::kBadValue: return "bad value";
    case DecodeStatus::kTrailingBytes: return "trailing bytes";
    case DecodeStatus::kUnknownType: return "unknown type";
    case DecodeStatus::kTooDeep: return "nested too deep";
    case DecodeStatus::kDecodeFailed: return "decode failed";
  }
  return "invalid status";
}

namespace {

// ---------------------------------------------------------------- parsing

struct Token {
  std::string text;
  int line = 0;
};

std::vector<Token> Tokenize(const std::string& text, const std::string& source) {
  std::vector<Token> tokens;
  int line = 1;
  size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      ++i;
    } else if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
    } else if (c == '/' && i + 1 < text.size() && text[i + 1] == '/') {
      while (i < text.size() && text[i] != '\n') ++i;
    } else if (c == '/' && i + 1 < text.size() && text[i + 1] == '*') {
      const size_t end = text.find("*/", i + 2);
      if (end == std::string::npos) {
        throw std::invalid_argument(source + ":" + std::to_string(line) + ": unterminated comment");
      }
      for (size_t k = i; k < end; ++k) line += text[k] == '\n';
      i = end + 2;
    } else if (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-' ||
               c == '+') {
      size_t j = i;
      while (j < text.size() && (std::isalnum(static_cast<unsigned char>(text[j])) || text[j] == '_' ||
                                 text[j] == '.' || text[j] == '-' || text[j] == '+')) {
        ++j;
      }
      tokens.push_back({text.substr(i, j - i), line});
      i = j;
    } else if (c == '"') {
      const size_t end = text.find('"', i + 1);
      if (end == std::string::npos) {
        throw std::invalid_argument(source + ":" + std::to_string(line) + ": unterminated string");
      }
      tokens.push_back({text.substr(i, end - i + 1), line});
      i = end + 1;
    } else {
      tokens.push_back({std::string(1, c), line});
      ++i;
    }
  }
  return tokens;
}

bool PrimitiveFromName(const std::string& name, LcmPrimitive* primitive) {
  static const std::unordered_map<std::string, LcmPrimitive> kNames = {
      {"int8_t", LcmPrimitive::kInt8},     {"int16_t", LcmPrimitive::kInt16},
      {"int32_t", LcmPrimitive::kInt32},   {"int64_t", LcmPrimitive::kInt64},
      {"float", LcmPrimitive::kFloat},     {"double", LcmPrimitive::kDouble},
      {"boolean", LcmPrimitive::kBoolean}, {"byte", LcmPrimitive::kByte},
      {"string", LcmPrimitive::kString}};
  const auto it = kNames.find(name);
  if (it == kNames.end()) return false;
  *primitive = it->second;
  return true;
}

bool IsInteger(LcmPrimitive p) {
  return p == LcmPrimitive::kInt8 || p == LcmPrimitive::kInt16 || p == LcmPrimitive::kInt32 ||
         p == LcmPrimitive::kInt64;
}

class Parser {
 public:
  Parser(const std::string& text, const std::string& source)
      : tokens_(Tokenize(text, source)), source_(source) {}

  std::vector<std::unique_ptr<LcmTypeSchema>> Parse() {
    std::vector<std::unique_ptr<LcmTypeSchema>> types;
    std::string package;
    while (pos_ < tokens_.size()) {
      const std::string word = Next();
      if (word == "package") {
        package = Next();
        Expect(";");
      } else if (word == "struct") {
        types.push_back(ParseStruct(package));
      } else {
        Fail("expected 'package' or 'struct', got '" + word + "'");
      }
    }
    return types;
  }

 private:
  std::unique_ptr<LcmTypeSchema> ParseStruct(const std::string& package) {
    auto type = std::make_unique<LcmTypeSchema>();
    type->package = package;
    type->name = Next();
    Expect("{");
    while (Peek() != "}") {
      const std::string type_name = Next();
      if (type_name == "const") {
        // Constants take no space in the encoding: skip to the semicolon.
        while (Next() != ";") {
        }
        continue;
      }
      LcmField field;
      field.name = Next();
      if (!PrimitiveFromName(type_name, &field.primitive)) {
        field.primitive = LcmPrimitive::kStruct;
        field.struct_name = type_name.find('.') == std::string::npos && !package.empty()
                                ? package + "." + type_name
                                : type_name;
      }
      while (Peek() == "[") {
        Next();
        const std::string dim = Next();
        LcmDimension dimension;
        if (std::isdigit(static_cast<unsigned char>(dim[0]))) {
          dimension.constant = std::stoll(dim);
        } else {
          dimension.is_constant = false;
          for (size_t f = 0; f < type->fields.size(); ++f) {
            const LcmField& earlier = type->fields[f];
            if (earlier.name == dim && earlier.dimensions.empty() && IsInteger(earlier.primitive)) {
              dimension.field_index = static_cast<int>(f);
            }
          }
          if (dimension.field_index < 0) {
            Fail("dimension '" + dim + "' of '" + field.name + "' is not an earlier integer field");
          }
        }
        field.dimensions.push_back(dimension);
        Expect("]");
      }
      Expect(";");
      type->fields.push_back(std::move(field));
    }
    Expect("}");
    return type;
  }

  const std::string& Peek() const {
    static const std::string kEnd;
    return pos_ < tokens_.size() ? tokens_[pos_].text : kEnd;
  }
  std::string Next() {
    if (pos_ >= tokens_.size()) Fail("unexpected end of text");
    return tokens_[pos_++].text;
  }
  void Expect(const std::string& what) {
    const std::string got = Next();
    if (got != what) Fail("expected '" + what + "', got '" + got + "'");
  }
  [[noreturn]] void Fail(const std::string& what) const {
    const int line = tokens_.empty() ? 0 : tokens_[std::min(pos_, tokens_.size() - 1)].line;
    throw std::invalid_argument(source_ + ":" + std::to_string(line) + ": " + what);
  }

  std::vector<Token> tokens_;
  std::string source_;
  size_t pos_ = 0;
};

// ---------------------------------------------------------------- walking

class Walker {
 public:
  Walker(const uint8_t* data, size_t size) : data_(data), size_(size) {}

  size_t position() const { return pos_; }

  DecodeStatus Struct(const LcmTypeSchema& type, int depth) {
    if (depth > LcmSchemaRegistry::kMaxNesting) return DecodeStatus::kTooDeep;
    // Values of the integer fields so far, for the array dimensions that name them.
    std::array<int64_t, 32> small{};
    std::vector<int64_t> large;
    int64_t* scalars = small.data();
    if (type.fields.size() > small.size()) {
      large.assign(type.fields.size(), 0);
      scalars = large.data();
    }
    for (size_t f = 0; f < type.fields.size(); ++f) {
      const LcmField& field = type.fields[f];
      int64_t count = 1;
      for (const LcmDimension& dimension : field.dimensions) {
        const int64_t n = dimension.is_constant ? dimension.constant : scalars[dimension.field_index];
        if (n < 0) return DecodeStatus::kBadLength;
        // Every element takes at least one byte, so a count above the bytes
        // left can never be satisfied; bounding it here keeps the product small.
        if (n > static_cast<int64_t>(size_)) return DecodeStatus::kBadLength;
        count *= n;
        if (count > static_cast<int64_t>(size_)) return DecodeStatus::kBadLength;
      }
      if (field.dimensions.empty() && IsInteger(field.primitive)) {
        DecodeStatus status = Integer(field.primitive, &scalars[f]);
        if (status != DecodeStatus::kOk) return status;
        continue;
      }
      DecodeStatus status = Elements(field, count, depth);
      if (status != DecodeStatus::kOk) return status;
    }
    return DecodeStatus::kOk;
  }

  DecodeStatus BigEndian(int bytes, uint64_t* value) {
    if (static_cast<size_t>(bytes) > size_ - pos_) return DecodeStatus::kTruncated;
    uint64_t v = 0;
    for (int b = 0; b < bytes; ++b) v = (v << 8) | data_[pos_ + static_cast<size_t>(b)];
    pos_ += static_cast<size_t>(bytes);
    *value = v;
    return DecodeStatus::kOk;
  }

 private:
  static int Width(LcmPrimitive p) {
    switch (p) {
      case LcmPrimitive::kInt8: case LcmPrimitive::kBoolean: case LcmPrimitive::kByte: return 1;
      case LcmPrimitive::kInt16: return 2;
      case LcmPrimitive::kInt32: case LcmPrimitive::kFloat: return 4;
      case LcmPrimitive::kInt64: case LcmPrimitive::kDouble: return 8;
      default: return 0;
    }
  }

  DecodeStatus Integer(LcmPrimitive p, int64_t* value) {
    uint64_t raw = 0;
    const int width = Width(p);
    const DecodeStatus status = BigEndian(width, &raw);
    if (status != DecodeStatus::kOk) return status;
    // Sign-extend from `width` bytes.
    const int shift = 64 - 8 * width;
    *value = static_cast<int64_t>(raw << shift) >> shift;
    return DecodeStatus::kOk;
  }

  DecodeStatus Elements(const LcmField& field, int64_t count, int depth) {
    if (field.primitive == LcmPrimitive::kStruct) {
      if (field.nested == nullptr) return DecodeStatus::kUnknownType;
      for (int64_t i = 0; i < count; ++i) {
        const DecodeStatus status = Struct(*field.nested, depth + 1);
        if (status != DecodeStatus::kOk) return status;
      }
      return DecodeStatus::kOk;
    }
    if (field.primitive == LcmPrimitive::kString) {
      for (int64_t i = 0; i < count; ++i) {
        int64_t length = 0;
        DecodeStatus status = Integer(LcmPrimitive::kInt32, &length);
        if (status != DecodeStatus::kOk) return status;
        // LCM counts the terminating NUL, so a valid length is at least 1.
        if (length <= 0) return DecodeStatus::kBadLength;
        if (static_cast<uint64_t>(length) > size_ - pos_) return DecodeStatus::kBadLength;
        // LCM strings are C strings: the decoder drops the last byte unseen
        // and the encoder stops at the first NUL, so exactly one NUL, last.
        const uint8_t* text = data_ + pos_;
        const size_t n = static_cast<size_t>(length);
        if (text[n - 1] != 0 || std::memchr(text, 0, n - 1) != nullptr) return DecodeStatus::kBadValue;
        pos_ += n;
      }
      return DecodeStatus::kOk;
    }
    const int64_t bytes = count * Width(field.primitive);  // count <= size_, so no overflow
    if (static_cast<uint64_t>(bytes) > size_ - pos_) {
      return field.dimensions.empty() ? DecodeStatus::kTruncated : DecodeStatus::kBadLength;
    }
    if (field.primitive == LcmPrimitive::kBoolean) {
      // LCM's boolean is 0 or 1 on the wire. lcm-gen's C++ keeps it in an
      // int8_t, so another byte is no undefined behaviour, but it is not an
      // LCM boolean: a sender that writes 2 is not speaking this type.
      for (size_t i = 0; i < static_cast<size_t>(bytes); ++i) {
        if (data_[pos_ + i] > 1) return DecodeStatus::kBadValue;
      }
    }
    pos_ += static_cast<size_t>(bytes);
    return DecodeStatus::kOk;
  }

  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

}  // namespace

LcmSchemaRegistry& LcmSchemaRegistry::Global() {
  static LcmSchemaRegistry* registry = [] {
    auto* r = new LcmSchemaRegistry();
    r->AddSchemaText(OmniformMessageSchemaText(), "src/messages/*.lcm");
    return r;
  }();
  return *registry;
}

void LcmSchemaRegistry::AddSchemaText(const std::string& text, const std::string& source) {
  Parser parser(text, source);
  std::vector<std::unique_ptr<LcmTypeSchema>> parsed = parser.Parse();
  std::unique_lock lock(mutex_);
  for (auto& type : parsed) {
    const std::string qualified = type->package.empty() ? type->name : type->package + "." + type->name;
    if (by_name_.count(qualified) != 0) continue;  // the same file registered twice
    by_name_[qualified] = type.get();
    by_name_.emplace(type->name, type.get());
    types_.push_back(std::move(type));
  }
  ResolveLocked();
}

void LcmSchemaRegistry::ResolveLocked() {
  for (auto& type : types_) {
    for (LcmField& field : type->fields) {
      if (field.primitive == LcmPrimitive::kStruct && field.nested == nullptr) {
        field.nested = FindLocked(field.struct_name);
      }
    }
  }
}

const LcmTypeSchema* LcmSchemaRegistry::FindLocked(const std::string& type_name) const {
  const auto it = by_name_.find(type_name);
  return it == by_name_.end() ? nullptr : it->second;
}

bool LcmSchemaRegistry::Contains(const std::string& type_name) const {
  std::shared_lock lock(mutex_);
  return FindLocked(type_name) != nullptr;
}

const LcmTypeSchema* LcmSchemaRegistry::Find(const std::string& type_name) const {
  std::shared_lock lock(mutex_);
  return FindLocked(type_name);
}

DecodeStatus LcmSchemaRegistry::Validate(const std::string& type_name, int64_t expected_hash,
                                         const void* data, size_t size) const {
  const LcmTypeSchema* type = Find(type_name);
  if (type == nullptr) return DecodeStatus::kUnknownType;
  return Validate(*type, expected_hash, data, size);
}

DecodeStatus LcmSchemaRegistry::Validate(const LcmTypeSchema& schema, int64_t expected_hash,
                                         const void* data, size_t size) const {
  // Shared: AddSchemaText() may be resolving nested types meanwhile.
  std::shared_lock lock(mutex_);
  const LcmTypeSchema* type = &schema;
  if (data == nullptr && size != 0) return DecodeStatus::kTruncated;
  // LCM's generated code takes an int length; anything larger is not ours.
  if (size > static_cast<size_t>(INT32_MAX)) return DecodeStatus::kBadLength;
  Walker walker(static_cast<const uint8_t*>(data), size);
  uint64_t hash = 0;
  if (walker.BigEndian(8, &hash) != DecodeStatus::kOk) return DecodeStatus::kTruncated;
  if (static_cast<int64_t>(hash) != expected_hash) return DecodeStatus::kWrongFingerprint;
  const DecodeStatus status = walker.Struct(*type, 0);
  if (status != DecodeStatus::kOk) return status;
  return walker.position() == size ? DecodeStatus::kOk : DecodeStatus::kTrailingBytes;
}

}  // namespace omniform::messages
