// Writing the host tools' reports: text files and gnuplot scripts run in
// the output folder (the PNGs are drawn from the CSVs next to them).
#pragma once

#include <string>

namespace dentibot::tools {

// False when the file cannot be written.
bool writeTextFile(const std::string& path, const std::string& text);

// Writes dir/script_name; when `run`, runs gnuplot on it inside dir.
// False when the script cannot be written; a failing gnuplot is reported on
// stderr but is not an error (the CSV and Markdown stand without plots).
bool writeGnuplotScript(const std::string& dir, const std::string& script_name, const std::string& script, bool run);

}  // namespace dentibot::tools
