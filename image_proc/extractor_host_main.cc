// povscan_extractor_host: runs one stripe-extractor plug-in for povscan (image_proc/
// extractor_plugin.h), so that a plug-in that crashes or hangs takes down only this process.
// Usage (by povscan only): povscan_extractor_host SOCKET_FD SHM_FD PLUGIN_PATH. Says Hello, then
// answers one Request per image until povscan closes the socket.

#include <dlfcn.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "image_proc/extractor_host_protocol.h"

namespace {

using namespace povscan::image_proc::host;

void Copy(char* to, const char* from) { std::snprintf(to, kMessageChars, "%s", from ? from : ""); }

bool Send(int fd, const void* msg, size_t n) {
  return send(fd, msg, n, MSG_NOSIGNAL) == static_cast<ssize_t>(n);
}

// Loads the plug-in; the Hello says whether it is usable.
const povscan_extractor* Load(const char* path, Hello* hello) {
  void* lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
  if (!lib) {
    hello->status = kLoadFailed;
    Copy(hello->message, dlerror());
    return nullptr;
  }
  auto entry = reinterpret_cast<povscan_extractor_entry_fn>(dlsym(lib, POVSCAN_EXTRACTOR_ENTRY));
  if (!entry) {
    hello->status = kNoEntry;
    return nullptr;
  }
  const povscan_extractor* d = entry();
  if (!d) {
    hello->status = kNullDescriptor;
    return nullptr;
  }
  hello->abi_version = d->abi_version;
  if (d->abi_version != POVSCAN_EXTRACTOR_ABI_VERSION) {
    hello->status = kWrongVersion;
    return nullptr;
  }
  if (!d->extract) {
    hello->status = kNullDescriptor;
    return nullptr;
  }
  return d;
}

// Runs the plug-in on the band in `shm` (mapped, at least r.shm_bytes long).
Reply Extract(const povscan_extractor* d, const Request& r, char* shm) {
  const ShmLayout layout(r.width, r.last_row - r.first_row + 1);
  povscan_image_band band{reinterpret_cast<const float*>(shm + layout.pixels),
                          r.width,
                          r.width,
                          r.height,
                          r.first_row,
                          r.last_row};
  Reply reply;
  povscan_stripe_out out{reinterpret_cast<double*>(shm + layout.row),
                         reinterpret_cast<uint8_t*>(shm + layout.valid),
                         reinterpret_cast<double*>(shm + layout.confidence),
                         reply.message,
                         sizeof(reply.message)};
  for (int u = 0; u < r.width; ++u) {
    out.row[u] = std::nan("");
    out.valid[u] = 0;
    out.confidence[u] = 0;
  }
  reply.status = d->extract(&band, &r.params, &out);
  reply.message[sizeof(reply.message) - 1] = '\0';
  return reply;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "povscan_extractor_host: started by povscan only\n");
    return 2;
  }
  signal(SIGINT, SIG_IGN);  // Ctrl-C is povscan's to handle; it then closes the socket
  signal(SIGQUIT, SIG_IGN);
  // A host ends when povscan closes the socket; one stuck in a plug-in when povscan dies ends when
  // its parent is gone (PR_SET_PDEATHSIG would fire when the povscan *thread* that started it
  // exits, which kills the hosts of a finished worker thread).
  const pid_t parent = getppid();
  std::thread([parent] {
    while (getppid() == parent) sleep(1);
    _exit(3);
  }).detach();
  dup2(2, 1);  // a plug-in's printf must not mix into povscan's standard output
  const int sock = std::atoi(argv[1]), shm_fd = std::atoi(argv[2]);
  Hello hello;
  const povscan_extractor* d = Load(argv[3], &hello);
  if (!Send(sock, &hello, sizeof(hello)) || !d) return 0;
  char* shm = nullptr;
  size_t mapped = 0;
  for (Request r; recv(sock, &r, sizeof(r), 0) == static_cast<ssize_t>(sizeof(r));) {
    if (r.shm_bytes > mapped) {
      if (shm) munmap(shm, mapped);
      void* p = mmap(nullptr, r.shm_bytes, PROT_READ | PROT_WRITE, MAP_SHARED, shm_fd, 0);
      if (p == MAP_FAILED) return 3;
      shm = static_cast<char*>(p);
      mapped = r.shm_bytes;
    }
    const Reply reply = Extract(d, r, shm);
    if (!Send(sock, &reply, sizeof(reply))) return 0;
  }
  return 0;
}
