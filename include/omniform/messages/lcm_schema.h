// The structure of LCM message types, read from their .lcm text, used to check
// untrusted bytes before LCM's generated decoder touches them.
//
// Why: LCM 1.3.1's generated C++ decoders trust the lengths in the buffer. A
// string length <= 0 makes std::string::assign throw std::length_error; a
// negative or huge array length makes std::vector::resize throw or allocate
// gigabytes before any bounds check; and __int64_t_decode_array computes
// 8 * elements in an int, so a huge element count overflows past its size
// check and reads beyond the buffer. Walking the buffer against the schema
// first, with 64-bit arithmetic, rejects every such input; what passes the
// walk is safe to hand to the generated decode().
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <shared_mutex>
#include <string>
#include <unordered_map>
#include <vector>

namespace omniform::messages {

/// What the guarded decode path concluded about a buffer.
enum class DecodeStatus {
  kOk,
  kTruncated,          // the buffer ends before the message does
  kWrongFingerprint,   // the 8-byte type hash is not the expected type's
  kBadLength,          // a string or array length is negative, zero (strings) or larger than the buffer
  kBadValue,           // a boolean that is neither 0 nor 1; a string not ending in its only NUL
  kTrailingBytes,      // bytes left over after a complete message
  kUnknownType,        // the type (or a nested type) has no registered schema
  kTooDeep,            // nested types deeper than kMaxNesting
  kDecodeFailed,       // the generated decoder refused what the walk accepted
};

const char* ToString(DecodeStatus status);

enum class LcmPrimitive { kInt8, kInt16, kInt32, kInt64, kFloat, kDouble, kBoolean, kByte, kString, kStruct };

/// One array dimension: a constant or the value of an earlier integer field.
struct LcmDimension {
  bool is_constant = true;
  int64_t constant = 0;
  int field_index = -1;  // index into LcmTypeSchema::fields when !is_constant
};

struct LcmTypeSchema;

struct LcmField {
  std::string name;
  LcmPrimitive primitive = LcmPrimitive::kInt8;
  std::string struct_name;               // for kStruct: "package.type" as written or qualified
  const LcmTypeSchema* nested = nullptr; // resolved kStruct type
  std::vector<LcmDimension> dimensions;  // empty for a scalar
};

struct LcmTypeSchema {
  std::string package;
  std::string name;  // short name, as T::getTypeName() returns it
  std::vector<LcmField> fields;
};

/// A set of parsed LCM types. Thread-safe: types may be added while others
/// validate, though a process normally adds all of them before it starts threads.
class LcmSchemaRegistry {
 public:
  static constexpr int kMaxNesting = 16;

  LcmSchemaRegistry() = default;

  /// The process-wide registry, holding omniform's own message types.
  static LcmSchemaRegistry& Global();

  /// Parses the text of one or more .lcm files and adds their structs.
  /// Throws std::invalid_argument naming `source` and the line on a syntax
  /// error or an array dimension that is not an earlier integer field.
  void AddSchemaText(const std::string& text, const std::string& source);

  /// True when `type_name` (short or package-qualified) is known.
  bool Contains(const std::string& type_name) const;

  /// Checks that `data[0, size)` is exactly one encoded message of
  /// `type_name` whose fingerprint is `expected_hash`, without trusting any
  /// length in it. Never throws, never reads outside the buffer.
  DecodeStatus Validate(const std::string& type_name, int64_t expected_hash, const void* data,
                        size_t size) const;
  /// The same, for a type already looked up with Find() (the hot path).
  DecodeStatus Validate(const LcmTypeSchema& type, int64_t expected_hash, const void* data,
                        size_t size) const;

  /// The schema of `type_name`, or nullptr. The pointer stays valid as long
  /// as the registry does.
  const LcmTypeSchema* Find(const std::string& type_name) const;

 private:
  void ResolveLocked();
  const LcmTypeSchema* FindLocked(const std::string& type_name) const;

  mutable std::shared_mutex mutex_;
  std::vector<std::unique_ptr<LcmTypeSchema>> types_;
  std::unordered_map<std::string, const LcmTypeSchema*> by_name_;  // short and qualified names
};

}  // namespace omniform::messages
