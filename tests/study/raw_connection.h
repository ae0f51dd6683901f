// A raw connection to a study server under test, for what httplib's client does not do: partial,
// slow, pipelined or endless requests, connections left open or silent, and the same over a TLS
// client of our own (tests/study/server_test.cc, server_tls_test.cc).
#pragma once

#include <catch2/catch.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <openssl/ssl.h>

#include <cstdint>
#include <string>
#include <utility>

namespace aplnav::test {

// A TCP connection to 127.0.0.1:`port`, optionally with a TLS client (no certificate check) over it.
class RawConnection {
 public:
  explicit RawConnection(int port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    REQUIRE(fd_ >= 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    REQUIRE(::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof(a)) == 0);
    // no read waits longer than 30 s (a test's failure, not a measurement)
    timeval limit{30, 0};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &limit, sizeof(limit));
  }
  ~RawConnection() {
    if (ssl_) SSL_free(ssl_);
    if (ctx_) SSL_CTX_free(ctx_);
    ::close(fd_);
  }
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;

  // The TLS handshake as a client; true when it succeeded. Later sends and reads go through it.
  bool start_tls() {
    ctx_ = SSL_CTX_new(TLS_client_method());
    ssl_ = SSL_new(ctx_);
    SSL_set_fd(ssl_, fd_);
    return SSL_connect(ssl_) == 1;
  }
  // False once the server has closed the connection.
  bool send_all(const std::string& data) {
    if (ssl_) return SSL_write(ssl_, data.data(), static_cast<int>(data.size())) == static_cast<int>(data.size());
    std::size_t sent = 0;
    while (sent < data.size()) {
      const ssize_t n = ::send(fd_, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) return false;
      sent += static_cast<std::size_t>(n);
    }
    return true;
  }
  // True when the server has sent something (or closed) within `ms`.
  bool readable(int ms) {
    pollfd p{fd_, POLLIN, 0};
    return ::poll(&p, 1, ms) > 0;
  }
  // One response: headers and a body of its Content-Length, or what came until the server closed or
  // 30 s without data. Bytes after it are kept for the next one.
  std::string response() {
    for (;;) {
      const auto end = in_.find("\r\n\r\n");
      if (end != std::string::npos) {
        const auto cl = in_.find("Content-Length: ");
        if (cl != std::string::npos && cl < end) {
          const std::size_t size = end + 4 + std::stoul(in_.substr(cl + 16, in_.find("\r\n", cl) - cl - 16));
          if (in_.size() >= size) {
            std::string out = in_.substr(0, size);
            in_.erase(0, size);
            return out;
          }
        }
      }
      char buf[4096];
      const int n = ssl_ ? SSL_read(ssl_, buf, sizeof(buf)) : static_cast<int>(::recv(fd_, buf, sizeof(buf), 0));
      if (n <= 0) return std::exchange(in_, "");
      in_.append(buf, static_cast<std::size_t>(n));
    }
  }
  // True while the server keeps the connection: nothing to read and no end of stream.
  bool open() {
    if (!readable(0)) return true;
    char c;
    return ::recv(fd_, &c, 1, MSG_PEEK | MSG_DONTWAIT) > 0;
  }
  // Waits (30 s at most) for the end of the stream; true if the server closed it with no bytes before.
  bool closed_by_server() {
    char c;
    return readable(30000) && ::recv(fd_, &c, 1, 0) == 0;
  }

 private:
  int fd_ = -1;
  SSL_CTX* ctx_ = nullptr;
  SSL* ssl_ = nullptr;
  std::string in_;  // bytes received and not yet returned
};

// The status of a raw response ("HTTP/1.1 200 OK..."), 0 if it is none.
inline int status_of(const std::string& response) {
  return response.size() > 12 && response.compare(0, 9, "HTTP/1.1 ") == 0 ? std::stoi(response.substr(9, 3)) : 0;
}

}  // namespace aplnav::test
