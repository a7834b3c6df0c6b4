// libFuzzer: the Meca500 channel's message framing (TcpMessageChannel) over
// a real stream socket: whatever bytes the peer sends, in whatever pieces,
// every message handed out fits the caller's buffer, holds no terminator,
// and the channel never reads or writes out of bounds. The first two bytes
// choose the caller's buffer size and the piece size.
#include <sys/socket.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "dentibot/drivers/tcp_message_channel.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const std::size_t capacity = 1 + data[0] % 200;
  const std::size_t piece = 1 + data[1] % 64;
  data += 2;
  size -= 2;
  int fds[2];
  if (socketpair(AF_UNIX, SOCK_STREAM, 0, fds) != 0) return 0;
  dentibot::drivers::TcpMessageChannel channel(fds[0]);
  char buffer[256];
  std::size_t sent = 0;
  bool writer_open = true;
  for (int rounds = 0; rounds < 100000; ++rounds) {
    if (sent < size) {
      const std::size_t n = size - sent < piece ? size - sent : piece;
      if (write(fds[1], data + sent, n) != static_cast<ssize_t>(n)) std::abort();
      sent += n;
    } else if (writer_open) {
      close(fds[1]);
      writer_open = false;
    }
    dentibot::hal::ChannelResult r;
    do {  // drain what has arrived
      std::size_t length = 0;
      r = channel.receive(buffer, capacity, length, 0);
      if (r == dentibot::hal::ChannelResult::kOk) {
        if (length >= capacity) std::abort();  // room for the terminating NUL
        if (std::memchr(buffer, '\0', length) != nullptr || std::memchr(buffer, '\n', length) != nullptr) std::abort();
      }
    } while (r == dentibot::hal::ChannelResult::kOk || r == dentibot::hal::ChannelResult::kOverflow);
    if (r == dentibot::hal::ChannelResult::kClosed) break;
  }
  if (writer_open) close(fds[1]);
  return 0;
}
