// Checks a participant's DDS Security credentials with OpenSSL before a vendor loads them: both
// vendors answer a bad file with a generic "initialization error" (or, for a foreign CA, only
// with warnings on the other participants' side), so the reason is found and named here.
#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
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
  // The content is read through a buffering filter, not handed over as the memory BIO it is:
  // given a memory BIO, OpenSSL 3.0's PKCS7_verify copies it into a BIO of its own that it leaks
  // when the document's digest cannot be set up (found by fuzz_security_files, replayed from
  // tests/fuzz/regressions/security_files/; the leak is in Debian's libssl3 3.0).
  Bio buffered(content != nullptr ? BIO_new(BIO_f_buffer()) : nullptr);
  if (content != nullptr && (!buffered || BIO_push(buffered.get(), content) == nullptr)) {
    throw std::runtime_error("DDS Security: cannot set up a buffer to read " + file + " (" + openssl_error("out of memory") + ")");
  }
  const int verified = PKCS7_verify(p7.get(), nullptr, store.get(), content != nullptr ? buffered.get() : nullptr, out.get(),
                                    PKCS7_TEXT);
  if (buffered) BIO_pop(buffered.get());  // content stays content_owner's
  if (verified != 1) {
    fail(what, file, "its signature does not verify against the permissions CA " + ca_file + " (" +
                         openssl_error("bad signature") + ")");
  }
  char* data = nullptr;
  const long len = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(len));
}

/// `t` (UTC) as seconds since the epoch.
std::int64_t epoch_of(const ASN1_TIME* t) {
  std::tm tm{};
  if (ASN1_TIME_to_tm(t, &tm) != 1) return 0;
  return static_cast<std::int64_t>(timegm(&tm));
}

/// Refuses `what` (`file`) when its validity ends at `until` (UTC seconds), before `s` must last.
void check_lasts(const DdsSecurity& s, const std::string& what, const std::string& file, std::int64_t until) {
  const std::int64_t now =
      std::chrono::duration_cast<std::chrono::seconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  const auto needed = now + static_cast<std::int64_t>(std::ceil(s.must_stay_valid_s));
  if (until >= needed) return;
  char lasts[96];
  std::snprintf(lasts, sizeof lasts, "%.0f s (start delay and duration", s.must_stay_valid_s);
  fail(what, file,
       "valid until " + format_utc(until) + " UTC, " +
           (until <= now ? std::string("already past")
                         : "before the end of the run, which needs it for " + std::string(lasts) + ", until " +
                               format_utc(needed) + " UTC)") +
           ": renew it (robosync security renew SWARM --out DIR, docs/security.md)");
}

}  // namespace

std::optional<std::int64_t> parse_utc(std::string_view text) {
  const std::string t(text);
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, sec = 0;
  char tail = 0;
  const int n = std::sscanf(t.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d%c", &y, &mo, &d, &h, &mi, &sec, &tail);
  if (!(n == 3 && t.size() == 10) && n != 6) return std::nullopt;
  if (mo < 1 || mo > 12 || d < 1 || d > 31 || h > 23 || mi > 59 || sec > 60 || y < 1970 || h < 0 || mi < 0 || sec < 0) {
    return std::nullopt;
  }
  std::tm tm{};
  tm.tm_year = y - 1900;
  tm.tm_mon = mo - 1;
  tm.tm_mday = d;
  tm.tm_hour = h;
  tm.tm_min = mi;
  tm.tm_sec = sec;
  return static_cast<std::int64_t>(timegm(&tm));
}

std::string format_utc(std::int64_t t) {
  const auto tt = static_cast<time_t>(t);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

std::optional<std::int64_t> permissions_not_after(std::string_view xml, std::string_view subject) {
  // The documents robosync signs have one grant per participant; the grant that names `subject`
  // is the one a vendor applies to this participant, so its validity is the one that counts.
  const std::string name = "<subject_name>" + std::string(subject) + "</subject_name>";
  const auto at = xml.find(name);
  if (at == std::string_view::npos) return std::nullopt;
  const auto grant_end = xml.find("</grant>", at);
  const std::string_view grant = xml.substr(at, grant_end == std::string_view::npos ? std::string_view::npos : grant_end - at);
  constexpr std::string_view open = "<not_after>", close = "</not_after>";
  const auto from = grant.find(open);
  if (from == std::string_view::npos) return std::nullopt;
  const auto to = grant.find(close, from);
  if (to == std::string_view::npos) return std::nullopt;
  return parse_utc(grant.substr(from + open.size(), to - from - open.size()));
}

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
  check_lasts(s, "identity certificate", s.certificate, epoch_of(X509_get0_notAfter(cert.get())));
  const auto grant_ends = permissions_not_after(permissions, subject);
  if (!grant_ends) fail("permissions", s.permissions, "the grant to '" + subject + "' has no readable <validity><not_after>");
  check_lasts(s, "permissions", s.permissions, *grant_ends);
}

std::string robot_partition(std::string_view partition, std::string_view robot) {
  std::string p(partition);
  if (!p.empty()) p += '.';
  p += robot;
  return p;
}

std::vector<std::string> robot_partitions(std::string_view partition, const std::vector<std::string>& robots) {
  std::vector<std::string> out;
  out.reserve(robots.size());
  for (const auto& r : robots) out.push_back(robot_partition(partition, r));
  return out;
}

std::vector<RobotStreamReader> robot_stream_readers(const DdsConfig& c, const std::vector<std::string>& robots) {
  if (!c.robot_partitions) return {{"", {}}};
  std::vector<RobotStreamReader> out;
  if (c.security.enabled()) {
    for (const auto& r : robots) out.push_back({r, {robot_partition(c.partition, r)}});
  } else if (!robots.empty()) {
    out.push_back({"", robot_partitions(c.partition, robots)});
  }
  return out;
}

}  // namespace robosync::transport
