// dentibot: the robot's program.
//   dentibot sim [options]   runs dentibot-sim (beside this binary)
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <vector>

namespace {

// `dentibot sim ...` is the simulator's program, dentibot-sim, installed
// beside this one: the robot binary holds no simulator code.
int execSimulator(int argc, char** argv) {
  char self[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) {
    std::fprintf(stderr, "dentibot: cannot find its own path: %s\n", std::strerror(errno));
    return 2;
  }
  self[n] = '\0';
  char* slash = std::strrchr(self, '/');
  if (slash == nullptr) return 2;
  char target[PATH_MAX + 16];
  std::snprintf(target, sizeof target, "%.*s/dentibot-sim", static_cast<int>(slash - self), self);
  std::vector<char*> args;
  args.push_back(target);
  for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  execv(target, args.data());
  std::fprintf(stderr, "dentibot: cannot run the simulator %s: %s\n", target, std::strerror(errno));
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "sim") == 0) return execSimulator(argc, argv);
  return execSimulator(argc, argv);
}
