// security.h -- DDS Security for a participant: the keystore's files, as Fast DDS 2.9 participant properties.
//
// A keystore (made by deploy/keys) holds, for a deployment:
//   public/identity_ca.cert.pem      signs every identity certificate
//   public/permissions_ca.cert.pem   signs the governance and every permissions document (a second CA: with
//                                    one, Fast DDS 2.9.1 accepts permissions signed by any identity's own
//                                    key, CVE-2023-24010)
//   public/governance.p7s            what is protected: authentication required, join access control, every
//                                    RTPS message and every MRLC topic's data encrypted
//   enclaves/robot<R>/<role>/        one per role and robot: cert.pem, key.pem (0600), permissions.p7s
//   enclaves/observer/               tools: reads every topic, writes none
//   private/                         the two CA keys; never copied to a host that runs roles
// A participant uses the builtin plugins PKI-DH (authentication), Access-Permissions and AES-GCM-GMAC
// (cryptography). The files are handed to Fast DDS as file:// URIs (a bare path is refused by 2.9.1).
// A library of its own (mrlc_dds_security: Fast DDS only, no MRLC types), for mrlc_topic too.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

namespace mrlc::dds {

/// The six files a secured participant needs (absolute paths).
struct SecurityFiles {
  std::filesystem::path identity_ca, permissions_ca, governance;  ///< shared by the deployment
  std::filesystem::path certificate, private_key, permissions;    ///< the enclave's own
};

/// "robot<R>/<role>", or "observer" for the observer role.
std::string enclave_name(std::uint32_t robot_id, std::string_view role);

/// The files of `enclave` in `keystore`. Throws std::runtime_error naming the first missing file, or a private key
/// that others may read (it must be mode 0600 or stricter), with the command that makes a keystore.
SecurityFiles keystore_files(const std::filesystem::path& keystore, const std::string& enclave);

/// Sets the DDS Security properties of `qos` (plugins and file:// URIs).
void apply_security(const SecurityFiles& files, eprosima::fastdds::dds::DomainParticipantQos& qos);

/// $MRLC_DDS_KEYSTORE (set by mrlc_launch from the deployment's security key), or empty when unset.
std::string keystore_from_environment();

}  // namespace mrlc::dds
