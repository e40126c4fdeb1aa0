#include "omniform/vision/color_config_editor.h"

#include <cctype>
#include <optional>
#include <regex>
#include <stdexcept>

namespace omniform::vision {
namespace {

struct Text {
  std::vector<std::string> lines;
  bool trailing_newline = true;
};

Text Split(const std::string& text) {
  Text t;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos) {
      t.lines.push_back(text.substr(start));
      t.trailing_newline = false;
      break;
    }
    t.lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return t;
}

std::string Join(const Text& t) {
  std::string out;
  for (std::size_t i = 0; i < t.lines.size(); ++i) {
    out += t.lines[i];
    if (i + 1 < t.lines.size() || t.trailing_newline) out += '\n';
  }
  return out;
}

int Indent(const std::string& line) {
  int n = 0;
  while (static_cast<std::size_t>(n) < line.size() && line[static_cast<std::size_t>(n)] == ' ') ++n;
  return n;
}

bool IsBlankOrComment(const std::string& line) {
  const std::size_t p = line.find_first_not_of(" \t\r");
  return p == std::string::npos || line[p] == '#';
}

bool IsDash(const std::string& line) {
  const auto p = static_cast<std::size_t>(Indent(line));
  return p < line.size() && line[p] == '-' && (p + 1 == line.size() || line[p + 1] == ' ' || line[p + 1] == '\r');
}

enum class KeyForm { kNone, kBlock, kInline };

// `key:` at exactly `indent`, then nothing but a comment (kBlock) or a value (kInline).
KeyForm MatchKey(const std::string& line, int indent, const std::string& key) {
  if (Indent(line) != indent || line.compare(static_cast<std::size_t>(indent), key.size(), key) != 0) {
    return KeyForm::kNone;
  }
  std::size_t p = static_cast<std::size_t>(indent) + key.size();
  if (p >= line.size() || line[p] != ':') return KeyForm::kNone;
  p = line.find_first_not_of(" \t\r", p + 1);
  return p == std::string::npos || line[p] == '#' ? KeyForm::kBlock : KeyForm::kInline;
}

[[noreturn]] void Refuse(std::size_t line_index, const std::string& what) {
  throw std::invalid_argument("line " + std::to_string(line_index + 1) + ": " + what);
}

// The first line of `lines` in [begin, end) with `key:` at `indent`.
std::optional<std::size_t> FindKey(const Text& t, std::size_t begin, std::size_t end, int indent, const std::string& key,
                                   const std::string& spelled) {
  for (std::size_t i = begin; i < end; ++i) {
    switch (MatchKey(t.lines[i], indent, key)) {
      case KeyForm::kNone: break;
      case KeyForm::kBlock: return i;
      case KeyForm::kInline:
        Refuse(i, "`" + spelled + "` is written inline; this edit needs it as a block list, one `- {...}` entry a line");
    }
  }
  return std::nullopt;
}

// Where text may be appended: before a document-end marker, else at the end.
std::size_t EndOfDocument(const Text& t) {
  for (std::size_t i = 0; i < t.lines.size(); ++i) {
    if (t.lines[i] == "..." || t.lines[i] == "...\r") return i;
  }
  return t.lines.size();
}

std::string StripComment(const std::string& line) {
  if (!line.empty() && line[static_cast<std::size_t>(Indent(line))] == '#') return "";
  const std::size_t hash = line.find(" #");
  return hash == std::string::npos ? line : line.substr(0, hash);
}

std::optional<std::string> EntryName(const Text& t, std::size_t begin, std::size_t end) {
  std::string joined;
  for (std::size_t i = begin; i < end; ++i) joined += " " + StripComment(t.lines[i]);
  static const std::regex kName(R"re((?:^|[\s{,-])name\s*:\s*(?:"([^"]*)"|'([^']*)'|([^\s,}\]]+)))re");
  std::smatch match;
  if (!std::regex_search(joined, match, kName)) return std::nullopt;
  for (int group = 1; group <= 3; ++group) {
    if (match[group].matched) return match[group].str();
  }
  return std::nullopt;
}

// The entries as they stand in force, with `color` replacing its namesake or appended.
std::vector<config::ColorConfig> Merged(const std::vector<config::ColorConfig>& in_force,
                                        const config::ColorConfig& color, bool allow_add, bool* replaced) {
  std::vector<config::ColorConfig> merged = in_force;
  *replaced = false;
  for (config::ColorConfig& entry : merged) {
    if (entry.name == color.name) {
      entry = color;
      *replaced = true;
    }
  }
  if (!*replaced) {
    if (!allow_add) throw std::invalid_argument("no colour named '" + color.name + "' in force (add it with --add)");
    merged.push_back(color);
  }
  return merged;
}

// Edits the block list whose key is at `key_line` (indented `key_indent`).
ColorEdit EditList(Text t, std::size_t key_line, int key_indent, const config::ColorConfig& color, bool with_paint,
                   bool allow_add, const std::string& spelled) {
  const std::string entry = FormatColorEntry(color, with_paint);
  // The entries' indentation: that of the first line under the key.
  std::size_t first = key_line + 1;
  while (first < t.lines.size() && IsBlankOrComment(t.lines[first])) ++first;
  int item_indent = key_indent + 2;
  bool empty = true;
  if (first < t.lines.size() && Indent(t.lines[first]) >= key_indent) {
    if (IsDash(t.lines[first])) {
      item_indent = Indent(t.lines[first]);
      empty = false;
    } else if (Indent(t.lines[first]) > key_indent) {
      Refuse(first, "expected the entries of `" + spelled + "` as a list (`- {name: ...}`)");
    }
  }
  if (empty) {
    if (!allow_add) throw std::invalid_argument("`" + spelled + "` has no entry named '" + color.name + "' (add it with --add)");
    t.lines.insert(t.lines.begin() + static_cast<std::ptrdiff_t>(key_line + 1), std::string(static_cast<std::size_t>(item_indent), ' ') + "- " + entry);
    return {Join(t), false};
  }
  // The list ends at the first content line indented less than its entries,
  // or as much but not an entry.
  std::size_t end = first;
  std::size_t last_content = first;
  std::vector<std::size_t> starts;
  for (; end < t.lines.size(); ++end) {
    const std::string& line = t.lines[end];
    if (IsBlankOrComment(line)) continue;
    const int indent = Indent(line);
    if (indent < item_indent || (indent == item_indent && !IsDash(line))) break;
    if (indent == item_indent) starts.push_back(end);
    last_content = end;
  }
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const std::size_t begin = starts[k];
    std::size_t stop = k + 1 < starts.size() ? starts[k + 1] : last_content + 1;
    while (stop > begin + 1 && IsBlankOrComment(t.lines[stop - 1])) --stop;
    const std::optional<std::string> name = EntryName(t, begin, stop);
    if (!name) Refuse(begin, "an entry of `" + spelled + "` without a name");
    if (*name != color.name) continue;
    std::string comment;
    if (stop == begin + 1) {
      std::size_t hash = t.lines[begin].find(" #");
      if (hash != std::string::npos) {
        while (hash > 0 && t.lines[begin][hash - 1] == ' ') --hash;  // the comment's own spacing
        comment = t.lines[begin].substr(hash);
      }
    }
    t.lines.erase(t.lines.begin() + static_cast<std::ptrdiff_t>(begin), t.lines.begin() + static_cast<std::ptrdiff_t>(stop));
    t.lines.insert(t.lines.begin() + static_cast<std::ptrdiff_t>(begin),
                   std::string(static_cast<std::size_t>(item_indent), ' ') + "- " + entry + comment);
    return {Join(t), true};
  }
  if (!allow_add) throw std::invalid_argument("`" + spelled + "` has no entry named '" + color.name + "' (add it with --add)");
  t.lines.insert(t.lines.begin() + static_cast<std::ptrdiff_t>(last_content + 1),
                 std::string(static_cast<std::size_t>(item_indent), ' ') + "- " + entry);
  return {Join(t), false};
}

}  // namespace

bool IsPlainColorName(const std::string& name) {
  if (name.empty()) return false;
  for (const char c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  }
  return true;
}

std::string FormatColorEntry(const config::ColorConfig& color, bool with_paint) {
  const auto pair = [](const std::array<int, 2>& a) { return "[" + std::to_string(a[0]) + ", " + std::to_string(a[1]) + "]"; };
  std::string entry = "{name: " + color.name + ", y: " + pair(color.y) + ", u: " + pair(color.u) + ", v: " + pair(color.v);
  if (with_paint) {
    entry += ", yuv: [" + std::to_string(color.yuv[0]) + ", " + std::to_string(color.yuv[1]) + ", " +
             std::to_string(color.yuv[2]) + "]";
  }
  return entry + "}";
}

ColorEdit WriteColorEntry(const std::string& text, ColorList list, const config::ColorConfig& color,
                          const std::vector<config::ColorConfig>& in_force, bool allow_add) {
  if (!IsPlainColorName(color.name)) {
    throw std::invalid_argument("colour name '" + color.name + "': expected letters, digits, '_' or '-'");
  }
  Text t = Split(text);
  const bool with_paint = list == ColorList::kColors;
  const auto written_whole = [&](int indent) {
    bool replaced = false;
    std::vector<std::string> lines;
    for (const config::ColorConfig& entry : Merged(in_force, color, allow_add, &replaced)) {
      lines.push_back(std::string(static_cast<std::size_t>(indent), ' ') + "- " + FormatColorEntry(entry, with_paint));
    }
    return std::pair{lines, replaced};
  };
  if (list == ColorList::kColors) {
    if (const auto key = FindKey(t, 0, t.lines.size(), 0, "colors", "colors")) {
      return EditList(t, *key, 0, color, with_paint, allow_add, "colors");
    }
    auto [lines, replaced] = written_whole(2);
    lines.insert(lines.begin(), "colors:");
    t.lines.insert(t.lines.begin() + static_cast<std::ptrdiff_t>(EndOfDocument(t)), lines.begin(), lines.end());
    return {Join(t), replaced};
  }
  const std::optional<std::size_t> vision = FindKey(t, 0, t.lines.size(), 0, "vision", "vision");
  if (!vision) {
    auto [lines, replaced] = written_whole(4);
    lines.insert(lines.begin(), {"vision:", "  floor_colors:"});
    t.lines.insert(t.lines.begin() + static_cast<std::ptrdiff_t>(EndOfDocument(t)), lines.begin(), lines.end());
    return {Join(t), replaced};
  }
  // The `vision` block: up to the next line of content at the top level.
  std::size_t end = *vision + 1;
  int child_indent = -1;
  for (; end < t.lines.size(); ++end) {
    if (IsBlankOrComment(t.lines[end])) continue;
    if (Indent(t.lines[end]) == 0) break;
    if (child_indent < 0) child_indent = Indent(t.lines[end]);
  }
  if (child_indent < 0) child_indent = 2;
  if (const auto key = FindKey(t, *vision + 1, end, child_indent, "floor_colors", "vision.floor_colors")) {
    return EditList(t, *key, child_indent, color, with_paint, allow_add, "vision.floor_colors");
  }
  auto [lines, replaced] = written_whole(child_indent + 2);
  lines.insert(lines.begin(), std::string(static_cast<std::size_t>(child_indent), ' ') + "floor_colors:");
  t.lines.insert(t.lines.begin() + static_cast<std::ptrdiff_t>(*vision + 1), lines.begin(), lines.end());
  return {Join(t), replaced};
}

}  // namespace omniform::vision
