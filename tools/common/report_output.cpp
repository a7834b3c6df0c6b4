#include "report_output.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>

namespace dentibot::tools {

bool makeDirectories(const std::string& dir, std::string& why) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    why = dir + ": " + ec.message();
    return false;
  }
  if (!std::filesystem::is_directory(dir, ec)) {
    why = dir + ": not a directory";
    return false;
  }
  return true;
}

namespace {

bool writeText(const std::string& path, const std::string& text, const char* mode, std::string& why) {
  std::FILE* f = std::fopen(path.c_str(), mode);
  if (f == nullptr) {
    why = path + ": " + std::strerror(errno);
    return false;
  }
  const std::size_t n = std::fwrite(text.data(), 1, text.size(), f);
  const int write_errno = errno;
  const bool flushed = std::fflush(f) == 0;
  const int flush_errno = errno;
  const bool closed = std::fclose(f) == 0;
  if (n != text.size() || !flushed || !closed) {
    why = path + ": " + std::strerror(n != text.size() ? write_errno : !flushed ? flush_errno : errno);
    return false;
  }
  return true;
}

}  // namespace

bool writeTextFile(const std::string& path, const std::string& text, std::string& why) {
  return writeText(path, text, "w", why);
}

bool writeNewTextFile(const std::string& path, const std::string& text, std::string& why) {
  if (!writeText(path, text, "wx", why)) {
    if (errno == EEXIST) why = path + ": exists; it is never written over";
    return false;
  }
  return true;
}

bool writeTextFile(const std::string& path, const std::string& text) {
  std::string why;
  if (writeTextFile(path, text, why)) return true;
  std::cerr << "error: " << why << "\n";
  return false;
}

bool writeGnuplotScript(const std::string& dir, const std::string& script_name, const std::string& script, bool run) {
  const std::string path = dir + "/" + script_name;
  if (!writeTextFile(path, script)) return false;
  if (!run) return true;
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    std::cerr << "warning: cannot start gnuplot for " << path << ": " << std::strerror(errno) << "\n";
    return true;
  }
  if (pid == 0) {
    if (chdir(dir.c_str()) != 0) _exit(126);
    execlp("gnuplot", "gnuplot", script_name.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::cerr << "warning: gnuplot failed on " << path
              << (WIFEXITED(status) && WEXITSTATUS(status) == 127 ? " (gnuplot not installed?)" : "") << "\n";
  }
  return true;
}

}  // namespace dentibot::tools
