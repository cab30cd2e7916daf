#include "berth/common/security.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace berth::security {

namespace fs = std::filesystem;

std::optional<SecurityConfig> configFromEnv(const std::string& node_name) {
  const char* dir = std::getenv("BERTH_SECURITY_DIR");
  if (!dir || !*dir) return std::nullopt;
  const char* id = std::getenv("BERTH_SECURITY_IDENTITY");
  SecurityConfig c;
  c.dir = fs::absolute(dir).lexically_normal().string();
  c.identity = (id && *id) ? id : node_name;
  return c;
}

std::string fileUri(const std::string& path) {
  return "file://" + fs::absolute(path).lexically_normal().string();
}

namespace {
std::string requireFile(const fs::path& p, const std::string& what) {
  std::ifstream in(p);
  if (!in) {
    throw SecurityError("DDS-Security: " + what + " " + p.string() +
                        " is missing or unreadable (make it with launch_scripts/make_security.sh)");
  }
  return fileUri(p.string());
}
}  // namespace

std::map<std::string, std::string> participantProperties(const SecurityConfig& cfg) {
  if (cfg.identity.empty() || cfg.identity.find('/') != std::string::npos || cfg.identity == "." ||
      cfg.identity == "..") {
    throw SecurityError("DDS-Security: identity '" + cfg.identity + "' is not a plain node name");
  }
  const fs::path dir(cfg.dir);
  const fs::path node = dir / cfg.identity;
  const std::string ca = requireFile(dir / "ca.cert.pem", "CA certificate");
  const std::string gov = requireFile(dir / "governance.p7s", "signed governance");
  const std::string cert = requireFile(node / "cert.pem", "identity certificate of " + cfg.identity);
  const std::string key = requireFile(node / "key.pem", "private key of " + cfg.identity);
  const std::string perm = requireFile(node / "permissions.p7s", "signed permissions of " + cfg.identity);
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", ca},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", cert},
      {"dds.sec.auth.builtin.PKI-DH.private_key", key},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", ca},
      {"dds.sec.access.builtin.Access-Permissions.governance", gov},
      {"dds.sec.access.builtin.Access-Permissions.permissions", perm},
  };
}

}  // namespace berth::security
