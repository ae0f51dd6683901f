// The study server over HTTPS (ServerOptions' certificate and key), on a free loopback port with a
// certificate made by the test: requests with the certificate verified, keep-alive and bodies of many
// TLS records, the https origin and HSTS, plain HTTP refused, bytes read ahead inside OpenSSL,
// handshakes under the request's deadline and the connection cap, and the files checked when the
// server is made.
#include <catch2/catch.hpp>

#include <openssl/err.h>
#include <openssl/ssl.h>

#include <chrono>
#include <memory>
#include <thread>

#include "study/server.h"
#include "tests/study/raw_connection.h"
#include "tests/test_tls.h"
#include "tests/test_util.h"

// after Eigen: glibc's <resolv.h>, which httplib includes, defines a macro `_res` that Eigen uses as a name
#include <httplib.h>

using namespace aplnav::study;
using aplnav::test::RawConnection;
using aplnav::test::status_of;
using aplnav::test::TempDir;
using nlohmann::json;

namespace {

const aplnav::World& tiny() {
  static const aplnav::World w = aplnav::load_world(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny");
  return w;
}

// A certificate for 127.0.0.1 and its key, in a folder of their own.
struct Certificate {
  TempDir dir;
  std::string cert = dir.file("cert.pem");
  std::string key = dir.file("key.pem");
  Certificate() { aplnav::test::write_certificate(aplnav::test::new_key_pem(), cert, key); }
};

ServerOptions tls_options(const Certificate& c, ServerOptions options = {}) {
  options.web_dir = std::string(APLNAV_SOURCE_DIR) + "/study/web";
  options.tls_cert_file = c.cert;
  options.tls_key_file = c.key;
  return options;
}

// An HTTPS server on a free port of 127.0.0.1, run in a thread, stopped on destruction.
class Running {
 public:
  Running(StudyDb& db, const Certificate& c, const ServerOptions& options = {}) : cert_(c.cert) {
    server_ = std::make_unique<StudyServer>(tiny(), db, nullptr, nullptr, tls_options(c, options));
    port = server_->bind("127.0.0.1", 0);
    thread_ = std::thread([this] { server_->run(); });
  }
  ~Running() {
    server_->stop();
    thread_.join();
  }
  // A client that trusts only the test's certificate (`ca`, by default the server's).
  httplib::Client client(const std::string& ca = "") const {
    httplib::Client c("https://127.0.0.1:" + std::to_string(port));
    c.set_ca_cert_path(ca.empty() ? cert_ : ca);
    c.enable_server_certificate_verification(true);
    c.set_read_timeout(30);
    return c;
  }
  std::string origin() const { return server_->origin(); }
  int port = 0;
  bool tls() const { return server_->tls(); }

 private:
  std::string cert_;
  std::unique_ptr<StudyServer> server_;
  std::thread thread_;
};

// The status of GET /api/world from a new client of `s` (0 without an answer).
int world_status(const Running& s) {
  const auto r = s.client().Get("/api/world");
  return r ? r->status : 0;
}

// A TLS client's first flight (its ClientHello), made in memory.
std::string client_hello() {
  SSL_CTX* ctx = SSL_CTX_new(TLS_client_method());
  SSL* ssl = SSL_new(ctx);
  BIO* in = BIO_new(BIO_s_mem());
  BIO* out = BIO_new(BIO_s_mem());
  SSL_set_bio(ssl, in, out);
  SSL_connect(ssl);  // wants the server's answer
  char* data = nullptr;
  const long n = BIO_get_mem_data(out, &data);
  std::string hello(data, static_cast<std::size_t>(n));
  SSL_free(ssl);
  SSL_CTX_free(ctx);
  ERR_clear_error();
  return hello;
}

}  // namespace

TEST_CASE("study server over https: requests with the certificate verified, keep-alive, large bodies, HSTS") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  const Certificate cert;
  Running s(db, cert);
  CHECK(s.tls());
  CHECK(s.origin() == "https://127.0.0.1:" + std::to_string(s.port));
  auto c = s.client();
  c.set_keep_alive(true);
  const auto world = c.Get("/api/world");
  REQUIRE(world);
  CHECK(world->status == 200);
  CHECK(json::parse(world->body)["name"] == "tiny");
  CHECK_THAT(world->get_header_value("Strict-Transport-Security"), Catch::StartsWith("max-age="));
  const auto page = c.Get("/");
  REQUIRE(page);
  CHECK_THAT(page->body, Catch::Contains("<script src=\"/app.js\">"));
  // from a page of the served origin; a body of many TLS records (and of many of the stream's reads)
  std::string body = json{{"participant_id", "P1"}, {"consent", true}}.dump();
  body.insert(1, std::string(200 * 1024, ' '));
  const auto joined = c.Post("/api/participants", {{"Origin", s.origin()}}, body, "application/json");
  REQUIRE(joined);
  CHECK(joined->status == 201);
  CHECK(db.participant_by_code("P1"));
  // a client trusting another certificate does not get through
  const Certificate other;
  CHECK_FALSE(s.client(other.cert).Get("/api/world"));
}

TEST_CASE("study server over https: its origin is https, the http one is refused") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  const Certificate cert;
  Running s(db, cert);
  const std::string body = json{{"participant_id", "P1"}, {"consent", true}}.dump();
  const std::string port = std::to_string(s.port);
  const auto post = [&](const std::string& origin) {
    const auto r = s.client().Post("/api/participants", {{"Origin", origin}}, body, "application/json");
    REQUIRE(r);
    return r->status;
  };
  CHECK(post("http://127.0.0.1:" + port) == 403);
  CHECK(post("http://localhost:" + port) == 403);
  CHECK(post("https://127.0.0.1:1") == 403);
  CHECK(db.participants().empty());
  CHECK(post("https://localhost:" + port) == 201);
}

TEST_CASE("study server over https: plain HTTP to its port is refused, not served") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  const Certificate cert;
  Running s(db, cert);
  RawConnection plain(s.port);
  REQUIRE(plain.send_all("GET /api/world HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(s.port) + "\r\n\r\n"));
  const std::string r = plain.response();
  CHECK(status_of(r) == 400);
  CHECK_THAT(r, Catch::Contains("HTTPS only"));
  CHECK_THAT(r, !Catch::Contains("tiny"));
  CHECK(plain.closed_by_server());
  // and it serves on
  CHECK(world_status(s) == 200);
}

TEST_CASE("study server over https: a request already inside OpenSSL's buffer is served without waiting") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  const Certificate cert;
  ServerOptions options;
  options.idle_timeout_s = 300;  // a request left in OpenSSL's buffer would wait for this, then be dropped
  Running s(db, cert, options);
  const std::string host = "Host: 127.0.0.1:" + std::to_string(s.port) + "\r\n";
  const std::string second = "GET /api/world HTTP/1.1\r\n" + host + "\r\n";
  // two requests in one TLS record, the first ending around a multiple of the stream's 4096-byte
  // reads: the second is then wholly in OpenSSL when the first is done
  for (int shift : {-1, 0, 1}) {
    const std::string head = "POST /api/participants HTTP/1.1\r\n" + host + "Content-Type: application/json\r\n";
    const std::string json_body = json{{"participant_id", "P" + std::to_string(shift + 2)}, {"consent", true}}.dump();
    // the length's digits: 4 for bodies of 1000-9999 bytes
    const std::size_t fixed = head.size() + std::string("Content-Length: 0000\r\n\r\n").size() + json_body.size();
    std::string body = json_body;
    body.insert(1, std::string(2 * 4096 + shift - fixed, ' '));
    const std::string first = head + "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
    REQUIRE(first.size() == static_cast<std::size_t>(2 * 4096 + shift));
    RawConnection c(s.port);
    REQUIRE(c.start_tls());
    REQUIRE(c.send_all(first + second));
    INFO("first request of " << first.size() << " bytes");
    CHECK(status_of(c.response()) == 201);
    const std::string r = c.response();
    CHECK(status_of(r) == 200);
    CHECK_THAT(r, Catch::Contains("\"name\":\"tiny\""));
  }
}

TEST_CASE("study server over https: clients that never finish a handshake hold only their own connection") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  const Certificate cert;
  ServerOptions options;
  options.max_connections = 4;
  options.request_timeout_s = 300;  // the silent connections stay open for the whole test
  options.idle_timeout_s = 300;
  Running s(db, cert, options);

  // three connected, silent or with half a ClientHello: another client is served
  std::vector<std::unique_ptr<RawConnection>> silent;
  for (int i = 0; i < 3; ++i) silent.push_back(std::make_unique<RawConnection>(s.port));
  const std::string hello = client_hello();
  REQUIRE(silent.back()->send_all(hello.substr(0, hello.size() / 2)));
  CHECK(world_status(s) == 200);
  for (auto& c : silent) CHECK(c->open());

  // one more fills the cap: the next client gets 503 over TLS (asked until the four are counted)
  silent.push_back(std::make_unique<RawConnection>(s.port));
  int status = 0;
  for (int attempt = 0; attempt < 500 && status != 503; ++attempt) {
    if (attempt > 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    status = world_status(s);
  }
  CHECK(status == 503);
  for (auto& c : silent) CHECK(c->open());

  // closed by the clients, they are let go (asked until the server has seen the closes)
  silent.clear();
  status = 0;
  for (int attempt = 0; attempt < 500 && status != 200; ++attempt) {
    if (attempt > 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    status = world_status(s);
  }
  CHECK(status == 200);
}

TEST_CASE("study server over https: a silent client is closed as an idle one, a slow handshake at the request's deadline") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  const Certificate cert;
  ServerOptions options;
  options.request_timeout_s = 1;
  options.idle_timeout_s = 1;
  options.io_timeout_s = 300;  // no single wait ends these
  Running s(db, cert, options);

  // silent: closed by the server
  RawConnection silent(s.port);
  CHECK(silent.closed_by_server());

  // a ClientHello a byte every 100 ms (so never idle): closed long before its end
  const std::string hello = client_hello();
  REQUIRE(hello.size() > 100);
  RawConnection trickle(s.port);
  std::size_t sent = 0;
  for (; sent < hello.size() && !trickle.readable(100); ++sent) REQUIRE(trickle.send_all(hello.substr(sent, 1)));
  CHECK(sent < hello.size());
  CHECK(trickle.closed_by_server());

  // and the server serves on
  CHECK(world_status(s) == 200);
}

TEST_CASE("study server over https: certificate and key files are checked when it is made, errors name them") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  const Certificate cert;
  const auto make = [&](const std::string& cert_file, const std::string& key_file) {
    ServerOptions o;
    o.web_dir = std::string(APLNAV_SOURCE_DIR) + "/study/web";
    o.tls_cert_file = cert_file;
    o.tls_key_file = key_file;
    StudyServer server(tiny(), db, nullptr, nullptr, o);
  };
  using Catch::Contains;
  CHECK_NOTHROW(make(cert.cert, cert.key));
  // one without the other
  CHECK_THROWS_WITH(make(cert.cert, ""), Contains("--tls-cert " + cert.cert) && Contains("needs --tls-key"));
  CHECK_THROWS_WITH(make("", cert.key), Contains("--tls-key " + cert.key) && Contains("needs --tls-cert"));
  // missing, not a file, not PEM, the wrong kind of PEM
  CHECK_THROWS_WITH(make(dir.file("none.pem"), cert.key), Contains("--tls-cert " + dir.file("none.pem") + ": no such file"));
  CHECK_THROWS_WITH(make(cert.cert, dir.file("none.pem")), Contains("--tls-key " + dir.file("none.pem") + ": no such file"));
  CHECK_THROWS_WITH(make(dir.path().string(), cert.key), Contains("not a regular file"));
  const std::string junk = dir.write("junk.pem", "not a certificate\n");
  CHECK_THROWS_WITH(make(junk, cert.key), Contains("--tls-cert " + junk + ": not a certificate chain in PEM") &&
                                              Contains("(OpenSSL: "));
  CHECK_THROWS_WITH(make(cert.cert, junk), Contains("--tls-key " + junk + ": not a private key in PEM"));
  CHECK_THROWS_WITH(make(cert.key, cert.key), Contains("--tls-cert " + cert.key + ": not a certificate chain"));
  CHECK_THROWS_WITH(make(cert.cert, cert.cert), Contains("--tls-key " + cert.cert + ": not a private key"));
  // the key of another certificate
  const Certificate other;
  CHECK_THROWS_WITH(make(cert.cert, other.key),
                    Contains("--tls-key " + other.key + ": not the private key of the certificate in --tls-cert " +
                             cert.cert));
  // a certificate out of its validity
  const std::string key_pem = aplnav::test::read_file(cert.key);
  const std::string expired = dir.file("expired.pem");
  aplnav::test::write_certificate(key_pem, expired, "", -7200, -3600);
  CHECK_THROWS_WITH(make(expired, cert.key), Contains("--tls-cert " + expired + ": the certificate has expired"));
  const std::string future = dir.file("future.pem");
  aplnav::test::write_certificate(key_pem, future, "", 3600, 7200);
  CHECK_THROWS_WITH(make(future, cert.key), Contains("not valid yet"));
  // an encrypted key: refused, with no passphrase asked for
  {
    std::unique_ptr<BIO, decltype(&BIO_free)> in(BIO_new_mem_buf(key_pem.data(), static_cast<int>(key_pem.size())),
                                                 &BIO_free);
    std::unique_ptr<EVP_PKEY, decltype(&EVP_PKEY_free)> key(PEM_read_bio_PrivateKey(in.get(), nullptr, nullptr, nullptr),
                                                            &EVP_PKEY_free);
    REQUIRE(key);
    const std::string locked = dir.file("locked.pem");
    FILE* f = std::fopen(locked.c_str(), "w");
    REQUIRE(f);
    char pass[] = "secret";
    PEM_write_PrivateKey(f, key.get(), EVP_aes_128_cbc(), reinterpret_cast<unsigned char*>(pass), 6, nullptr, nullptr);
    std::fclose(f);
    CHECK_THROWS_WITH(make(cert.cert, locked), Contains("--tls-key " + locked + ": the key is encrypted"));
  }
}
