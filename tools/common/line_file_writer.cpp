#include "line_file_writer.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace dentibot::tools {

LineFileWriter::~LineFileWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

bool LineFileWriter::open(const std::string& path) {
  path_ = path;
  struct stat st {};
  const bool special = stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode);
  file_ = std::fopen(path.c_str(), special ? "w" : "wx");
  if (file_ == nullptr) {
    std::fprintf(stderr, "%s: cannot write %s: %s%s\n", program_, path.c_str(), std::strerror(errno),
                 errno == EEXIST ? " (an existing file is never overwritten: remove it or choose another name)" : "");
    return false;
  }
  return true;
}

bool LineFileWriter::write(const char* line, std::size_t length) {
  if (file_ == nullptr) return true;
  if (std::fwrite(line, 1, length, file_) != length || std::fputc('\n', file_) == EOF) return fail();
  return true;
}

bool LineFileWriter::close() {
  if (file_ == nullptr) return true;
  struct stat st {};
  const bool regular = fstat(fileno(file_), &st) == 0 && S_ISREG(st.st_mode);
  const bool flushed = std::fflush(file_) == 0 && (!regular || fsync(fileno(file_)) == 0);
  const int saved = errno;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!flushed || !closed) {
    errno = flushed ? errno : saved;
    return fail();
  }
  return true;
}

bool LineFileWriter::fail() {
  std::fprintf(stderr, "%s: writing %s failed: %s (the %s is incomplete)\n", program_, path_.c_str(),
               std::strerror(errno), what_);
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
  return false;
}

}  // namespace dentibot::tools
