#pragma once
// Where the bridge's live objects say what happened (a vanished device, a
// watchdog stop, a refused frame): one line each, meant for the operator.

#include <functional>
#include <string>

namespace omniform::bridge {

/// One line for the operator; formation_bridge prints it on stderr.
using Reporter = std::function<void(const std::string& line)>;

/// `report` itself, or (when empty) one that prints "formation_bridge: <line>" on stderr.
Reporter ReporterOrStderr(Reporter report);

}  // namespace omniform::bridge
