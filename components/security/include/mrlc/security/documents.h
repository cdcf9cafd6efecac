// documents.h -- the DDS Security XML documents of an MRLC deployment, from the role table (mrlc/dds/roles.h).
//
//   governance.xml                            one for the deployment: authentication required, join access
//                                             control, discovery, liveliness and every RTPS message encrypted;
//                                             every topic (mrlc/* and any other) access-controlled and
//                                             encrypted
//   enclaves/robot<R>/<role>/permissions.xml  one grant: publish exactly the role's publish leaves of robot R,
//                                             subscribe exactly its subscribe leaves, default DENY
//   enclaves/observer/permissions.xml         tools: subscribe mrlc/*, publish nothing, default DENY
//   enclaves/.../subject                      the enclave certificate's subject, as openssl's -subj reads it
//
// Element names and their order are those of the DDS Security 1.1 schemas, which Fast DDS 2.9's
// GovernanceParser and PermissionsParser require in that order.
//
// Subjects: a subject is the deployment's base (e.g. O=MRLC) plus CN=<enclave common name>
// ("robot0.servo", "observer"). The certificate gets it through `openssl req -subj /O=MRLC/CN=robot0.servo`;
// the permissions document names it in RFC 2253 order, most specific first ("CN=robot0.servo,O=MRLC"):
// Fast DDS 2.9.1 compares the grant's subject_name, attribute by attribute as text, with the certificate's
// subject printed by X509_NAME_print_ex(XN_FLAG_RFC2253), which reverses openssl's order.
// Attribute values are restricted to characters that neither RFC 2253 nor openssl's -subj escape.
//
// No Fast DDS here: plain text out, for mrlc_keys and its unit tests.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace mrlc::security {

/// A bad argument: unknown role, malformed subject or date, empty interval. The message says which.
struct DocumentError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// The first and the last DDS domain id "all domains" stands for: Fast DDS 2.9 needs an explicit max (an
/// id_range without one is the single domain min), and 232 is the largest id the default RTPS port mapping
/// allows.
inline constexpr std::uint32_t kMaxDomainId = 232;

/// A distinguished name, most general attribute first (openssl's -subj order), e.g. {{"O","MRLC"},{"CN","x"}}.
using DistinguishedName = std::vector<std::pair<std::string, std::string>>;

/// Parses "O=MRLC,OU=lab" (most general first). Attributes: C, ST, L, O, OU (CN is the enclave's own).
/// Values: letters, digits, space (not at either end), '.', '_', '-'. Throws DocumentError.
DistinguishedName parse_subject_base(std::string_view text);

/// "CN=robot0.servo,O=MRLC": the order and form of X509_NAME_print_ex(XN_FLAG_RFC2253), what Fast DDS
/// 2.9.1 compares permissions with.
std::string rfc2253(const DistinguishedName& name);

/// "/O=MRLC/CN=robot0.servo": the -subj argument of openssl req.
std::string openssl_subject(const DistinguishedName& name);

/// "YYYY-MM-DDTHH:MM:SS" with an optional trailing 'Z', UTC; returns it normalised with 'Z'. Throws
/// DocumentError when malformed or out of range.
std::string normalise_utc_time(std::string_view text);

/// One identity of the deployment: a role of one robot, or the observer.
struct Enclave {
  std::string role;                    ///< a role of role_grants(), or kObserverRole
  std::optional<std::uint32_t> robot;  ///< empty for the observer

  /// "robot0/servo" or "observer": its directory under enclaves/ (mrlc::dds::enclave_name).
  std::string path() const;
  /// "robot0.servo" or "observer": its certificate's CN and its grant's name.
  std::string common_name() const;
};

/// What every document of a deployment shares.
struct DocumentOptions {
  std::optional<std::uint32_t> domain;  ///< empty: every domain 0..kMaxDomainId
  std::string not_before;               ///< UTC, see normalise_utc_time
  std::string not_after;
  DistinguishedName subject_base{{"O", "MRLC"}};
  /// Also encrypt each sample's payload and submessages end to end (data_protection_kind and
  /// metadata_protection_kind ENCRYPT), beside every RTPS message (rtps_protection_kind ENCRYPT, always).
  /// Off by default: with no relay between the participants it adds no secrecy the message encryption does
  /// not give, and it cost a round trip of 226-238 us against 123-127 us (dds_pingpong, JointState, lockstep
  /// QoS; 85 us unsecured), the lockstep step 256-276 us against 152-154 us.
  bool payload_encryption = false;
};

/// The enclaves of `robots` robots (0..robots-1) of `roles` (each of role_grants(), in the given order),
/// then the observer. Throws DocumentError for a role outside the table (the observer included: it is not
/// per robot), a repeated role or robots == 0.
std::vector<Enclave> deployment_enclaves(std::uint32_t robots, const std::vector<std::string>& roles);

/// The enclave's certificate subject: options.subject_base + CN=common_name.
DistinguishedName enclave_subject(const Enclave& enclave, const DocumentOptions& options);

/// governance.xml.
std::string governance_xml(const DocumentOptions& options);

/// The permissions document of one enclave. Throws DocumentError for a role outside the table or dates that
/// are malformed or not_before >= not_after.
std::string permissions_xml(const Enclave& enclave, const DocumentOptions& options);

/// Writes governance.xml and, per enclave, enclaves/<path>/{permissions.xml, subject} under `out`
/// (directories made, files replaced). Returns the files written. Throws DocumentError or
/// std::filesystem::filesystem_error.
std::vector<std::filesystem::path> write_documents(const std::filesystem::path& out,
                                                   const std::vector<Enclave>& enclaves,
                                                   const DocumentOptions& options);

}  // namespace mrlc::security
