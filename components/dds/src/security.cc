// security.cc -- see mrlc/dds/security.h.
#include "mrlc/dds/security.h"

#include <sys/stat.h>

#include <cstdlib>

#include <stdexcept>

#include "mrlc/dds/roles.h"
#include "mrlc/environment.h"

namespace mrlc::dds {

namespace fs = std::filesystem;

std::string enclave_name(std::uint32_t robot_id, std::string_view role) {
  if (role == kObserverRole) return std::string(kObserverRole);
  return "robot" + std::to_string(robot_id) + "/" + std::string(role);
}

SecurityFiles keystore_files(const fs::path& keystore, const std::string& enclave) {
  const fs::path root = fs::absolute(keystore);
  const fs::path own = root / "enclaves" / enclave;
  SecurityFiles files{root / "public" / "identity_ca.cert.pem",
                      root / "public" / "permissions_ca.cert.pem",
                      root / "public" / "governance.p7s",
                      own / "cert.pem",
                      own / "key.pem",
                      own / "permissions.p7s"};
  for (const fs::path* file : {&files.identity_ca, &files.permissions_ca, &files.governance, &files.certificate,
                               &files.private_key, &files.permissions}) {
    std::error_code ec;
    if (!fs::is_regular_file(*file, ec))
      throw std::runtime_error("keystore '" + keystore.string() + "': no " + file->lexically_relative(root).string() +
                               " for enclave '" + enclave +
                               "' (deploy/keys init DIR makes a keystore for a deployment)");
  }
  struct stat st {};
  if (::stat(files.private_key.c_str(), &st) != 0 || (st.st_mode & (S_IRWXG | S_IRWXO)) != 0)
    throw std::runtime_error("keystore '" + keystore.string() +
                             "': " + files.private_key.lexically_relative(root).string() +
                             " may be read by others: chmod 600 it (a private key is for its own role only)");
  return files;
}

void apply_security(const SecurityFiles& files, eprosima::fastdds::dds::DomainParticipantQos& qos) {
  auto& properties = qos.properties().properties();
  auto set = [&properties](const std::string& name, const std::string& value) { properties.emplace_back(name, value); };
  auto uri = [](const fs::path& path) { return "file://" + path.string(); };
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(files.identity_ca));
  set("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(files.certificate));
  set("dds.sec.auth.builtin.PKI-DH.private_key", uri(files.private_key));
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(files.permissions_ca));
  set("dds.sec.access.builtin.Access-Permissions.governance", uri(files.governance));
  set("dds.sec.access.builtin.Access-Permissions.permissions", uri(files.permissions));
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

std::string keystore_from_environment() {
  const char* env = environment::value(environment::kKeystore);
  return env != nullptr ? std::string(env) : std::string();
}

}  // namespace mrlc::dds
