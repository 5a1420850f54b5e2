// `robosync security init`: a CA, identities and signed documents with OpenSSL's library (no
// openssl executable needed; the same calls `openssl req/x509/smime -sign -text` make).
#include <openssl/bn.h>
#include <openssl/ec.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/rand.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "robosync/deploy/security_init.hpp"
#include "robosync/transport/openssl_handles.hpp"

namespace robosync::deploy {

using namespace swarm;

namespace {

namespace fs = std::filesystem;

using transport::openssl::Bio;
using transport::openssl::Deleter;
using transport::openssl::Key;
using transport::openssl::Pkcs7;
using transport::openssl::X509Ptr;

[[noreturn]] void fail(const std::string& what) {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  char buf[256] = "no OpenSSL error queued";
  if (e != 0) ERR_error_string_n(e, buf, sizeof buf);
  throw std::runtime_error("security init: " + what + " (" + buf + ")");
}

Key new_key() {
  Key k(EVP_EC_gen("P-256"));
  if (!k) fail("cannot generate an EC P-256 key");
  return k;
}

void add_ext(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (ext == nullptr) fail(std::string("cannot make the extension ") + value);
  X509_add_ext(cert, ext, -1);
  X509_EXTENSION_free(ext);
}

/// A certificate of `key` for `subject` ("/O=.../CN=..."), signed by `issuer_key` (self-signed when
/// `issuer` is null), valid from `not_before` to `not_after`.
X509Ptr make_certificate(EVP_PKEY* key, const std::string& subject, X509* issuer, EVP_PKEY* issuer_key, bool ca,
                         std::int64_t not_before, std::int64_t not_after) {
  X509Ptr c(X509_new());
  if (!c) fail("cannot allocate a certificate");
  X509_set_version(c.get(), 2);
  std::unique_ptr<BIGNUM, Deleter<BIGNUM, BN_free>> serial(BN_new());
  BN_rand(serial.get(), 63, BN_RAND_TOP_ANY, BN_RAND_BOTTOM_ANY);
  BN_to_ASN1_INTEGER(serial.get(), X509_get_serialNumber(c.get()));
  X509_NAME* name = X509_get_subject_name(c.get());
  std::stringstream parts(subject.substr(1));
  for (std::string kv; std::getline(parts, kv, '/');) {
    const auto eq = kv.find('=');
    X509_NAME_add_entry_by_txt(name, kv.substr(0, eq).c_str(), MBSTRING_UTF8,
                               reinterpret_cast<const unsigned char*>(kv.c_str() + eq + 1), -1, -1, 0);
  }
  X509_set_issuer_name(c.get(), issuer != nullptr ? X509_get_subject_name(issuer) : name);
  ASN1_TIME_set(X509_getm_notBefore(c.get()), static_cast<time_t>(not_before));
  ASN1_TIME_set(X509_getm_notAfter(c.get()), static_cast<time_t>(not_after));
  X509_set_pubkey(c.get(), key);
  X509* signer = issuer != nullptr ? issuer : c.get();
  add_ext(c.get(), signer, NID_basic_constraints, ca ? "critical,CA:TRUE" : "CA:FALSE");
  add_ext(c.get(), signer, NID_key_usage, ca ? "critical,keyCertSign,cRLSign,digitalSignature" : "digitalSignature,keyAgreement");
  add_ext(c.get(), signer, NID_subject_key_identifier, "hash");
  if (X509_sign(c.get(), issuer_key, EVP_sha256()) == 0) fail("cannot sign the certificate of " + subject);
  return c;
}

void write_file(const fs::path& p, const std::string& text, bool secret = false) {
  fs::create_directories(p.parent_path());
  {
    std::ofstream out(p, std::ios::trunc);
    if (!out) throw std::runtime_error("security init: cannot write " + p.string());
  }
  // A private key is for its owner only, before a byte of it is written.
  if (secret) ::chmod(p.c_str(), 0600);
  std::ofstream out(p, std::ios::trunc);
  out << text;
  if (!out) throw std::runtime_error("security init: cannot write " + p.string());
}

std::string bio_text(BIO* b) {
  char* data = nullptr;
  const long len = BIO_get_mem_data(b, &data);
  return std::string(data, static_cast<std::size_t>(len));
}

std::string pem_of(X509* c) {
  Bio b(BIO_new(BIO_s_mem()));
  PEM_write_bio_X509(b.get(), c);
  return bio_text(b.get());
}

std::string pem_of(EVP_PKEY* k) {
  Bio b(BIO_new(BIO_s_mem()));
  PEM_write_bio_PrivateKey(b.get(), k, nullptr, nullptr, 0, nullptr, nullptr);
  return bio_text(b.get());
}

/// `text` signed by the CA as S/MIME, detached, text/plain: `openssl smime -sign -text`.
std::string smime_sign(const std::string& text, X509* ca, EVP_PKEY* ca_key) {
  const int flags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM;
  Bio in(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  Pkcs7 p7(PKCS7_sign(ca, ca_key, nullptr, in.get(), flags));
  if (!p7) fail("cannot sign a document");
  Bio out(BIO_new(BIO_s_mem()));
  if (SMIME_write_PKCS7(out.get(), p7.get(), in.get(), flags) != 1) fail("cannot write a signed document");
  return bio_text(out.get());
}

X509Ptr read_certificate(const fs::path& p) {
  Bio b(BIO_new_file(p.c_str(), "r"));
  if (!b) fail("cannot read " + p.string());
  X509Ptr c(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
  if (!c) fail(p.string() + " is not a PEM certificate");
  return c;
}

Key read_key(const fs::path& p) {
  Bio b(BIO_new_file(p.c_str(), "r"));
  if (!b) fail("cannot read " + p.string());
  Key k(PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr));
  if (!k) fail(p.string() + " is not a PEM private key");
  return k;
}

std::string random_hex(int bytes) {
  std::vector<unsigned char> b(static_cast<std::size_t>(bytes));
  RAND_bytes(b.data(), bytes);
  std::string out;
  char two[3];
  for (const unsigned char c : b) {
    std::snprintf(two, sizeof two, "%02x", c);
    out += two;
  }
  return out;
}

}  // namespace

namespace {

/// A new key, certificate and signed permissions for `p`, valid from `not_before` to `not_after`,
/// with copies of the CA certificate and of the signed governance.
void issue(const SwarmSpec& spec, const fs::path& dir, const std::string& p, X509* ca, EVP_PKEY* ca_key,
           const std::string& governance_signed, std::int64_t not_before, std::int64_t not_after) {
  const transport::DdsSecurity files = security_files(dir, p);
  const Key key = new_key();
  const X509Ptr cert = make_certificate(key.get(), security_subject_openssl(spec, p), ca, ca_key, false, not_before, not_after);
  write_file(files.private_key, pem_of(key.get()), true);
  write_file(files.certificate, pem_of(cert.get()));
  const std::string ca_pem = pem_of(ca);
  write_file(files.identity_ca, ca_pem);
  write_file(files.permissions_ca, ca_pem);
  write_file(files.governance, governance_signed);
  const std::string permissions = permissions_xml(spec, p, format_utc(not_before), format_utc(not_after));
  write_file(fs::path(files.permissions).replace_extension(".xml"), permissions);
  write_file(files.permissions, smime_sign(permissions, ca, ca_key));
}

std::int64_t now_utc() {
  return std::chrono::duration_cast<std::chrono::seconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

/// The validity `o` asks for: its bounds, or from a minute ago (clock skew) for `o.valid_for_s`.
std::pair<std::int64_t, std::int64_t> validity(const SecurityInitOptions& o, const char* command) {
  const std::int64_t now = now_utc();
  const std::int64_t not_before = o.not_before != 0 ? o.not_before : now - 60;
  const std::int64_t not_after = o.not_after != 0 ? o.not_after : now + o.valid_for_s;
  if (not_after <= not_before) throw std::invalid_argument(std::string(command) + ": not-after must be later than not-before");
  return {not_before, not_after};
}

}  // namespace

SecurityInitResult security_init(const SwarmSpec& spec, const fs::path& dir, const SecurityInitOptions& o) {
  const std::int64_t now = now_utc();
  const auto [not_before, not_after] = validity(o, "security init");
  SecurityInitResult result;
  result.not_before = not_before;
  result.not_after = not_after;
  const fs::path ca_cert_file = security_ca_certificate(dir), ca_key_file = security_ca_key(dir);
  X509Ptr ca;
  Key ca_key;
  if (fs::exists(ca_cert_file) && fs::exists(ca_key_file)) {
    ca = read_certificate(ca_cert_file);
    ca_key = read_key(ca_key_file);
  } else {
    // Ten years: re-issuing identities is routine, replacing the CA is not. A random part in its
    // name tells two swarms' CAs apart in every error message.
    ca_key = new_key();
    ca = make_certificate(ca_key.get(), "/O=robosync/OU=" + spec.name + "/CN=robosync CA " + random_hex(4), nullptr,
                          ca_key.get(), true, now - 60, now + 3650LL * 86400);
    write_file(ca_key_file, pem_of(ca_key.get()), true);
    write_file(ca_cert_file, pem_of(ca.get()));
    result.new_ca = true;
  }
  const std::string governance = governance_xml(o.protection);
  write_file(dir / "governance.xml", governance);
  const std::string governance_signed = smime_sign(governance, ca.get(), ca_key.get());
  write_file(dir / "governance.p7s", governance_signed);
  for (const auto& p : security_participants(spec)) {
    issue(spec, dir, p, ca.get(), ca_key.get(), governance_signed, not_before, not_after);
    result.participants.push_back(p);
  }
  return result;
}

SecurityInitResult security_renew(const SwarmSpec& spec, const fs::path& dir, const std::vector<std::string>& only,
                                  const SecurityInitOptions& o) {
  const fs::path ca_cert_file = security_ca_certificate(dir), ca_key_file = security_ca_key(dir);
  if (!fs::exists(ca_cert_file) || !fs::exists(ca_key_file)) {
    throw std::runtime_error("security renew: no CA in " + (dir / "ca").string() + " (" + ca_cert_file.filename().string() +
                             " and " + ca_key_file.filename().string() + "): run robosync security init first");
  }
  const fs::path governance_signed_file = dir / "governance.p7s";
  std::ifstream g(governance_signed_file);
  if (!g) throw std::runtime_error("security renew: cannot read " + governance_signed_file.string() + ": run robosync security init first");
  std::stringstream governance_signed;
  governance_signed << g.rdbuf();
  const auto everyone = security_participants(spec);
  for (const auto& p : only) {
    if (std::find(everyone.begin(), everyone.end(), p) == everyone.end()) {
      throw std::invalid_argument("security renew: no participant '" + p + "' in swarm '" + spec.name +
                                  "' (its robots, coordinator, ros2)");
    }
  }
  const auto [not_before, not_after] = validity(o, "security renew");
  const X509Ptr ca = read_certificate(ca_cert_file);
  const Key ca_key = read_key(ca_key_file);
  SecurityInitResult result;
  result.not_before = not_before;
  result.not_after = not_after;
  // The governance keeps its signature: renewing identities changes no rule of the swarm.
  for (const auto& p : only.empty() ? everyone : only) {
    issue(spec, dir, p, ca.get(), ca_key.get(), governance_signed.str(), not_before, not_after);
    result.participants.push_back(p);
  }
  return result;
}

}  // namespace robosync::deploy
