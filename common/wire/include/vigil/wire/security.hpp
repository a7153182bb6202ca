// DDS Security for every Vigil participant (docs/security.md): which folder of certificates and
// signed documents a role uses, their validation before Cyclone sees them, and the participant
// QoS properties that switch on Cyclone's own authentication, access-control and crypto plugins.
#pragma once

#include <cstdint>
#include <string>

#include <dds/dds.h>

#include "vigil/core/result.hpp"

namespace vigil::wire {

/// Who a participant is; each role has its own identity and permissions grant.
enum class SecurityRole : std::uint8_t {
  Controller = 0,  ///< writes vigil_state, vigil_ack; reads heartbeat, request, motion
  Watchdog = 1,    ///< the converse
  Viewer = 2,      ///< reads every Vigil topic, writes none (viewers, loggers, tests)
};
const char* to_string(SecurityRole r) noexcept;

enum class SecurityError : std::uint8_t {
  NoFolder = 0,    ///< the security folder does not exist
  MissingFile,     ///< a certificate, key or document is not there
  UnreadableFile,  ///< there but cannot be read
  BadCertificate,  ///< not a PEM X.509 certificate
  Expired,         ///< a certificate's notAfter is in the past
  NotYetValid,     ///< a certificate's notBefore is in the future
  WrongCa,         ///< the identity certificate is not signed by the identity CA
  BadKey,          ///< not a PEM private key, or not the certificate's key
  BadSignature,    ///< governance/permissions not S/MIME-signed by the permissions CA
  PluginMissing,   ///< one of Cyclone's security plugin libraries is not installed
  Conflict,        ///< --security and --insecure given together
};
const char* to_string(SecurityError e) noexcept;

/// --security DIR / --insecure as given on a command line (LinkOptions carries them).
struct SecurityOptions {
  std::string dir;        ///< empty: $VIGIL_SECURITY_DIR if set, else the build's default folder
  bool insecure = false;  ///< no DDS Security at all (prints a warning, shows in reports)
};

/// Resolved security settings of one participant: file paths (absolute) or "insecure".
struct SecurityConfig {
  bool enabled = false;
  SecurityRole role = SecurityRole::Viewer;
  std::string dir;             ///< the folder the files came from
  std::string dir_origin;      ///< "--security", "VIGIL_SECURITY_DIR" or "default"
  std::string identity_ca;     ///< identity_ca.pem, else ca.pem
  std::string permissions_ca;  ///< permissions_ca.pem, else ca.pem
  std::string certificate;     ///< <role>.pem
  std::string private_key;     ///< <role>.key
  std::string governance;      ///< governance.p7s
  std::string permissions;     ///< permissions.p7s
};

/// The folder used when neither --security nor $VIGIL_SECURITY_DIR is given, found from the
/// running executable like its data folder (docs/install.md): `<prefix>/etc/vigil/security` with
/// <prefix> the folder above the executable's, `/etc/vigil/security` for the prefix /usr. In the
/// build tree (build/bin, build/tests) that is build/etc/vigil/security, a link to the
/// development PKI in build/security. Empty when /proc/self/exe cannot be read.
[[nodiscard]] std::string default_security_dir();

/// Picks the folder and the role's files and validates them: every file exists and is readable,
/// certificates are PEM X.509 within their validity, the identity certificate is signed by the
/// identity CA and matches its key, governance and permissions are signed by the permissions
/// CA, Cyclone's plugins are installed. Each error names the file. Insecure options give a
/// disabled config without looking at any file.
[[nodiscard]] Result<SecurityConfig, Error<SecurityError>> resolve_security(
    const SecurityOptions& options, SecurityRole role);

/// Adds the dds.sec.* properties (plugins, files as file: URIs) to a participant QoS. Nothing
/// for a disabled config.
void apply_security_qos(const SecurityConfig& config, dds_qos_t* qos);

/// One line for the start-up banner: "DDS Security on (role controller, /path)" or the
/// --insecure warning.
std::string security_summary(const SecurityConfig& config);
/// The warning printed on every start with --insecure.
const char* insecure_warning() noexcept;

}  // namespace vigil::wire
