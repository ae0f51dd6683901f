// Test certificates for the HTTPS tests: a self-signed certificate and its key made at run time with
// OpenSSL (nothing committed, no `openssl` program needed).
#pragma once

#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

namespace aplnav::test {

// A P-256 key, as PEM text.
inline std::string new_key_pem() {
  std::unique_ptr<EVP_PKEY, decltype(&EVP_PKEY_free)> key(EVP_EC_gen("P-256"), &EVP_PKEY_free);
  std::unique_ptr<BIO, decltype(&BIO_free)> out(BIO_new(BIO_s_mem()), &BIO_free);
  if (!key || !out || PEM_write_bio_PrivateKey(out.get(), key.get(), nullptr, nullptr, 0, nullptr, nullptr) != 1) {
    throw std::runtime_error("test key: OpenSSL failed");
  }
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

// Writes a certificate for `key_pem` (from new_key_pem()), self-signed, for 127.0.0.1, ::1 and
// localhost, valid from `from_s` to `to_s` seconds from now, as PEM to `cert_path`; and the key to
// `key_path` unless that is "".
inline void write_certificate(const std::string& key_pem, const std::string& cert_path, const std::string& key_path,
                              long from_s = -3600, long to_s = 24 * 3600) {
  const auto fail = [] { throw std::runtime_error("test certificate: OpenSSL failed"); };
  std::unique_ptr<BIO, decltype(&BIO_free)> in(BIO_new_mem_buf(key_pem.data(), static_cast<int>(key_pem.size())),
                                               &BIO_free);
  std::unique_ptr<EVP_PKEY, decltype(&EVP_PKEY_free)> key(
      in ? PEM_read_bio_PrivateKey(in.get(), nullptr, nullptr, nullptr) : nullptr, &EVP_PKEY_free);
  std::unique_ptr<X509, decltype(&X509_free)> x(X509_new(), &X509_free);
  if (!key || !x) fail();
  // version 3 (for the extension), serial, validity, subject = issuer
  X509_set_version(x.get(), 2);
  ASN1_INTEGER_set(X509_get_serialNumber(x.get()), 1);
  X509_gmtime_adj(X509_getm_notBefore(x.get()), from_s);
  X509_gmtime_adj(X509_getm_notAfter(x.get()), to_s);
  X509_set_pubkey(x.get(), key.get());
  X509_NAME* name = X509_get_subject_name(x.get());
  X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_ASC, reinterpret_cast<const unsigned char*>("localhost"), -1, -1, 0);
  X509_set_issuer_name(x.get(), name);
  // the names a client checks
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, x.get(), x.get(), nullptr, nullptr, 0);
  std::unique_ptr<X509_EXTENSION, decltype(&X509_EXTENSION_free)> san(
      X509V3_EXT_conf_nid(nullptr, &ctx, NID_subject_alt_name, "IP:127.0.0.1,IP:::1,DNS:localhost"),
      &X509_EXTENSION_free);
  if (!san || X509_add_ext(x.get(), san.get(), -1) != 1) fail();
  if (X509_sign(x.get(), key.get(), EVP_sha256()) <= 0) fail();
  // the files
  FILE* f = std::fopen(cert_path.c_str(), "w");
  if (!f) fail();
  const int written = PEM_write_X509(f, x.get());
  std::fclose(f);
  if (written != 1) fail();
  if (!key_path.empty()) {
    f = std::fopen(key_path.c_str(), "w");
    if (!f) fail();
    std::fputs(key_pem.c_str(), f);
    std::fclose(f);
  }
}

}  // namespace aplnav::test
