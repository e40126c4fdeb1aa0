#pragma once
// Writes a learned colour into a scenario file's text (formation_calibrate_
// colors): the entry of that name in the `colors:` list (or the floor's
// `vision: floor_colors:` list) is replaced, or the colour appended, and
// every other line — keys, order, comments, blank lines — is kept as it was.
// A text edit, not a YAML round trip: cv::FileStorage would write the file
// back without its comments and in its own layout.
//
// What it understands: a list written as a block sequence under its key,
//
//     colors:                                  vision:
//       - {name: red, y: [40, 220], ...}         floor_colors:
//       - name: green        # block map           - {name: floor, ...}
//         y: [40, 220]
//
// entries as one-line flow maps or as block maps; a replaced one-line entry
// keeps its trailing comment. The new entry is one flow-map line at the
// list's indentation. A list written inline (`colors: [{...}]`) is refused.
// A missing list is added — `colors:` at the end of the file, `floor_colors:`
// under `vision:` (added too when absent) — with the entries in force (the
// defaults the scenario used without the list, so that e.g. the robots'
// colours stay defined), the new one replacing its namesake or appended.

#include <string>
#include <vector>

#include "omniform/config/robot_config.h"

namespace omniform::vision {

/// Which list of a scenario file a colour belongs to.
enum class ColorList {
  kColors,       ///< top-level `colors:` (collar colours; entries carry the paint `yuv`)
  kFloorColors,  ///< `vision:` → `floor_colors:` (no `yuv`)
};

struct ColorEdit {
  std::string text;       ///< the whole file after the edit
  bool replaced = false;  ///< an entry of that name was replaced (false: appended)
};

/// One entry as written, e.g. `{name: red, y: [40, 220], u: [108, 148], v: [178, 218], yuv: [128, 128, 198]}`
/// (`yuv` only when `with_paint`).
std::string FormatColorEntry(const config::ColorConfig& color, bool with_paint);

/// Whether `name` can be written unquoted as an entry's name: letters,
/// digits, '_' and '-', not empty.
bool IsPlainColorName(const std::string& name);

/// `text` with `color` written into `list`. `in_force` is the list the
/// scenario uses now (what is written when the list is absent from the
/// text). An absent name is appended only when `allow_add`. Throws
/// std::invalid_argument naming the line (1-based) and what was expected
/// for a list this edit cannot handle, an absent name without `allow_add`,
/// or a name that is not plain.
ColorEdit WriteColorEntry(const std::string& text, ColorList list, const config::ColorConfig& color,
                          const std::vector<config::ColorConfig>& in_force, bool allow_add);

}  // namespace omniform::vision
