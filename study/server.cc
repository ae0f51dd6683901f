// The study interface's HTTP binding: page files, routes onto study/api.h, connection handling with
// its limits (and TLS), Host and Origin checks, headers and JSON errors (study/server.h).
#include "study/server.h"

// after Eigen (through study/server.h): glibc's <resolv.h>, which httplib includes, defines a macro
// `_res` that Eigen uses as a name
#include <httplib.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <mutex>
#include <set>
#include <utility>
#include <vector>

#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/ssl.h>
#include <openssl/x509.h>

#include "worlds/errors.h"

namespace aplnav::study {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

struct StaticFile {
  std::string body;
  std::string mime;
};

// The page's files: the only paths outside /api the server answers.
const std::vector<std::pair<std::string, std::pair<std::string, std::string>>>& page_files() {
  static const std::vector<std::pair<std::string, std::pair<std::string, std::string>>> files = {
      {"/", {"index.html", "text/html; charset=utf-8"}},
      {"/index.html", {"index.html", "text/html; charset=utf-8"}},
      {"/app.js", {"app.js", "text/javascript; charset=utf-8"}},
      {"/style.css", {"style.css", "text/css; charset=utf-8"}},
      {"/admin", {"admin.html", "text/html; charset=utf-8"}},
      {"/admin.js", {"admin.js", "text/javascript; charset=utf-8"}},
  };
  return files;
}

// @throws InputError if the page file is missing.
std::string read_page_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": page file missing; --web DIR must hold index.html, app.js, style.css, admin.html and admin.js");
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string error_body(const std::string& message) {
  return json{{"error", message}}.dump(-1, ' ', false, json::error_handler_t::replace);
}

// --- TLS

struct SslContextFree {
  void operator()(SSL_CTX* c) const { SSL_CTX_free(c); }
};
struct SslFree {
  void operator()(SSL* s) const { SSL_free(s); }
};
using SslContext = std::unique_ptr<SSL_CTX, SslContextFree>;
using SslConnection = std::unique_ptr<SSL, SslFree>;

// The reason of the first error OpenSSL queued on this thread ("" without one); the queue is cleared.
std::string openssl_reason() {
  const unsigned long e = ERR_peek_error();
  const char* reason = e ? ERR_reason_error_string(e) : nullptr;
  std::string out = reason ? reason : e ? "error " + std::to_string(e) : "";
  ERR_clear_error();
  return out;
}

// A TLS file's text: a regular file of at most 1 MiB (PEM files are a few KiB; a device or a pipe
// would be read without end).
// @throws InputError naming the flag and file.
std::string read_tls_file(const std::string& flag, const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw InputError(flag + " " + path + ": no such file");
  if (!std::filesystem::is_regular_file(status)) throw InputError(flag + " " + path + ": not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(flag + " " + path + ": cannot be read (" + std::strerror(errno) + ")");
  std::string text;
  text.resize(1024 * 1024 + 1);
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > 1024 * 1024) throw InputError(flag + " " + path + ": larger than 1 MiB; not a PEM file");
  return text;
}

// The server's TLS context: TLS 1.2 or later, the certificate chain of `cert_file` and the private
// key of `key_file` (PEM, unencrypted), checked to belong together and the certificate to be valid now.
// @throws InputError naming the file and what is wrong, with OpenSSL's reason where it has one.
SslContext load_tls_context(const std::string& cert_file, const std::string& key_file) {
  const auto fail = [](const std::string& flag, const std::string& file, const std::string& what) {
    const std::string reason = openssl_reason();
    throw InputError(flag + " " + file + ": " + what + (reason.empty() ? "" : " (OpenSSL: " + reason + ")"));
  };
  // both files there and readable
  read_tls_file("--tls-cert", cert_file);
  const std::string key_text = read_tls_file("--tls-key", key_file);

  // the context: no renegotiation (a client's way to make the server compute), no compression
  ERR_clear_error();
  SslContext ctx(SSL_CTX_new(TLS_server_method()));
  if (!ctx) throw InputError("cannot make a TLS context (OpenSSL: " + openssl_reason() + ")");
  SSL_CTX_set_min_proto_version(ctx.get(), TLS1_2_VERSION);
  SSL_CTX_set_options(ctx.get(), SSL_OP_NO_RENEGOTIATION | SSL_OP_NO_COMPRESSION | SSL_OP_CIPHER_SERVER_PREFERENCE);
  SSL_CTX_set_mode(ctx.get(), SSL_MODE_ENABLE_PARTIAL_WRITE | SSL_MODE_ACCEPT_MOVING_WRITE_BUFFER);
  // an encrypted key fails instead of asking for its passphrase on the terminal
  pem_password_cb* no_passphrase = [](char*, int, int, void*) { return 0; };
  SSL_CTX_set_default_passwd_cb(ctx.get(), no_passphrase);

  // the certificate chain, and the certificate valid now
  if (SSL_CTX_use_certificate_chain_file(ctx.get(), cert_file.c_str()) != 1) {
    fail("--tls-cert", cert_file, "not a certificate chain in PEM (-----BEGIN CERTIFICATE-----, the server's first)");
  }
  X509* cert = SSL_CTX_get0_certificate(ctx.get());
  if (X509_cmp_current_time(X509_get0_notAfter(cert)) < 0) fail("--tls-cert", cert_file, "the certificate has expired");
  if (X509_cmp_current_time(X509_get0_notBefore(cert)) > 0) fail("--tls-cert", cert_file, "the certificate is not valid yet");

  // the key, read here so that a malformed key and another certificate's key are told apart
  std::unique_ptr<BIO, decltype(&BIO_free)> bio(BIO_new_mem_buf(key_text.data(), static_cast<int>(key_text.size())),
                                                &BIO_free);
  std::unique_ptr<EVP_PKEY, decltype(&EVP_PKEY_free)> key(
      bio ? PEM_read_bio_PrivateKey(bio.get(), nullptr, no_passphrase, nullptr) : nullptr, &EVP_PKEY_free);
  if (!key && key_text.find("ENCRYPTED") != std::string::npos) {
    fail("--tls-key", key_file, "the key is encrypted; give it without a passphrase (and readable only by this user)");
  }
  if (!key) fail("--tls-key", key_file, "not a private key in PEM (-----BEGIN PRIVATE KEY-----)");
  if (X509_check_private_key(cert, key.get()) != 1) {
    fail("--tls-key", key_file, "not the private key of the certificate in --tls-cert " + cert_file);
  }
  if (SSL_CTX_use_PrivateKey(ctx.get(), key.get()) != 1 || SSL_CTX_check_private_key(ctx.get()) != 1) {
    fail("--tls-key", key_file, "OpenSSL does not take this key with the certificate in --tls-cert " + cert_file);
  }
  ERR_clear_error();
  return ctx;
}

// --- connections

void close_socket(int sock, Clock::duration linger);

// Why a connection's stream stopped reading.
enum class StreamFailure { kNone, kTimeout, kHeaderTooLarge, kTooMuchData, kStopped, kClosed };

// A connection's socket as httplib's parser reads it, with the limits httplib 0.11 lacks: the request
// line and headers at most `max_header_bytes`, the body's bytes on the wire (chunk framing included)
// at most `max_body_wire_bytes`, the whole request within `request_timeout` of its start, each wait
// at most `io_timeout`, and every wait ended when the server stops. A read past a limit fails, which
// httplib answers as a bad request; failure() says which limit it was. One stream serves all the
// requests of a connection (begin_request() starts each), so that bytes read ahead are kept. With TLS
// (`ssl` given, on a non-blocking socket) it reads and writes through OpenSSL under the same limits,
// after handshake().
class BoundedStream : public httplib::Stream {
 public:
  struct Limits {
    std::size_t max_header_bytes;
    std::size_t max_body_wire_bytes;
    Clock::duration request_timeout;
    Clock::duration io_timeout;
  };

  BoundedStream(int sock, SSL* ssl, const Limits& limits, const std::atomic<int>& listening)
      : sock_(sock), ssl_(ssl), limits_(limits), listening_(listening) {}

  // The TLS handshake of a new connection, finished by `until` with each wait at most io_timeout:
  // false if it failed, timed out or the server stops (plain_http() then says whether a plain HTTP
  // request came instead).
  bool handshake(Clock::time_point until) {
    for (;;) {
      ERR_clear_error();
      const int r = SSL_accept(ssl_);
      if (r == 1) {
        tls_open_ = true;
        return true;
      }
      const int e = SSL_get_error(ssl_, r);
      if (e != SSL_ERROR_WANT_READ && e != SSL_ERROR_WANT_WRITE) {
        plain_http_ = e == SSL_ERROR_SSL && ERR_GET_REASON(ERR_peek_error()) == SSL_R_HTTP_REQUEST;
        ERR_clear_error();
        return false;
      }
      if (wait(e == SSL_ERROR_WANT_READ ? POLLIN : POLLOUT, std::min(until, Clock::now() + limits_.io_timeout)) <= 0) {
        return false;
      }
    }
  }
  bool plain_http() const { return plain_http_; }

  void begin_request() {
    deadline_ = Clock::now() + limits_.request_timeout;
    header_bytes_ = 0;
    body_bytes_ = 0;
    in_body_ = false;
    tail_ = 0;
  }

  // Waits up to `timeout` for the next request's first byte; false when none comes, the peer closed
  // or the server stops.
  bool wait_for_request(Clock::duration timeout) {
    if (buffered()) return true;
    return wait(POLLIN, Clock::now() + timeout) > 0;
  }

  bool is_readable() const override { return buffered() || wait(POLLIN, Clock::now() + limits_.io_timeout) > 0; }
  bool is_writable() const override { return wait(POLLOUT, Clock::now() + limits_.io_timeout) > 0; }

  ssize_t read(char* ptr, std::size_t size) override {
    if (failure_ != StreamFailure::kNone || size == 0) return -1;
    // more from the connection when the buffer is empty, within the request's deadline
    if (pos_ == len_) {
      const ssize_t n = fill();
      if (n <= 0) return n;
      pos_ = 0;
      len_ = static_cast<std::size_t>(n);
    }
    // hand out bytes up to the end of the headers or the budget left
    std::size_t n = std::min(size, len_ - pos_);
    std::size_t given = 0;
    while (given < n) {
      const char c = buffer_[pos_ + given];
      ++given;
      if (!in_body_) {
        if (++header_bytes_ > limits_.max_header_bytes) {
          failure_ = StreamFailure::kHeaderTooLarge;
          return -1;
        }
        // the blank line that ends the headers: \r\n\r\n
        tail_ = (c == '\n' && (tail_ == 1 || tail_ == 3)) || (c == '\r' && (tail_ == 0 || tail_ == 2)) ? tail_ + 1
                : c == '\r'                                                                            ? 1
                                                                                                       : 0;
        if (tail_ == 4) {
          in_body_ = true;
          break;
        }
      } else if (++body_bytes_ > limits_.max_body_wire_bytes) {
        failure_ = StreamFailure::kTooMuchData;
        return -1;
      }
    }
    std::memcpy(ptr, buffer_ + pos_, given);
    pos_ += given;
    return static_cast<ssize_t>(given);
  }

  ssize_t write(const char* ptr, std::size_t size) override {
    if (!ssl_) {
      if (!is_writable()) return -1;
      return ::send(sock_, ptr, size, MSG_NOSIGNAL);
    }
    // through TLS: what SSL_write took (partial writes are on), each wait at most io_timeout
    // (httplib::Server ignores SIGPIPE, which OpenSSL's write() to a closed peer would raise)
    if (size == 0) return 0;
    for (;;) {
      ERR_clear_error();
      const int n = SSL_write(ssl_, ptr, static_cast<int>(std::min<std::size_t>(size, 1 << 30)));
      if (n > 0) return n;
      const int e = SSL_get_error(ssl_, n);
      if (e != SSL_ERROR_WANT_READ && e != SSL_ERROR_WANT_WRITE) {
        broken();
        return -1;
      }
      if (wait(e == SSL_ERROR_WANT_READ ? POLLIN : POLLOUT, Clock::now() + limits_.io_timeout) <= 0) return -1;
    }
  }

  // Writes `data` without waiting for the peer (a refusal on the way out): what fits now.
  void write_now(const std::string& data) {
    if (!ssl_) {
      ::send(sock_, data.data(), data.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    } else if (tls_open_) {
      ERR_clear_error();
      if (SSL_write(ssl_, data.data(), static_cast<int>(data.size())) <= 0) broken();
    }
  }

  // Ends the connection: TLS's close_notify when the session is sound, then close_socket().
  void close(Clock::duration linger) {
    if (ssl_ && tls_open_) {
      ERR_clear_error();
      SSL_shutdown(ssl_);
      ERR_clear_error();
    }
    close_socket(sock_, linger);
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override { address(true, ip, port); }
  void get_local_ip_and_port(std::string& ip, int& port) const override { address(false, ip, port); }
  int socket() const override { return sock_; }

  StreamFailure failure() const { return failure_; }
  // The response being written ends the connection (a body left unread, a refused request).
  void close_after_response() { close_ = true; }
  bool must_close() const { return close_ || failure_ != StreamFailure::kNone; }

 private:
  // poll() for `events` until `until`, in short slices so that a stopping server is noticed: 1 ready,
  // 0 timed out, -1 stopped or failed.
  int wait(short events, Clock::time_point until) const {
    for (;;) {
      if (listening_.load() == INVALID_SOCKET) return -1;
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
      if (left <= 0) return 0;
      pollfd p{sock_, events, 0};
      const int r = ::poll(&p, 1, static_cast<int>(std::min<long long>(left, 100)));
      if (r > 0) return 1;
      if (r < 0 && errno != EINTR) return -1;
    }
  }

  // True if bytes of the connection are here to be read without waiting: in the buffer, or decrypted
  // by OpenSSL and not yet handed out (which poll() on the socket does not see).
  bool buffered() const { return pos_ < len_ || (ssl_ && SSL_pending(ssl_) > 0); }

  // Reads what has arrived into the buffer, each wait at most io_timeout and none past the request's
  // deadline: the bytes read, 0 (or -1) if the peer closed, -1 after a timeout or when the server
  // stops (failure() says which).
  ssize_t fill() {
    for (;;) {
      short events = POLLIN;
      // over TLS: try first (a record may be whole already), wait for what OpenSSL asks for
      if (ssl_) {
        ERR_clear_error();
        const int n = SSL_read(ssl_, buffer_, static_cast<int>(sizeof(buffer_)));
        if (n > 0) return n;
        const int e = SSL_get_error(ssl_, n);
        if (e == SSL_ERROR_WANT_WRITE) {
          events = POLLOUT;
        } else if (e != SSL_ERROR_WANT_READ) {
          if (e != SSL_ERROR_ZERO_RETURN) broken();
          failure_ = StreamFailure::kClosed;
          return 0;
        }
      }
      const int ready = wait(events, std::min(deadline_, Clock::now() + limits_.io_timeout));
      if (ready <= 0) {
        failure_ = ready < 0 ? StreamFailure::kStopped : StreamFailure::kTimeout;
        return -1;
      }
      if (!ssl_) {
        const ssize_t n = ::recv(sock_, buffer_, sizeof(buffer_), 0);
        if (n <= 0) failure_ = StreamFailure::kClosed;
        return n;
      }
    }
  }

  // After a fatal TLS error: no more TLS writes (OpenSSL forbids them, and close_notify too).
  void broken() {
    tls_open_ = false;
    ERR_clear_error();
  }

  void address(bool remote, std::string& ip, int& port) const {
    sockaddr_storage addr{};
    socklen_t len = sizeof(addr);
    const int r = remote ? getpeername(sock_, reinterpret_cast<sockaddr*>(&addr), &len)
                         : getsockname(sock_, reinterpret_cast<sockaddr*>(&addr), &len);
    char host[NI_MAXHOST] = "";
    char serv[NI_MAXSERV] = "";
    if (r == 0 && getnameinfo(reinterpret_cast<sockaddr*>(&addr), len, host, sizeof(host), serv, sizeof(serv),
                              NI_NUMERICHOST | NI_NUMERICSERV) == 0) {
      ip = host;
      port = std::atoi(serv);
    }
  }

  int sock_;
  SSL* ssl_;  // null without TLS
  bool tls_open_ = false;  // handshake done and no fatal error since
  bool plain_http_ = false;
  Limits limits_;
  const std::atomic<int>& listening_;
  char buffer_[4096];
  std::size_t pos_ = 0, len_ = 0;
  Clock::time_point deadline_ = Clock::now();
  std::size_t header_bytes_ = 0, body_bytes_ = 0;
  bool in_body_ = false;
  int tail_ = 0;  // how much of \r\n\r\n the last bytes were
  StreamFailure failure_ = StreamFailure::kNone;
  bool close_ = false;
};

// The stream of the request being handled on this thread (the handlers and the error handler run on
// the connection's thread, inside process_request()).
thread_local BoundedStream* t_stream = nullptr;

// Shuts the socket for writing, reads what the peer still sends for up to `linger` (so that the
// response is not lost to a reset when request bytes are left unread) and closes it.
void close_socket(int sock, Clock::duration linger) {
  ::shutdown(sock, SHUT_WR);
  const auto until = Clock::now() + linger;
  std::size_t drained = 0;
  char buf[4096];
  while (drained < 256 * 1024) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
    if (left <= 0) break;
    pollfd p{sock, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left)) <= 0) break;
    const ssize_t n = ::recv(sock, buf, sizeof(buf), 0);
    if (n <= 0) break;
    drained += static_cast<std::size_t>(n);
  }
  ::close(sock);
}

// A whole JSON error response, for what httplib cannot answer itself: a connection over the cap, a
// request line cut by a limit, plain HTTP to the HTTPS port.
std::string raw_error(int status, const char* reason, const std::string& message) {
  const std::string body = error_body(message);
  return "HTTP/1.1 " + std::to_string(status) + " " + reason +
         "\r\nContent-Type: application/json\r\nConnection: close\r\n" + (status == 503 ? "Retry-After: 2\r\n" : "") +
         "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
}

// Writes raw_error() to the connection without waiting for the peer.
void send_raw_error(BoundedStream& stream, int status, const char* reason, const std::string& message) {
  stream.write_now(raw_error(status, reason, message));
}

// httplib's server with its connections served here: at most `max_connections` at a time (the
// thread pool has more threads, so that the connection over the cap is answered 503 at once instead
// of waiting for a thread), each through a BoundedStream, idle ones closed after `idle_timeout`. With
// a TLS context every connection starts with the handshake, bounded as a request is.
class GuardedHttpServer : public httplib::Server {
 public:
  struct Settings {
    BoundedStream::Limits limits;
    int max_connections;
    Clock::duration idle_timeout;
    int keep_alive_max_requests;
    SSL_CTX* tls = nullptr;  // HTTPS only when set
  };

  explicit GuardedHttpServer(const Settings& settings) : settings_(settings) {
    const int threads = settings.max_connections + 8;
    new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<std::size_t>(threads)); };
  }

  // After binding: a listen backlog for the connection cap (httplib's is 5, so that a burst of new
  // connections waits for the kernel's SYN retries, a second or more each). Linux takes a second
  // listen() on a listening socket as a new backlog.
  void widen_backlog() {
    const int sock = svr_sock_.load();
    if (sock != INVALID_SOCKET) ::listen(sock, std::max(64, settings_.max_connections));
  }

 private:
  // httplib calls this (a virtual of httplib::Server, as its SSLServer does) for each accepted
  // connection, on a thread of the pool.
  bool process_and_close_socket(socket_t sock) override {
    // each write sent at once: httplib writes a response's headers and body apart, and without this
    // the body waits for the client's delayed ACK (about 40 ms a response on Linux)
    const int one = 1;
    ::setsockopt(sock, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    // over TLS: the connection's OpenSSL state, on a non-blocking socket (every wait is a poll())
    SslConnection ssl;
    if (settings_.tls) {
      ssl.reset(SSL_new(settings_.tls));
      const int flags = ::fcntl(sock, F_GETFL);
      if (!ssl || flags < 0 || ::fcntl(sock, F_SETFL, flags | O_NONBLOCK) < 0 || SSL_set_fd(ssl.get(), sock) != 1) {
        ERR_clear_error();
        ::close(sock);
        return false;
      }
    }
    BoundedStream stream(sock, ssl.get(), settings_.limits, svr_sock_);

    // the cap on open connections (over TLS answered after a handshake of at most a second)
    if (open_.fetch_add(1) >= settings_.max_connections) {
      if (!ssl || stream.handshake(Clock::now() + std::chrono::seconds(1))) {
        send_raw_error(stream, 503, "Service Unavailable",
                       "the study server has too many open connections; try again in a moment");
      }
      // a short linger: the threads beyond the cap are few, and answer every connection over it
      stream.close(std::chrono::milliseconds(200));
      open_.fetch_sub(1);
      return false;
    }

    // the TLS handshake as a request is read: its first byte within the idle timeout, the rest within
    // a request's deadline; plain HTTP is told to use https
    if (ssl && !(stream.wait_for_request(settings_.idle_timeout) &&
                 stream.handshake(Clock::now() + settings_.limits.request_timeout))) {
      if (stream.plain_http()) {
        const std::string refusal = raw_error(400, "Bad Request", "this study server speaks HTTPS only; open its "
                                                                  "address with https://");
        ::send(sock, refusal.data(), refusal.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      }
      stream.close(std::chrono::milliseconds(200));
      open_.fetch_sub(1);
      return false;
    }

    // its requests, one at a time, while it keeps them coming
    bool ok = true;
    for (int count = settings_.keep_alive_max_requests; count > 0; --count) {
      if (!stream.wait_for_request(settings_.idle_timeout)) break;
      stream.begin_request();
      bool connection_closed = false;
      t_stream = &stream;
      ok = process_request(stream, count == 1, connection_closed, nullptr);
      t_stream = nullptr;
      // a request line that a limit cut short: httplib gave up without an answer
      if (!ok && stream.failure() == StreamFailure::kHeaderTooLarge) {
        send_raw_error(stream, 431, "Request Header Fields Too Large",
                       "request line and headers too large; at most " +
                           std::to_string(settings_.limits.max_header_bytes) + " bytes");
      } else if (!ok && stream.failure() == StreamFailure::kTimeout) {
        send_raw_error(stream, 408, "Request Timeout", "the request did not arrive in time");
      }
      if (!ok || connection_closed || stream.must_close()) break;
    }
    stream.close(std::chrono::seconds(2));
    open_.fetch_sub(1);
    return ok;
  }

  Settings settings_;
  std::atomic<int> open_{0};
};

// --- Host and Origin

// The host name of a Host header value or an authority, without its port, in lower case ("[::1]"
// keeps its brackets).
std::string host_name(const std::string& value) {
  std::string v = lower(value);
  if (!v.empty() && v[0] == '[') return v.substr(0, v.find(']') + 1);
  if (std::count(v.begin(), v.end(), ':') == 1) v.resize(v.find(':'));
  return v;
}

// "host[:port]" as a Host header writes it for a host (IPv6 in brackets) and port.
std::string authority(const std::string& host, int port) {
  const std::string h = host.find(':') != std::string::npos ? "[" + host + "]" : host;
  return lower(h) + ":" + std::to_string(port);
}

// True if `name` (a Host's name, IPv6 in brackets) is an IP address of this machine: one a socket
// can be bound to.
bool is_local_address(const std::string& name) {
  const std::string literal = !name.empty() && name[0] == '[' ? name.substr(1, name.size() - 2) : name;
  sockaddr_storage addr{};
  socklen_t len = 0;
  auto* v4 = reinterpret_cast<sockaddr_in*>(&addr);
  auto* v6 = reinterpret_cast<sockaddr_in6*>(&addr);
  if (inet_pton(AF_INET, literal.c_str(), &v4->sin_addr) == 1) {
    v4->sin_family = AF_INET;
    len = sizeof(sockaddr_in);
  } else if (inet_pton(AF_INET6, literal.c_str(), &v6->sin6_addr) == 1) {
    v6->sin6_family = AF_INET6;
    len = sizeof(sockaddr_in6);
  } else {
    return false;
  }
  const int sock = ::socket(addr.ss_family, SOCK_DGRAM, 0);
  if (sock < 0) return false;
  const bool local = ::bind(sock, reinterpret_cast<sockaddr*>(&addr), len) == 0;
  ::close(sock);
  return local;
}

// An allowed origin as given to --allow-origin, normalised: "scheme://host[:port]" in lower case.
// @throws InputError for anything else.
std::string checked_origin(const std::string& origin) {
  static const std::regex pattern(R"((https?)://([A-Za-z0-9.-]+|\[[0-9A-Fa-f:.]+\])(:[0-9]{1,5})?/?)");
  if (!std::regex_match(origin, pattern)) {
    throw InputError("--allow-origin " + origin + ": expected an origin such as http://study.example.org:8080 or "
                     "https://study.example.org (scheme, host and optional port; no path)");
  }
  std::string o = lower(origin);
  if (o.back() == '/') o.pop_back();
  return o;
}

}  // namespace

struct StudyServer::Impl {
  StudyApi api;
  ServerOptions options;
  SslContext tls;  // null without TLS
  GuardedHttpServer http;
  std::map<std::string, StaticFile> files;
  std::set<std::string> allowed_hosts;    // host names of the Host header, in lower case, without port
  std::set<std::string> allowed_origins;  // Origin values, "http://host:port" (https with TLS) in lower case
  bool any_address = false;               // bound to 0.0.0.0 or ::: any address of this machine serves
  std::string served_host;                // the address bound to
  int port = 0;
  mutable std::mutex local_mutex;
  mutable std::map<std::string, bool> local_names;  // is_local_address() of the names seen

  // For a server on every address: true if `name` is one of this machine's addresses.
  bool local_name(const std::string& name) const {
    if (!any_address) return false;
    std::lock_guard lock(local_mutex);
    if (local_names.size() > 4096) local_names.clear();  // names are the client's to choose
    const auto [it, added] = local_names.try_emplace(name, false);
    if (added) it->second = is_local_address(name);
    return it->second;
  }

  Impl(ConditionWorlds worlds, StudyDb& db, InteractionEngine* interaction, PreviewEngine* preview,
       const ServerOptions& opt)
      : api(std::move(worlds), db, interaction, preview, opt),
        options(opt),
        tls(opt.tls_cert_file.empty() ? nullptr : load_tls_context(opt.tls_cert_file, opt.tls_key_file)),
        http(GuardedHttpServer::Settings{
            BoundedStream::Limits{opt.max_header_bytes, 2 * opt.max_body_bytes + 64 * 1024,
                                  std::chrono::seconds(opt.request_timeout_s), std::chrono::seconds(opt.io_timeout_s)},
            opt.max_connections, std::chrono::seconds(opt.idle_timeout_s), opt.keep_alive_max_requests, tls.get()}) {}

  // The scheme of the served origin.
  std::string scheme() const { return tls ? "https://" : "http://"; }

  // The request's body, read while it arrives and refused past the limit: nullopt after answering
  // 413 (too large) or 400 (incomplete), with the connection closed after the answer.
  std::optional<std::string> read_body(const httplib::Request&, httplib::Response& res,
                                       const httplib::ContentReader& reader) const {
    const std::size_t limit = api.options().max_body_bytes;
    std::string body;
    bool too_large = false;
    const bool read = reader([&](const char* data, std::size_t n) {
      if (body.size() + n > limit) {
        too_large = true;
        return false;
      }
      body.append(data, n);
      return true;
    });
    if (read && !too_large) return body;
    if (t_stream) t_stream->close_after_response();
    res.status = too_large ? 413 : 400;
    res.set_header("Connection", "close");
    res.set_content(error_body(too_large ? "request body too large; at most " + std::to_string(limit) + " bytes"
                                         : "the request body did not arrive complete"),
                    "application/json");
    return std::nullopt;
  }

  // A route without a body: the API request is the token; the route gets it and the HTTP request.
  template <class F>
  httplib::Server::Handler handler(F route) {
    return [route](const httplib::Request& req, httplib::Response& res) { send(res, route(api_request(req, ""), req)); };
  }
  // A route with a JSON body, read by read_body().
  template <class F>
  httplib::Server::HandlerWithContentReader body_handler(F route) {
    return [this, route](const httplib::Request& req, httplib::Response& res, const httplib::ContentReader& reader) {
      auto body = read_body(req, res, reader);
      if (body) send(res, route(api_request(req, std::move(*body)), req));
    };
  }

  // What a route of the API is given: the token of "Authorization: Bearer <token>" ("" without one)
  // and the body.
  static ApiRequest api_request(const httplib::Request& req, std::string body) {
    static const std::string scheme = "Bearer ";
    const std::string header = req.get_header_value("Authorization");
    ApiRequest out;
    if (header.compare(0, scheme.size(), scheme) == 0) out.token = header.substr(scheme.size());
    out.body = std::move(body);
    return out;
  }

  static void send(httplib::Response& res, const ApiReply& reply) {
    res.status = reply.status;
    if (!reply.cache_control.empty()) res.set_header("Cache-Control", reply.cache_control);
    res.set_content(reply.body, reply.content_type);
  }

  void routes() {
    // the page: exact paths only, from memory
    for (const auto& [path, file] : page_files()) {
      const StaticFile* f = &files.at(path);
      http.Get(path, [f](const httplib::Request&, httplib::Response& res) {
        res.set_header("Cache-Control", "no-cache");
        res.set_content(f->body, f->mime.c_str());
      });
    }

    // the API, route by route (study/api.h)
    using Req = httplib::Request;
    http.Get("/api/world", handler([this](const ApiRequest& r, const Req&) { return api.world(r); }));
    http.Get("/api/world/map.png", handler([this](const ApiRequest&, const Req&) { return api.map_image(); }));
    http.Get(R"(/api/world/(\d{1,2})/map.png)", handler([this](const ApiRequest&, const Req& req) {
      return api.map_image(std::stoi(req.matches[1].str()));
    }));
    http.Post("/api/participants", body_handler([this](const ApiRequest& r, const Req&) { return api.join(r); }));
    http.Get("/api/state", handler([this](const ApiRequest& r, const Req&) { return api.state(r); }));
    http.Post(R"(/api/questionnaire/([a-z_]+))", body_handler([this](const ApiRequest& r, const Req& req) {
                return api.questionnaire(r, req.matches[1]);
              }));
    http.Put("/api/rules", body_handler([this](const ApiRequest& r, const Req&) { return api.save_rules(r); }));
    http.Post("/api/preview", body_handler([this](const ApiRequest& r, const Req&) { return api.preview(r); }));
    http.Post("/api/specification/submit",
              body_handler([this](const ApiRequest& r, const Req&) { return api.submit_specification(r); }));
    http.Get("/api/query", handler([this](const ApiRequest& r, const Req&) { return api.query(r); }));
    http.Get(R"(/api/query/(\d{1,3})/image)", handler([this](const ApiRequest& r, const Req& req) {
               return api.query_image(r, std::stoi(req.matches[1]));
             }));
    http.Post("/api/answer", body_handler([this](const ApiRequest& r, const Req&) { return api.answer(r); }));

    // the experimenter's view
    http.Get("/api/admin/participants",
             handler([this](const ApiRequest& r, const Req&) { return api.admin_participants(r); }));
    http.Post(R"(/api/admin/participants/([A-Za-z0-9_-]{1,32})/token)",
              body_handler([this](const ApiRequest& r, const Req& req) { return api.admin_reissue(r, req.matches[1]); }));
    http.Post(R"(/api/admin/participants/([A-Za-z0-9_-]{1,32})/withdraw)",
              body_handler([this](const ApiRequest& r, const Req& req) { return api.admin_withdraw(r, req.matches[1]); }));
    http.Post("/api/admin/export", body_handler([this](const ApiRequest& r, const Req&) { return api.admin_export(r); }));
    http.Get("/api/admin/export", handler([this](const ApiRequest& r, const Req&) { return api.admin_export_status(r); }));

    // errors httplib made itself (no body yet): a JSON message, and malformed requests end the
    // connection
    http.set_error_handler([this](const httplib::Request& req, httplib::Response& res) {
      if (!res.body.empty()) return;
      const StreamFailure failure = t_stream ? t_stream->failure() : StreamFailure::kNone;
      std::string message;
      if (failure == StreamFailure::kTimeout) {
        res.status = 408;
        message = "the request did not arrive within " + std::to_string(options.request_timeout_s) + " s";
      } else if (failure == StreamFailure::kHeaderTooLarge) {
        res.status = 431;
        message = "request line and headers too large; at most " + std::to_string(options.max_header_bytes) + " bytes";
      } else if (failure == StreamFailure::kTooMuchData) {
        res.status = 413;
        message = "request body too large; at most " + std::to_string(api.options().max_body_bytes) + " bytes";
      } else if (res.status == 404) {
        message = "no such page or API route: " + req.path;
      } else if (res.status == 413) {
        message = "request body too large; at most " + std::to_string(api.options().max_body_bytes) + " bytes";
      } else if (res.status == 400) {
        message = "bad request (malformed HTTP)";
      } else {
        message = "request failed with status " + std::to_string(res.status);
      }
      if (res.status != 404 && t_stream) t_stream->close_after_response();
      res.set_content(error_body(message), "application/json");
    });
  }

  // A refusal before the body is read: the connection ends after it.
  static httplib::Server::HandlerResponse refuse(httplib::Response& res, int status, const std::string& message) {
    if (t_stream) t_stream->close_after_response();
    res.status = status;
    res.set_header("Connection", "close");
    res.set_content(error_body(message), "application/json");
    return httplib::Server::HandlerResponse::Handled;
  }

  // The checks of every request before it is routed: Host, Origin, the body's type and length.
  httplib::Server::HandlerResponse check_request(const httplib::Request& req, httplib::Response& res) const {
    // Host: this server's address, or an allowed origin's, by name (a page of another name reaching
    // this server is DNS rebinding or a misdirected request; the port is not the attacker's to choose)
    const std::string host = lower(req.get_header_value("Host"));
    if (!allowed_hosts.count(host_name(host)) && !local_name(host_name(host))) {
      return refuse(res, 421, "Host '" + host + "' is not this study server's address; start aplnav serve with "
                              "--allow-origin for the name participants use");
    }

    // Origin, when a browser sends it: this server's own or an allowed one; no cross-site API calls
    if (req.has_header("Origin")) {
      const std::string origin = lower(req.get_header_value("Origin"));
      const std::string served_port = ":" + std::to_string(port);
      const std::string own_scheme = scheme();
      const bool own = origin.compare(0, own_scheme.size(), own_scheme) == 0 && origin.size() > served_port.size() &&
                       origin.compare(origin.size() - served_port.size(), served_port.size(), served_port) == 0 &&
                       local_name(host_name(origin.substr(own_scheme.size())));
      if (!allowed_origins.count(origin) && !own) {
        return refuse(res, 403, "requests from pages of origin '" + origin + "' are not accepted; "
                                "aplnav serve --allow-origin adds an origin");
      }
    } else if (req.path.compare(0, 5, "/api/") == 0 && req.get_header_value("Sec-Fetch-Site") == "cross-site") {
      return refuse(res, 403, "cross-site requests to the study API are not accepted");
    }

    // a body: JSON only, unencoded, of a known length or chunked, within the limit
    const bool has_body_method = req.method == "POST" || req.method == "PUT" || req.method == "PATCH" ||
                                 req.method == "DELETE";
    const std::string te = lower(req.get_header_value("Transfer-Encoding"));
    const std::string length = req.get_header_value("Content-Length");
    if (!te.empty() && te != "chunked") return refuse(res, 501, "Transfer-Encoding '" + te + "' is not supported");
    if (!te.empty() && !length.empty()) return refuse(res, 400, "both Content-Length and Transfer-Encoding given");
    if (!length.empty()) {
      char* end = nullptr;
      const unsigned long long n = std::strtoull(length.c_str(), &end, 10);
      if (end == length.c_str() || *end != '\0' || length[0] == '-') {
        return refuse(res, 400, "Content-Length '" + length + "' is not a number");
      }
      const std::size_t limit = api.options().max_body_bytes;
      if (n > limit) {
        return refuse(res, 413, "request body of " + length + " bytes; at most " + std::to_string(limit));
      }
    }
    if (has_body_method) {
      const std::string type = lower(req.get_header_value("Content-Type"));
      const std::string media = type.substr(0, type.find(';'));
      if (media != "application/json") {
        return refuse(res, 415, "the body must be JSON sent as Content-Type: application/json, not '" + type + "'");
      }
      const std::string encoding = lower(req.get_header_value("Content-Encoding"));
      if (!encoding.empty() && encoding != "identity") {
        return refuse(res, 415, "Content-Encoding '" + encoding + "' is not accepted; send the body unencoded");
      }
    }
    return httplib::Server::HandlerResponse::Unhandled;
  }

  void limits_and_headers() {
    // limits: bodies beyond the limit are refused before they are read (announced) or while they are
    // read (chunked, read_body); the connections' limits are the GuardedHttpServer's
    http.set_payload_max_length(api.options().max_body_bytes);
    http.set_keep_alive_timeout(options.idle_timeout_s);
    http.set_keep_alive_max_count(static_cast<std::size_t>(options.keep_alive_max_requests));
    http.set_read_timeout(options.io_timeout_s);
    http.set_write_timeout(options.io_timeout_s);
    httplib::Headers headers = {{"X-Content-Type-Options", "nosniff"},
                                {"Content-Security-Policy",
                                 "default-src 'self'; img-src 'self' blob: data:; object-src 'none'; "
                                 "frame-ancestors 'none'"},
                                {"Referrer-Policy", "no-referrer"}};
    // with TLS: a browser that was here asks for https for a week after its last response (the name's
    // other ports too, so not longer; no subdomains)
    if (tls) headers.emplace("Strict-Transport-Security", "max-age=604800");
    http.set_default_headers(std::move(headers));
    http.set_pre_routing_handler(
        [this](const httplib::Request& req, httplib::Response& res) { return check_request(req, res); });
  }

  // The Host and Origin values of the served address `host`:`port` and the allowed origins.
  void allow_addresses(const std::string& host, int bound_port) {
    served_host = host;
    port = bound_port;
    std::vector<std::string> names;
    if (host == "0.0.0.0" || host == "::" || host.empty()) {
      // every address of the machine (checked as they come, local_name()), localhost, its host name
      any_address = true;
      names.push_back("localhost");
      char name[256] = "";
      if (gethostname(name, sizeof(name) - 1) == 0 && name[0]) names.push_back(name);
    } else {
      names.push_back(host);
    }
    const std::string h = lower(host);
    if (h == "127.0.0.1" || h == "::1" || h == "localhost") {
      for (const char* n : {"127.0.0.1", "::1", "localhost"}) names.push_back(n);
    }
    for (const std::string& n : names) {
      const std::string a = authority(n, port);
      allowed_hosts.insert(host_name(a));
      allowed_origins.insert(scheme() + a);
      if (port == (tls ? 443 : 80)) {
        allowed_origins.insert(scheme() + host_name(a));
      }
    }
    for (const std::string& o : options.allowed_origins) {
      const std::string origin = checked_origin(o);
      allowed_origins.insert(origin);
      allowed_hosts.insert(host_name(origin.substr(origin.find("://") + 3)));
    }
  }
};

StudyServer::StudyServer(ConditionWorlds worlds, StudyDb& db, InteractionEngine* interaction, PreviewEngine* preview,
                         ServerOptions options) {
  // the options
  const auto check = [](bool ok, const std::string& what) {
    if (!ok) throw InputError(what);
  };
  check(options.max_connections >= 1 && options.max_connections <= 4096,
        "the connection cap must be 1 to 4096, not " + std::to_string(options.max_connections));
  check(options.request_timeout_s >= 1 && options.idle_timeout_s >= 1 && options.io_timeout_s >= 1,
        "the request, idle and read/write timeouts must be at least 1 s");
  check(options.keep_alive_max_requests >= 1, "a connection must be allowed at least one request");
  check(options.max_header_bytes >= 1024, "the header size limit must be at least 1024 bytes");
  check(!options.tls_key_file.empty() || options.tls_cert_file.empty(),
        "--tls-cert " + options.tls_cert_file + " needs --tls-key, the certificate's private key");
  check(!options.tls_cert_file.empty() || options.tls_key_file.empty(),
        "--tls-key " + options.tls_key_file + " needs --tls-cert, the certificate chain the key belongs to");
  for (const std::string& o : options.allowed_origins) checked_origin(o);
  impl_ = std::make_unique<Impl>(std::move(worlds), db, interaction, preview, options);

  // the page, loaded once
  Impl& m = *impl_;
  for (const auto& [path, file] : page_files()) {
    m.files[path] = {read_page_file((std::filesystem::path(m.options.web_dir) / file.first).string()), file.second};
  }
  // the limits, headers and routes
  m.limits_and_headers();
  m.routes();
}

StudyServer::~StudyServer() = default;

int StudyServer::bind(const std::string& host, int port) {
  if (port < 0 || port > 65535) throw InputError("--port " + std::to_string(port) + " is not a TCP port (0..65535)");
  int bound = port;
  if (port == 0) {
    bound = impl_->http.bind_to_any_port(host);
    if (bound <= 0) throw InputError("cannot bind to " + host + " on any port");
  } else if (!impl_->http.bind_to_port(host, port)) {
    throw InputError("cannot bind to " + host + ":" + std::to_string(port) +
                     " (in use, or not an address of this machine); choose another --port or --host");
  }
  impl_->http.widen_backlog();
  impl_->allow_addresses(host, bound);
  return bound;
}

void StudyServer::run() { impl_->http.listen_after_bind(); }

void StudyServer::stop() { impl_->http.stop(); }

bool StudyServer::tls() const { return impl_->tls != nullptr; }

std::string StudyServer::origin() const { return impl_->scheme() + authority(impl_->served_host, impl_->port); }

}  // namespace aplnav::study
