// DDS-Security (OMG DDS-Security 1.1 builtin plugins) for Berth participants, without Fast DDS
// headers: the participant properties that turn on PKI-DH authentication, AES-GCM-GMAC
// encryption and Access-Permissions access control for one node, from a directory made by
// launch_scripts/make_security.sh:
//   DIR/ca.cert.pem                      identity CA and permissions CA
//   DIR/governance.p7s                   signed governance (encryption + authentication)
//   DIR/<identity>/cert.pem, key.pem     the node's identity
//   DIR/<identity>/permissions.p7s       the node's signed permissions
// Participant (dds.hpp) applies them when BERTH_SECURITY_DIR is set; the identity is the node
// name unless BERTH_SECURITY_IDENTITY names another one (tools and tests). A set
// BERTH_SECURITY_DIR whose files are missing is an error, never a silent insecure start.
#pragma once

#include <map>
#include <optional>
#include <stdexcept>
#include <string>

namespace berth::security {

class SecurityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SecurityConfig {
  std::string dir;       ///< absolute path of the security directory
  std::string identity;  ///< sub-directory with the node's certificate, key and permissions
};

/// From the environment: BERTH_SECURITY_DIR (unset or empty: nullopt, security off) and
/// BERTH_SECURITY_IDENTITY (default `node_name`).
std::optional<SecurityConfig> configFromEnv(const std::string& node_name);

/// `file:///abs/path` for a path (made absolute against the working directory).
std::string fileUri(const std::string& path);

/// The dds.sec.* participant properties for `cfg`. Throws SecurityError naming the first
/// missing or unreadable file.
std::map<std::string, std::string> participantProperties(const SecurityConfig& cfg);

}  // namespace berth::security
