// The rig on loopback (README "Network"): ROS 1 has no authentication, and roscpp's TCPROS server binds
// every interface (0.0.0.0) whatever ROS_IP says; Python nodes and roscpp's XML-RPC follow ROS_IP. Loaded
// with LD_PRELOAD by the devel space's environment hook while TRIBO_NETWORK is "loopback" (the default),
// this turns a bind to 0.0.0.0 (or ::) into a bind to 127.0.0.1 (or ::1) in every process of the rig:
// the master, rosout, our nodes, rosbag, rviz. Other binds pass through unchanged.
#include <dlfcn.h>
#include <netinet/in.h>
#include <cstring>
#include <sys/socket.h>

using BindFunction = int (*)(int, const sockaddr*, socklen_t);

extern "C" int bind(int fd, const struct sockaddr* address, socklen_t length) {
  static BindFunction real_bind = nullptr;
  if (!real_bind) real_bind = reinterpret_cast<BindFunction>(dlsym(RTLD_NEXT, "bind"));
  if (address && address->sa_family == AF_INET && length >= sizeof(struct sockaddr_in)) {
    struct sockaddr_in local;
    memcpy(&local, address, sizeof local);
    if (local.sin_addr.s_addr == htonl(INADDR_ANY)) {
      local.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      return real_bind(fd, reinterpret_cast<const sockaddr*>(&local), sizeof local);
    }
  } else if (address && address->sa_family == AF_INET6 && length >= sizeof(struct sockaddr_in6)) {
    struct sockaddr_in6 local;
    memcpy(&local, address, sizeof local);
    if (memcmp(&local.sin6_addr, &in6addr_any, sizeof in6addr_any) == 0) {
      local.sin6_addr = in6addr_loopback;
      return real_bind(fd, reinterpret_cast<const sockaddr*>(&local), sizeof local);
    }
  }
  return real_bind(fd, address, length);
}
