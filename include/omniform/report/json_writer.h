#pragma once
// JsonWriter: the one JSON writer of every tool (DESIGN.md "Command-line
// tools"): formation_report --json and formation_sim --metrics
// (run_metrics.h), formation_sweep's sweep.json (sweep_results.h),
// formation_replay --json (replay_summary.h) and formation_bench --json.
// It writes RFC 8259 JSON, which cv::FileStorage's JSON emitter does not
// (OpenCV 4.6 writes an apostrophe as \', a control character raw, NaN as
// .Nan and has no booleans):
//   - strings (and keys) with ", \ and the control characters escaped —
//     \b \f \n \r \t by their short forms, the others as \u00XX; bytes that
//     are not well-formed UTF-8 (RFC 8259 §8.1) become U+FFFD;
//   - booleans as true / false;
//   - integers exactly, in decimal;
//   - finite doubles in the shortest form that reads back to the same double,
//     always with a '.' or an exponent (so that a reader that tells integers
//     from reals, as cv::FileStorage does, keeps a real a real); a NaN or an
//     infinity as null.
// Readers: cv::FileStorage reads all of it back (booleans as the integers 1
// and 0, integers as int) except null and \u escapes, which OpenCV 4.6's JSON
// parser refuses. The metrics JSON, which formation_sweep reads with it,
// therefore omits a non-finite metric instead of writing null
// (run_metrics.h); its strings (the scenario's name, the verdict) hold no
// control character but the short-escaped ones.
//
// Output: two-space indentation, one member or element per line, "{}" and
// "[]" for empty containers, a final newline. Misuse (a key outside an
// object, a value without its key, an unbalanced End…, Text() of an
// unfinished document) is a bug of the caller: it aborts with a message.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace omniform::report {

class JsonWriter {
 public:
  JsonWriter& BeginObject();
  JsonWriter& EndObject();
  JsonWriter& BeginArray();
  JsonWriter& EndArray();
  /// The next member's key; inside an object, before each of its values.
  JsonWriter& Key(std::string_view key);

  JsonWriter& Value(std::string_view text);
  JsonWriter& Value(const std::string& text) { return Value(std::string_view(text)); }
  JsonWriter& Value(const char* text) { return Value(std::string_view(text)); }
  JsonWriter& Value(bool value);
  JsonWriter& Value(int value) { return Value(static_cast<long long>(value)); }
  JsonWriter& Value(long value) { return Value(static_cast<long long>(value)); }
  JsonWriter& Value(long long value);
  JsonWriter& Value(unsigned value) { return Value(static_cast<unsigned long long>(value)); }
  JsonWriter& Value(unsigned long value) { return Value(static_cast<unsigned long long>(value)); }
  JsonWriter& Value(unsigned long long value);
  /// null when not finite.
  JsonWriter& Value(double value);
  JsonWriter& Null();

  /// Key(key) then Value(value).
  template <typename T>
  JsonWriter& Member(std::string_view key, const T& value) {
    Key(key);
    return Value(value);
  }

  /// One whole value has been written and every container closed.
  bool Complete() const { return done_; }
  /// The document. Precondition: Complete().
  const std::string& Text() const;

 private:
  struct Level {
    bool object = false;
    int count = 0;
  };
  /// Commas, newline and indentation before a value; checks that it may come here.
  void BeforeValue(const char* what);
  void Close(bool object);

  std::string text_;
  std::vector<Level> levels_;
  bool key_pending_ = false;
  bool done_ = false;
};

/// `text` as a JSON string literal, quotes included, escaped as above.
std::string JsonString(std::string_view text);
/// `value` as a JSON number as above ("null" when not finite).
std::string JsonNumber(double value);

/// Writes json.Text() to `path`; false when the file cannot be written.
/// Precondition: json.Complete().
bool WriteJsonFile(const JsonWriter& json, const std::string& path);

}  // namespace omniform::report
