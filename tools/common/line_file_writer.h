// A line-by-line output file of a bench tool (a capture, a CSV): never
// written over when it exists as a regular file; a FIFO or a device (a pipe
// to canplayer, /dev/stdout) is written to as it is. Every write, the flush,
// fsync (regular files) and the close are checked; the first failure is
// reported on stderr with the errno text, the file is closed, and false is
// returned from then on.
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>

namespace dentibot::tools {

class LineFileWriter {
 public:
  // program: the tool's name for messages; what: "log", "CSV", ...
  LineFileWriter(const char* program, const char* what) : program_(program), what_(what) {}
  LineFileWriter(const LineFileWriter&) = delete;
  LineFileWriter& operator=(const LineFileWriter&) = delete;
  ~LineFileWriter();

  // False (message printed) when it cannot be created; errno is EEXIST for
  // an existing file.
  bool open(const std::string& path);
  bool isOpen() const { return file_ != nullptr; }
  // One line; its newline is added. True without a file open.
  bool write(const char* line, std::size_t length);
  bool write(const std::string& line) { return write(line.data(), line.size()); }
  bool close();

 private:
  bool fail();
  const char* program_;
  const char* what_;
  std::string path_;
  std::FILE* file_ = nullptr;
};

}  // namespace dentibot::tools
