// Checks a participant's DDS Security credentials with OpenSSL before a vendor loads them: both
// vendors answer a bad file with a generic "initialization error" (or, for a foreign CA, only
// with warnings on the other participants' side), so the reason is found and named here.
#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>

#include "robosync/transport/dds.hpp"
#include "robosync/transport/openssl_handles.hpp"

namespace robosync::transport {

namespace {

using openssl::Bio;
using openssl::Key;
using openssl::Pkcs7;
using openssl::Store;
using openssl::StoreCtx;
using openssl::X509Ptr;

[[noreturn]] void fail(const std::string& what, const std::string& file, const std::string& reason) {
  throw std::runtime_error("DDS Security: " + what + " " + file + ": " + reason);
}

/// OpenSSL's last queued error as text (and the queue cleared), or `fallback`.
std::string openssl_error(const char* fallback) {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return fallback;
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return buf;
}

Bio open_file(const std::string& what, const std::string& file) {
  if (file.empty()) fail(what, "(none)", "no file given");
  if (!std::ifstream(file).good()) fail(what, file, "cannot read the file");
  Bio b(BIO_new_file(file.c_str(), "r"));
  if (!b) fail(what, file, openssl_error("cannot open the file"));
  return b;
}

X509Ptr read_certificate(const std::string& what, const std::string& file) {
  Bio b = open_file(what, file);
  X509Ptr c(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
  if (!c) fail(what, file, "not a PEM certificate (" + openssl_error("no certificate found") + ")");
  return c;
}

std::string name_rfc2253(const X509_NAME* n) {
  Bio b(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(b.get(), n, 0, XN_FLAG_RFC2253);
  char* data = nullptr;
  const long len = BIO_get_mem_data(b.get(), &data);
  return std::string(data, static_cast<std::size_t>(len));
}

std::string asn1_time(const ASN1_TIME* t) {
  Bio b(BIO_new(BIO_s_mem()));
  ASN1_TIME_print(b.get(), t);
  char* data = nullptr;
  const long len = BIO_get_mem_data(b.get(), &data);
  return std::string(data, static_cast<std::size_t>(len));
}

Store store_of(const X509Ptr& ca) {
  Store s(X509_STORE_new());
  if (!s || X509_STORE_add_cert(s.get(), ca.get()) != 1) throw std::runtime_error("DDS Security: " + openssl_error("cannot build a certificate store"));
  return s;
}

/// Verifies `cert` against `ca`: the chain and the validity period.
void verify_certificate(const X509Ptr& cert, const X509Ptr& ca, const std::string& cert_file, const std::string& ca_file) {
  Store store = store_of(ca);
  StoreCtx ctx(X509_STORE_CTX_new());
  if (!ctx || X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr) != 1) {
    throw std::runtime_error("DDS Security: " + openssl_error("cannot set up a certificate check"));
  }
  if (X509_verify_cert(ctx.get()) == 1) return;
  const int err = X509_STORE_CTX_get_error(ctx.get());
  std::string reason = X509_verify_cert_error_string(err);
  if (err == X509_V_ERR_CERT_HAS_EXPIRED) reason += " (not after " + asn1_time(X509_get0_notAfter(cert.get())) + ")";
  if (err == X509_V_ERR_CERT_NOT_YET_VALID) reason += " (not before " + asn1_time(X509_get0_notBefore(cert.get())) + ")";
  if (err == X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT_LOCALLY || err == X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT ||
      err == X509_V_ERR_CERT_SIGNATURE_FAILURE) {
    reason += ": issued by '" + name_rfc2253(X509_get_issuer_name(cert.get())) + "', not by the identity CA '" +
              name_rfc2253(X509_get_subject_name(ca.get())) + "' (" + ca_file + ")";
  }
  fail("identity certificate", cert_file, reason);
}

/// The content of an S/MIME document signed by `ca`; throws when the signature does not verify.
std::string verify_signed(const std::string& what, const std::string& file, const X509Ptr& ca, const std::string& ca_file) {
  Bio in = open_file(what, file);
  BIO* content = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(in.get(), &content));
  Bio content_owner(content);
  if (!p7) fail(what, file, "not an S/MIME signed document (" + openssl_error("unreadable") + ")");
  Store store = store_of(ca);
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1) {
    fail(what, file, "its signature does not verify against the permissions CA " + ca_file + " (" +
                         openssl_error("bad signature") + ")");
  }
  char* data = nullptr;
  const long len = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(len));
}

}  // namespace

void check_security(const DdsSecurity& s) {
  const X509Ptr identity_ca = read_certificate("identity CA", s.identity_ca);
  const X509Ptr cert = read_certificate("identity certificate", s.certificate);
  {
    Bio b = open_file("private key", s.private_key);
    const Key key(PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr));
    if (!key) fail("private key", s.private_key, "not an unencrypted PEM private key (" + openssl_error("unreadable") + ")");
    if (X509_check_private_key(cert.get(), key.get()) != 1) {
      ERR_clear_error();
      fail("private key", s.private_key, "does not belong to the certificate " + s.certificate);
    }
  }
  verify_certificate(cert, identity_ca, s.certificate, s.identity_ca);
  const X509Ptr permissions_ca = read_certificate("permissions CA", s.permissions_ca);
  (void)verify_signed("governance", s.governance, permissions_ca, s.permissions_ca);
  const std::string permissions = verify_signed("permissions", s.permissions, permissions_ca, s.permissions_ca);
  const std::string subject = name_rfc2253(X509_get_subject_name(cert.get()));
  if (permissions.find("<subject_name>" + subject + "</subject_name>") == std::string::npos) {
    fail("permissions", s.permissions, "grant nothing to this participant's certificate subject '" + subject + "' (" +
                                           s.certificate + ")");
  }
}

std::string robot_partition(std::string_view partition, std::string_view robot) {
  std::string p(partition);
  if (!p.empty()) p += '.';
  p += robot;
  return p;
}

}  // namespace robosync::transport
