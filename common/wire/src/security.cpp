// DDS Security settings: folder resolution, validation with libcrypto, participant QoS properties.
#include "vigil/wire/security.hpp"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <memory>

namespace vigil::wire {
namespace fs = std::filesystem;

const char* to_string(SecurityRole r) noexcept {
  switch (r) {
    case SecurityRole::Controller:
      return "controller";
    case SecurityRole::Watchdog:
      return "watchdog";
    case SecurityRole::Viewer:
      return "viewer";
  }
  return "invalid";
}

const char* to_string(SecurityError e) noexcept {
  switch (e) {
    case SecurityError::NoFolder:
      return "no_folder";
    case SecurityError::MissingFile:
      return "missing_file";
    case SecurityError::UnreadableFile:
      return "unreadable_file";
    case SecurityError::BadCertificate:
      return "bad_certificate";
    case SecurityError::Expired:
      return "expired";
    case SecurityError::NotYetValid:
      return "not_yet_valid";
    case SecurityError::WrongCa:
      return "wrong_ca";
    case SecurityError::BadKey:
      return "bad_key";
    case SecurityError::BadSignature:
      return "bad_signature";
    case SecurityError::PluginMissing:
      return "plugin_missing";
    case SecurityError::Conflict:
      return "conflict";
  }
  return "invalid";
}

std::string default_security_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec || exe.empty()) return "";
  const fs::path prefix = exe.parent_path().parent_path();
  // The FHS's /usr keeps its configuration in /etc (GNUInstallDirs' CMAKE_INSTALL_FULL_SYSCONFDIR).
  return ((prefix == "/usr" ? fs::path("/etc") : prefix / "etc") / "vigil" / "security").string();
}

const char* insecure_warning() noexcept {
  return "WARNING: DDS Security is OFF (--insecure): any process that reaches this DDS domain can "
         "read, "
         "forge or silence the controller/watchdog link. For experiments only.";
}

namespace {

using SecErr = Error<SecurityError>;

struct BioFree {
  void operator()(BIO* b) const noexcept { BIO_free(b); }
};
struct X509Free {
  void operator()(X509* x) const noexcept { X509_free(x); }
};
struct KeyFree {
  void operator()(EVP_PKEY* k) const noexcept { EVP_PKEY_free(k); }
};
struct StoreFree {
  void operator()(X509_STORE* s) const noexcept { X509_STORE_free(s); }
};
struct StoreCtxFree {
  void operator()(X509_STORE_CTX* c) const noexcept { X509_STORE_CTX_free(c); }
};
struct Pkcs7Free {
  void operator()(PKCS7* p) const noexcept { PKCS7_free(p); }
};
using BioPtr = std::unique_ptr<BIO, BioFree>;
using X509Ptr = std::unique_ptr<X509, X509Free>;
using KeyPtr = std::unique_ptr<EVP_PKEY, KeyFree>;

/// The oldest queued libcrypto error as text (and the queue cleared), for messages.
std::string openssl_reason() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return std::string(" (") + buf + ")";
}

Result<BioPtr, SecErr> open_file(const std::string& path, const char* what) {
  std::error_code ec;
  if (!fs::exists(path, ec))
    return SecErr{SecurityError::MissingFile, path + ": " + what + " missing"};
  if (!fs::is_regular_file(path, ec))
    return SecErr{SecurityError::UnreadableFile, path + ": " + what + " is not a file"};
  if (::access(path.c_str(), R_OK) != 0) {
    return SecErr{SecurityError::UnreadableFile,
                  path + ": " + what + " not readable (permissions)"};
  }
  BioPtr b(BIO_new_file(path.c_str(), "r"));
  if (!b)
    return SecErr{SecurityError::UnreadableFile, path + ": cannot open " + what + openssl_reason()};
  return b;
}

Result<X509Ptr, SecErr> load_certificate(const std::string& path, const char* what) {
  auto b = open_file(path, what);
  if (!b) return b.error();
  X509Ptr c(PEM_read_bio_X509(b->get(), nullptr, nullptr, nullptr));
  if (!c)
    return SecErr{SecurityError::BadCertificate,
                  path + ": " + what + " is not a PEM X.509 certificate" + openssl_reason()};
  if (X509_cmp_current_time(X509_get0_notAfter(c.get())) <= 0) {
    return SecErr{
        SecurityError::Expired,
        path + ": " + what + " has expired (notAfter in the past); reissue it (docs/security.md)"};
  }
  if (X509_cmp_current_time(X509_get0_notBefore(c.get())) >= 0) {
    return SecErr{
        SecurityError::NotYetValid,
        path + ": " + what + " is not valid yet (notBefore in the future; check the clock)"};
  }
  return c;
}

std::unique_ptr<X509_STORE, StoreFree> store_with(X509* ca) {
  std::unique_ptr<X509_STORE, StoreFree> s(X509_STORE_new());
  if (s) X509_STORE_add_cert(s.get(), ca);
  return s;
}

// Never prompts for a pass phrase: an encrypted key is reported, not asked for.
int no_password(char*, int, int, void*) { return -1; }

Status<SecErr> check_key(const std::string& path, X509* cert, const std::string& cert_path) {
  auto b = open_file(path, "private key");
  if (!b) return b.error();
  KeyPtr k(PEM_read_bio_PrivateKey(b->get(), nullptr, no_password, nullptr));
  if (!k) {
    return SecErr{SecurityError::BadKey,
                  path + ": not an unencrypted PEM private key" + openssl_reason()};
  }
  if (X509_check_private_key(cert, k.get()) != 1) {
    ERR_clear_error();
    return SecErr{SecurityError::BadKey, path + ": private key does not belong to " + cert_path};
  }
  return {};
}

Status<SecErr> check_chain(X509* cert, const std::string& cert_path, X509* ca,
                           const std::string& ca_path) {
  auto store = store_with(ca);
  std::unique_ptr<X509_STORE_CTX, StoreCtxFree> ctx(X509_STORE_CTX_new());
  if (!store || !ctx || X509_STORE_CTX_init(ctx.get(), store.get(), cert, nullptr) != 1) {
    return SecErr{SecurityError::WrongCa,
                  cert_path + ": cannot set up the certificate check" + openssl_reason()};
  }
  if (X509_verify_cert(ctx.get()) != 1) {
    const int err = X509_STORE_CTX_get_error(ctx.get());
    ERR_clear_error();
    return SecErr{SecurityError::WrongCa, cert_path + ": not signed by the identity CA " + ca_path +
                                              " (" + X509_verify_cert_error_string(err) + ")"};
  }
  return {};
}

Status<SecErr> check_signed(const std::string& path, const char* what, X509* ca,
                            const std::string& ca_path) {
  auto b = open_file(path, what);
  if (!b) return b.error();
  BIO* content = nullptr;
  std::unique_ptr<PKCS7, Pkcs7Free> p7(SMIME_read_PKCS7(b->get(), &content));
  BioPtr content_owner(content);
  if (!p7) {
    return SecErr{SecurityError::BadSignature,
                  path + ": " + what + " is not an S/MIME signed document" + openssl_reason()};
  }
  auto store = store_with(ca);
  BioPtr out(BIO_new(BIO_s_mem()));
  if (!store || !out ||
      PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1) {
    return SecErr{
        SecurityError::BadSignature,
        path + ": " + what + " is not signed by the permissions CA " + ca_path + openssl_reason()};
  }
  return {};
}

std::string first_existing(const fs::path& dir, const char* preferred, const char* fallback) {
  std::error_code ec;
  const fs::path p = dir / preferred;
  if (fs::exists(p, ec)) return p.string();
  return (dir / fallback).string();
}

}  // namespace

Result<SecurityConfig, Error<SecurityError>> resolve_security(const SecurityOptions& options,
                                                              SecurityRole role) {
  SecurityConfig c;
  c.role = role;
  if (options.insecure && !options.dir.empty()) {
    return SecErr{SecurityError::Conflict,
                  "--security " + options.dir + " and --insecure exclude each other"};
  }
  if (options.insecure) return c;
  if (!options.dir.empty()) {
    c.dir = options.dir;
    c.dir_origin = "--security";
  } else if (const char* env = std::getenv("VIGIL_SECURITY_DIR");
             env != nullptr && env[0] != '\0') {
    c.dir = env;
    c.dir_origin = "VIGIL_SECURITY_DIR";
  } else {
    c.dir = default_security_dir();
    c.dir_origin = "default";
    if (c.dir.empty()) {
      return SecErr{SecurityError::NoFolder,
                    "no default DDS Security folder: /proc/self/exe is unreadable; give "
                    "--security DIR or set VIGIL_SECURITY_DIR (docs/security.md)"};
    }
  }
  std::error_code ec;
  const fs::path dir = fs::absolute(c.dir, ec);
  if (ec || !fs::is_directory(dir, ec)) {
    return SecErr{SecurityError::NoFolder,
                  c.dir + " (" + c.dir_origin +
                      "): DDS Security folder does not exist; `./vigil build` creates the "
                      "development PKI of the build tree, "
                      "<prefix>/share/vigil/security/make_dev_pki.sh DIR one for an "
                      "installed tree; or give --security DIR (docs/security.md), or --insecure "
                      "for experiments"};
  }
  c.dir = dir.lexically_normal().string();
  c.identity_ca = first_existing(dir, "identity_ca.pem", "ca.pem");
  c.permissions_ca = first_existing(dir, "permissions_ca.pem", "ca.pem");
  c.certificate = (dir / (std::string(to_string(role)) + ".pem")).string();
  c.private_key = (dir / (std::string(to_string(role)) + ".key")).string();
  c.governance = (dir / "governance.p7s").string();
  c.permissions = (dir / "permissions.p7s").string();

  for (const char* lib :
       {"libdds_security_auth.so", "libdds_security_ac.so", "libdds_security_crypto.so"}) {
    const fs::path p = fs::path(VIGIL_DDS_SECURITY_PLUGIN_DIR) / lib;
    if (!fs::exists(p, ec)) {
      return SecErr{
          SecurityError::PluginMissing,
          p.string() + ": Cyclone DDS security plugin missing (Debian package libddsc0debian)"};
    }
  }
  auto id_ca = load_certificate(c.identity_ca, "identity CA certificate");
  if (!id_ca) return id_ca.error();
  auto perm_ca = load_certificate(c.permissions_ca, "permissions CA certificate");
  if (!perm_ca) return perm_ca.error();
  auto cert = load_certificate(c.certificate, "identity certificate");
  if (!cert) return cert.error();
  if (auto st = check_chain(cert->get(), c.certificate, id_ca->get(), c.identity_ca); !st)
    return st.error();
  if (auto st = check_key(c.private_key, cert->get(), c.certificate); !st) return st.error();
  if (auto st = check_signed(c.governance, "governance document", perm_ca->get(), c.permissions_ca);
      !st) {
    return st.error();
  }
  if (auto st =
          check_signed(c.permissions, "permissions document", perm_ca->get(), c.permissions_ca);
      !st) {
    return st.error();
  }
  c.enabled = true;
  return c;
}

void apply_security_qos(const SecurityConfig& c, dds_qos_t* qos) {
  if (!c.enabled) return;
  const std::string plugins = VIGIL_DDS_SECURITY_PLUGIN_DIR;
  const auto file = [](const std::string& p) { return "file:" + p; };
  dds_qset_prop(qos, "dds.sec.auth.library.path", (plugins + "/libdds_security_auth.so").c_str());
  dds_qset_prop(qos, "dds.sec.auth.library.init", "init_authentication");
  dds_qset_prop(qos, "dds.sec.auth.library.finalize", "finalize_authentication");
  dds_qset_prop(qos, "dds.sec.crypto.library.path",
                (plugins + "/libdds_security_crypto.so").c_str());
  dds_qset_prop(qos, "dds.sec.crypto.library.init", "init_crypto");
  dds_qset_prop(qos, "dds.sec.crypto.library.finalize", "finalize_crypto");
  dds_qset_prop(qos, "dds.sec.access.library.path", (plugins + "/libdds_security_ac.so").c_str());
  dds_qset_prop(qos, "dds.sec.access.library.init", "init_access_control");
  dds_qset_prop(qos, "dds.sec.access.library.finalize", "finalize_access_control");
  dds_qset_prop(qos, "dds.sec.auth.identity_ca", file(c.identity_ca).c_str());
  dds_qset_prop(qos, "dds.sec.auth.identity_certificate", file(c.certificate).c_str());
  dds_qset_prop(qos, "dds.sec.auth.private_key", file(c.private_key).c_str());
  dds_qset_prop(qos, "dds.sec.access.permissions_ca", file(c.permissions_ca).c_str());
  dds_qset_prop(qos, "dds.sec.access.governance", file(c.governance).c_str());
  dds_qset_prop(qos, "dds.sec.access.permissions", file(c.permissions).c_str());
}

std::string security_summary(const SecurityConfig& c) {
  if (!c.enabled) return insecure_warning();
  return std::string("DDS Security on (role ") + to_string(c.role) + ", " + c.dir + " from " +
         c.dir_origin + ")";
}

}  // namespace vigil::wire
