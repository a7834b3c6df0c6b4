#include "report_output.h"

#include <cstdlib>
#include <fstream>
#include <iostream>

namespace dentibot::tools {

bool writeTextFile(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  if (!f) return false;
  f << text;
  return static_cast<bool>(f);
}

bool writeGnuplotScript(const std::string& dir, const std::string& script_name, const std::string& script, bool run) {
  const std::string path = dir + "/" + script_name;
  if (!writeTextFile(path, script)) return false;
  if (!run) return true;
  const std::string cmd = "cd '" + dir + "' && gnuplot '" + script_name + "'";
  if (std::system(cmd.c_str()) != 0) std::cerr << "warning: gnuplot failed on " << path << "\n";
  return true;
}

}  // namespace dentibot::tools
