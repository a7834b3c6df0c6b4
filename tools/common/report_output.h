// Writing the host tools' reports: folders, text files and gnuplot scripts
// run in the output folder (the PNGs are drawn from the CSVs next to them).
// No shell is involved anywhere: a path with quotes or ';' is a path.
#pragma once

#include <string>

namespace dentibot::tools {

// Creates dir and its parents; false with the reason (errno text).
bool makeDirectories(const std::string& dir, std::string& why);

// False with the reason when the file cannot be written whole (every write
// and the close are checked: a full disk is an error, not a short file).
bool writeTextFile(const std::string& path, const std::string& text, std::string& why);
bool writeTextFile(const std::string& path, const std::string& text);
// The same for a file that must not exist yet (never written over: EEXIST
// is an error naming it).
bool writeNewTextFile(const std::string& path, const std::string& text, std::string& why);

// Writes dir/script_name; when `run`, runs gnuplot on it inside dir (an
// argument vector, no shell). False when the script cannot be written; a
// failing or missing gnuplot is reported on stderr but is not an error (the
// CSV and Markdown stand without plots).
bool writeGnuplotScript(const std::string& dir, const std::string& script_name, const std::string& script, bool run);

}  // namespace dentibot::tools
