// A fresh directory under /tmp for one test, removed with everything in it
// when the object goes out of scope, so that test runs leave nothing
// behind.
#pragma once

#include <stdlib.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>

namespace dentibot::test_support {

class TempDir {
 public:
  // /tmp/dentibot-<name>-XXXXXX; path() is empty if it could not be made.
  explicit TempDir(const std::string& name) {
    std::string tmpl = "/tmp/dentibot-" + name + "-XXXXXX";
    if (::mkdtemp(tmpl.data()) != nullptr) path_ = tmpl;
  }
  ~TempDir() {
    if (path_.empty()) return;
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
    if (ec) std::fprintf(stderr, "TempDir: could not remove %s: %s\n", path_.c_str(), ec.message().c_str());
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

}  // namespace dentibot::test_support
