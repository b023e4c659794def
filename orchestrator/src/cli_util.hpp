// Small helpers shared by the commands (not installed).
#pragma once

#include <optional>
#include <string>

namespace bdl::orchestrator {

// Writes "orchestrator: error: MESSAGE" (one line) on standard error; returns 1.
int error_line(const std::string& message);

// The whole file, byte for byte; nullopt when it cannot be opened.
std::optional<std::string> read_file(const std::string& path);

// The run log: "[HH:MM:SS] message" lines on standard output.
void setup_logging();

}  // namespace bdl::orchestrator
