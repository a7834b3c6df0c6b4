#include "dentibot/firmware/blackbox/blackbox_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>

#include "dentibot/firmware/background_thread.h"
#include "dentibot/firmware/le_bytes.h"

namespace dentibot::firmware::blackbox {

namespace {

constexpr std::uint8_t kFileMagic[4] = {'D', 'B', 'B', 'X'};
// magic, major, minor, header size, record size, period, wall start
constexpr std::size_t kFixedHeader = 4 + 2 + 2 + 4 + 4 + 8 + 8;

void putString(std::vector<std::uint8_t>& out, const std::string& s) {
  std::uint8_t len[4];
  LeWriter(len).u32(static_cast<std::uint32_t>(s.size()));
  out.insert(out.end(), len, len + 4);
  out.insert(out.end(), s.begin(), s.end());
}

std::string errnoText(const char* what, const std::string& name) {
  return std::string(what) + " " + name + ": " + std::strerror(errno);
}

}  // namespace

std::int64_t wallClockNowNs() {
  timespec ts{};
  (void)clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::vector<std::uint8_t> encodeHeader(const FileHeader& h) {
  std::vector<std::uint8_t> out(kFixedHeader);
  LeWriter w(out.data());
  for (std::uint8_t m : kFileMagic) w.u8(m);
  w.u16(h.version_major);
  w.u16(h.version_minor);
  w.u32(0);  // header size, below
  w.u32(h.record_size);
  w.i64(h.period_ns);
  w.i64(h.wall_start_ns);
  putString(out, h.build);
  putString(out, h.producer);
  putString(out, h.configuration);
  const std::size_t size = out.size() + 4;
  LeWriter(out.data() + 8).u32(static_cast<std::uint32_t>(size));
  std::uint8_t crc[4];
  LeWriter(crc).u32(crc32Of(out.data(), out.size()));
  out.insert(out.end(), crc, crc + 4);
  return out;
}

// --- writer

bool BlackBoxWriter::open(const std::string& path, const FileHeader& header, const WriterConfig& config,
                          std::string& why) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    why = errno == EEXIST ? "black box " + path + " exists already (a record is never overwritten)"
                          : errnoText("cannot create the black box", path);
    return false;
  }
  if (!openFd(fd, path, header, config, why)) {
    ::close(fd);
    return false;
  }
  return true;
}

bool BlackBoxWriter::openFd(int fd, const std::string& name, const FileHeader& header, const WriterConfig& config,
                            std::string& why) {
  close();
  struct stat st {};
  if (fstat(fd, &st) != 0) {
    why = errnoText("cannot stat the black box", name);
    return false;
  }
  regular_ = S_ISREG(st.st_mode);
  fd_ = fd;
  name_ = name;
  cfg_ = config;
  FileHeader h = header;
  h.record_size = static_cast<std::uint32_t>(tickRecordSize());
  const std::vector<std::uint8_t> bytes = encodeHeader(h);
  if (!writeAll(bytes.data(), bytes.size())) {
    why = "cannot write the black box's header to " + name + ": " + std::strerror(last_errno_.load());
    fd_ = -1;
    return false;
  }
  if (regular_ && fsync(fd_) != 0) {
    why = errnoText("cannot sync the black box", name);
    fd_ = -1;
    return false;
  }
  stop_ = false;
  thread_ = std::thread([this] { run(); });
  return true;
}

void BlackBoxWriter::close() {
  if (thread_.joinable()) {
    stop_ = true;
    thread_.join();
  }
  if (fd_ >= 0) {
    sync();
    if (::close(fd_) != 0) last_errno_ = errno;
    fd_ = -1;
  }
}

bool BlackBoxWriter::writeAll(const std::uint8_t* p, std::size_t n) {
  while (n > 0) {
    const ssize_t k = ::write(fd_, p, n);
    if (k < 0) {
      if (errno == EINTR) continue;
      last_errno_ = errno;
      return false;
    }
    if (k == 0) {
      last_errno_ = EIO;
      return false;
    }
    p += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}

void BlackBoxWriter::sync() {
  if (!regular_ || fd_ < 0) return;
  if (fdatasync(fd_) != 0) {
    last_errno_ = errno;
    return;
  }
  fsyncs_.fetch_add(1, std::memory_order_relaxed);
}

void BlackBoxWriter::run() {
  leaveRealTime(cfg_.rt_cpu);
  const std::size_t rs = tickRecordSize();
  constexpr std::size_t kBatch = 64;
  std::vector<std::uint8_t> batch(rs * kBatch);
  TickRecord r;
  auto last_sync = std::chrono::steady_clock::now();
  const auto sync_every = std::chrono::duration<double>(cfg_.fsync_period_s);
  for (;;) {
    const bool stopping = stop_.load();
    bool any = false;
    for (;;) {
      std::size_t n = 0;
      while (n < kBatch && ring_->pop(r)) encodeTick(r, batch.data() + rs * n++);
      if (n == 0) break;
      any = true;
      if (writeAll(batch.data(), rs * n)) {
        written_.fetch_add(n, std::memory_order_relaxed);
      } else {
        write_lost_.fetch_add(n, std::memory_order_relaxed);
      }
    }
    const auto now = std::chrono::steady_clock::now();
    if (any && now - last_sync >= sync_every) {
      sync();
      last_sync = now;
    }
    if (stopping) return;  // drained once more after the stop was asked
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

// --- reader

BlackBoxReader::~BlackBoxReader() {
  if (file_ != nullptr) std::fclose(file_);
}

bool BlackBoxReader::open(const std::string& path, std::string& why) {
  file_ = std::fopen(path.c_str(), "rb");
  if (file_ == nullptr) {
    why = errnoText("cannot open", path);
    return false;
  }
  struct stat st {};
  if (fstat(fileno(file_), &st) != 0) {
    why = errnoText("cannot stat", path);
    return false;
  }
  file_size_ = static_cast<std::uint64_t>(st.st_size);
  std::uint8_t fixed[kFixedHeader];
  if (std::fread(fixed, 1, sizeof fixed, file_) != sizeof fixed) {
    why = path + ": shorter than a black-box header (" + std::to_string(file_size_) + " bytes)";
    return false;
  }
  if (std::memcmp(fixed, kFileMagic, sizeof kFileMagic) != 0) {
    why = path + ": not a black box (no \"DBBX\" at its start)";
    return false;
  }
  LeReader h(fixed + 4);
  header_.version_major = h.u16();
  header_.version_minor = h.u16();
  const std::uint32_t header_size = h.u32();
  header_.record_size = h.u32();
  header_.period_ns = h.i64();
  header_.wall_start_ns = h.i64();
  if (header_.version_major != kFileVersionMajor) {
    why = path + ": black-box version " + std::to_string(header_.version_major) + "." +
          std::to_string(header_.version_minor) + "; this build reads version " + std::to_string(kFileVersionMajor);
    return false;
  }
  if (header_size < kFixedHeader + 16 || header_size > file_size_) {
    why = path + ": the header is cut or corrupt (declares " + std::to_string(header_size) + " bytes, the file has " +
          std::to_string(file_size_) + ")";
    return false;
  }
  std::vector<std::uint8_t> all(header_size);
  std::memcpy(all.data(), fixed, sizeof fixed);
  if (std::fread(all.data() + sizeof fixed, 1, header_size - sizeof fixed, file_) != header_size - sizeof fixed) {
    why = errnoText("cannot read the header of", path);
    return false;
  }
  if (LeReader(all.data() + header_size - 4).u32() != crc32Of(all.data(), header_size - 4)) {
    why = path + ": the header's CRC-32 does not match (corrupt header)";
    return false;
  }
  std::size_t at = kFixedHeader;
  for (std::string* s : {&header_.build, &header_.producer, &header_.configuration}) {
    if (at + 4 > header_size - 4) {
      why = path + ": the header's strings overrun it (corrupt header)";
      return false;
    }
    const std::uint32_t len = LeReader(all.data() + at).u32();
    at += 4;
    if (len > header_size - 4 - at) {
      why = path + ": the header's strings overrun it (corrupt header)";
      return false;
    }
    s->assign(reinterpret_cast<const char*>(all.data() + at), len);
    at += len;
  }
  if (header_.record_size != tickRecordSize()) {
    why = path + ": tick records of " + std::to_string(header_.record_size) + " bytes; this build's are " +
          std::to_string(tickRecordSize()) + " (another minor version of the record)";
    return false;
  }
  data_start_ = header_size;
  offset_ = data_start_;
  buf_.resize(header_.record_size);
  const std::uint64_t data = file_size_ - data_start_;
  report_.trailing_bytes = data % header_.record_size;
  return true;
}

bool BlackBoxReader::next(TickRecord& out) {
  if (file_ == nullptr) return false;
  for (;;) {
    if (file_size_ - offset_ < buf_.size()) return false;  // a cut record is not read
    if (std::fread(buf_.data(), 1, buf_.size(), file_) != buf_.size()) return false;
    offset_ += buf_.size();
    TickRecord r;
    if (decodeTick(buf_.data(), r) != TickDecode::kOk) {
      ++report_.crc_failures;
      continue;
    }
    if (have_tick_ && r.tick != report_.last_tick + 1) {
      ++report_.gaps;
      if (r.tick > report_.last_tick) report_.missing_ticks += r.tick - report_.last_tick - 1;
    }
    if (!have_tick_) report_.first_tick = r.tick;
    have_tick_ = true;
    report_.last_tick = r.tick;
    ++report_.records;
    out = r;
    return true;
  }
}

}  // namespace dentibot::firmware::blackbox
