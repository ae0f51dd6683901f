// The study interface's HTTP server (cpp-httplib): the participant page from a fixed whitelist of
// files, and the routes of study/api.h (the table there) bound to their methods and paths. The
// server adds what only HTTP has: the bearer token read from "Authorization: Bearer <token>"; the
// request limits (a body's announced length before it is read, any body while it is read, the
// request line and headers while they are read, a deadline for a whole request to arrive, idle and
// keep-alive timeouts, a cap on open connections below the number of threads serving them, so that
// slow or idle clients cannot hold every thread); the Host and Origin checks against the served
// address and an allow-list (against cross-site requests and DNS rebinding) and JSON bodies only as
// application/json; the security headers; and JSON errors for unknown paths and malformed HTTP.
// With a certificate and key it speaks HTTPS only (OpenSSL, TLS 1.2 or later), the handshake under
// the same deadline, waits and connection cap as a request.
//
// The connections are served by the server's own loop over httplib's request parser (httplib 0.11
// reads request lines and headers without bound, and gives each connection a thread of a pool of 8).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "study/api.h"
#include "study/db.h"
#include "study/engine.h"
#include "worlds/world.h"

namespace aplnav::study {

struct ServerOptions : ApiOptions {
  std::string web_dir;  // folder of the page's files (index.html, app.js, style.css, admin.html, admin.js)
  // origins besides the served address that pages may come from, e.g. "https://study.example.org"
  // (a reverse proxy's or a DNS name's; `aplnav serve --allow-origin`); their host[:port] is also
  // accepted as Host
  std::vector<std::string> allowed_origins;
  int max_connections = 128;                // open connections; more get 503 at once (1..4096)
  int request_timeout_s = 20;               // a request's line, headers and body must arrive within it
  int idle_timeout_s = 5;                   // wait for a connection's first or next request
  int io_timeout_s = 10;                    // wait for each read or write
  int keep_alive_max_requests = 100;        // requests on one connection
  std::size_t max_header_bytes = 32 * 1024;  // request line and headers
  // HTTPS (`aplnav serve --tls-cert/--tls-key`): the certificate chain (the server's certificate
  // first, then its intermediates) and its private key, both PEM files; both or neither
  std::string tls_cert_file;
  std::string tls_key_file;
};

class StudyServer {
 public:
  // The worlds (one for every condition, or each condition's: study/api.h ConditionWorlds) and the
  // database must outlive the server; the engines may be null (their phase then answers 503).
  // @throws InputError if a page file is missing, an option is out of range, or only one of the TLS
  // files is given, or one cannot be read or parsed, or the key is not the certificate's.
  StudyServer(ConditionWorlds worlds, StudyDb& db, InteractionEngine* interaction, PreviewEngine* preview,
              ServerOptions options);
  ~StudyServer();
  StudyServer(const StudyServer&) = delete;
  StudyServer& operator=(const StudyServer&) = delete;

  // Binds to host:port (port 0: any free port) and returns the port. The Host and Origin accepted
  // are this address's (for 127.0.0.1 or localhost also "localhost"; for 0.0.0.0 or :: every address
  // of the machine and its host name), with the port and the served scheme (https with TLS, else
  // http), and the allowed origins'.
  // @throws InputError if the address cannot be bound.
  int bind(const std::string& host, int port);
  // Serves until stop() (blocking). Call after bind().
  void run();
  // Stops run() from another thread.
  void stop();
  // True if the server speaks HTTPS (a certificate and key were given).
  bool tls() const;
  // The served origin after bind(): "https://host:port" with TLS, else "http://host:port" (IPv6 in
  // brackets), as a browser's address bar starts.
  std::string origin() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aplnav::study
