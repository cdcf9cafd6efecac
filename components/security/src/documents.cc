// documents.cc -- see mrlc/security/documents.h.
#include "mrlc/security/documents.h"

#include <algorithm>
#include <array>
#include <fstream>
#include <sstream>

#include "mrlc/dds/roles.h"

namespace mrlc::security {

namespace fs = std::filesystem;

namespace {

constexpr std::array<std::string_view, 5> kBaseAttributes = {"C", "ST", "L", "O", "OU"};

bool value_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == ' ' || c == '.' ||
         c == '_' || c == '-';
}

std::string trim(std::string_view text) {
  const auto first = text.find_first_not_of(' ');
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(' ');
  return std::string(text.substr(first, last - first + 1));
}

// Text content of an element; the names and values written here never need it, but it costs nothing.
std::string xml_text(std::string_view text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string domains_xml(const DocumentOptions& options, const std::string& indent) {
  std::ostringstream out;
  out << indent << "<domains>\n";
  if (options.domain)
    out << indent << "  <id>" << *options.domain << "</id>\n";
  else
    out << indent << "  <id_range><min>0</min><max>" << kMaxDomainId << "</max></id_range>\n";
  out << indent << "</domains>\n";
  return out.str();
}

void topic_rule(std::ostream& out, std::string_view expression, bool payload_encryption) {
  const char* payload = payload_encryption ? "ENCRYPT" : "NONE";
  out << "        <topic_rule>\n"
      << "          <topic_expression>" << xml_text(expression) << "</topic_expression>\n"
      << "          <enable_discovery_protection>true</enable_discovery_protection>\n"
      << "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
      << "          <enable_read_access_control>true</enable_read_access_control>\n"
      << "          <enable_write_access_control>true</enable_write_access_control>\n"
      << "          <metadata_protection_kind>" << payload << "</metadata_protection_kind>\n"
      << "          <data_protection_kind>" << payload << "</data_protection_kind>\n"
      << "        </topic_rule>\n";
}

void topics_block(std::ostream& out, std::string_view kind, const std::vector<std::string>& topics) {
  if (topics.empty()) return;  // nothing of this kind: no block (the default DENY applies)
  out << "        <" << kind << ">\n          <topics>\n";
  for (const std::string& topic : topics) out << "            <topic>" << xml_text(topic) << "</topic>\n";
  out << "          </topics>\n        </" << kind << ">\n";
}

void check_interval(const DocumentOptions& options, std::string& not_before, std::string& not_after) {
  not_before = normalise_utc_time(options.not_before);
  not_after = normalise_utc_time(options.not_after);
  // Same fixed-width format: text order is time order.
  if (not_before >= not_after)
    throw DocumentError("validity: not_before " + not_before + " is not before not_after " + not_after);
}

std::string known_roles() {
  std::string list;
  for (const auto& grants : dds::role_grants()) list += (list.empty() ? "" : ", ") + std::string(grants.role);
  return list;
}

}  // namespace

DistinguishedName parse_subject_base(std::string_view text) {
  DistinguishedName name;
  if (trim(text).empty()) throw DocumentError("subject base: empty (expected e.g. O=MRLC)");
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto comma = std::min(text.find(',', start), text.size());
    const std::string_view part = text.substr(start, comma - start);
    const auto equals = part.find('=');
    if (equals == std::string_view::npos)
      throw DocumentError("subject base: '" + std::string(part) + "' is not ATTRIBUTE=VALUE");
    const std::string key = trim(part.substr(0, equals));
    const std::string value = trim(part.substr(equals + 1));
    if (std::find(kBaseAttributes.begin(), kBaseAttributes.end(), key) == kBaseAttributes.end())
      throw DocumentError("subject base: attribute '" + key +
                          "' is not one of C, ST, L, O, OU (CN is the enclave's own)");
    if (value.empty() || !std::all_of(value.begin(), value.end(), value_char))
      throw DocumentError("subject base: value '" + value + "' of " + key +
                          " must be letters, digits, space, '.', '_' or '-'");
    name.emplace_back(key, value);
    start = comma + 1;
  }
  return name;
}

std::string rfc2253(const DistinguishedName& name) {
  std::string out;
  for (auto it = name.rbegin(); it != name.rend(); ++it) out += (out.empty() ? "" : ",") + it->first + "=" + it->second;
  return out;
}

std::string openssl_subject(const DistinguishedName& name) {
  std::string out;
  for (const auto& [key, value] : name) out += "/" + key + "=" + value;
  return out;
}

std::string normalise_utc_time(std::string_view text) {
  const std::string_view original = text;
  if (!text.empty() && text.back() == 'Z') text.remove_suffix(1);
  auto bad = [&original](const std::string& why) {
    return DocumentError("time '" + std::string(original) + "': " + why + " (expected YYYY-MM-DDTHH:MM:SS, UTC)");
  };
  static constexpr std::string_view kShape = "dddd-dd-ddTdd:dd:dd";
  if (text.size() != kShape.size()) throw bad("malformed");
  for (std::size_t i = 0; i < kShape.size(); ++i) {
    const bool ok = kShape[i] == 'd' ? (text[i] >= '0' && text[i] <= '9') : text[i] == kShape[i];
    if (!ok) throw bad("malformed");
  }
  auto number = [&text](std::size_t at, std::size_t length) {
    int value = 0;
    for (std::size_t i = at; i < at + length; ++i) value = value * 10 + (text[i] - '0');
    return value;
  };
  const int year = number(0, 4), month = number(5, 2), day = number(8, 2);
  const int hour = number(11, 2), minute = number(14, 2), second = number(17, 2);
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  static constexpr std::array<int, 12> kDays = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (year < 1970) throw bad("before 1970");
  if (month < 1 || month > 12) throw bad("no such month");
  if (day < 1 || day > kDays[static_cast<std::size_t>(month - 1)] + (month == 2 && leap ? 1 : 0))
    throw bad("no such day");
  if (hour > 23 || minute > 59 || second > 59) throw bad("no such time of day");
  return std::string(text) + "Z";
}

std::string Enclave::path() const {
  if (!robot) return role;
  return "robot" + std::to_string(*robot) + "/" + role;
}

std::string Enclave::common_name() const {
  if (!robot) return role;
  return "robot" + std::to_string(*robot) + "." + role;
}

std::vector<Enclave> deployment_enclaves(std::uint32_t robots, const std::vector<std::string>& roles) {
  if (robots == 0) throw DocumentError("robots: at least 1");
  for (std::size_t i = 0; i < roles.size(); ++i) {
    if (roles[i] == dds::kObserverRole)
      throw DocumentError("role 'observer' is not per robot: its one enclave is always written");
    if (dds::find_role(roles[i]) == nullptr)
      throw DocumentError("role '" + roles[i] + "' is not in the role table (" + known_roles() + ")");
    if (std::find(roles.begin(), roles.begin() + static_cast<std::ptrdiff_t>(i), roles[i]) !=
        roles.begin() + static_cast<std::ptrdiff_t>(i))
      throw DocumentError("role '" + roles[i] + "' given twice");
  }
  std::vector<Enclave> enclaves;
  for (std::uint32_t robot = 0; robot < robots; ++robot)
    for (const std::string& role : roles) enclaves.push_back(Enclave{role, robot});
  enclaves.push_back(Enclave{std::string(dds::kObserverRole), std::nullopt});
  return enclaves;
}

DistinguishedName enclave_subject(const Enclave& enclave, const DocumentOptions& options) {
  DistinguishedName name = options.subject_base;
  name.emplace_back("CN", enclave.common_name());
  return name;
}

std::string governance_xml(const DocumentOptions& options) {
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<!-- MRLC governance, written by mrlc_keys: every participant authenticated and allowed to join by its\n"
      << "     permissions; discovery, liveliness and every RTPS message encrypted (the samples with them); every\n"
      << "     topic (mrlc/* and any other) needs a grant to be read or written"
      << (options.payload_encryption ? "; its data and metadata are encrypted\n     once more, end to end. -->\n"
                                     : ". -->\n")
      << "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\n"
      << "     "
         "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
         "omg_shared_ca_governance.xsd\">\n"
      << "  <domain_access_rules>\n"
      << "    <domain_rule>\n"
      << domains_xml(options, "      ")
      << "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
      << "      <enable_join_access_control>true</enable_join_access_control>\n"
      << "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
      << "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
      << "      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>\n"
      << "      <topic_access_rules>\n";
  topic_rule(out, "mrlc/*", options.payload_encryption);
  topic_rule(out, "*", options.payload_encryption);
  out << "      </topic_access_rules>\n"
      << "    </domain_rule>\n"
      << "  </domain_access_rules>\n"
      << "</dds>\n";
  return out.str();
}

std::string permissions_xml(const Enclave& enclave, const DocumentOptions& options) {
  std::vector<std::string> publish, subscribe;
  if (enclave.role == dds::kObserverRole) {
    subscribe.emplace_back("mrlc/*");
  } else {
    const dds::RoleGrants* grants = dds::find_role(enclave.role);
    if (grants == nullptr)
      throw DocumentError("role '" + enclave.role + "' is not in the role table (" + known_roles() + ")");
    if (!enclave.robot) throw DocumentError("role '" + enclave.role + "' needs a robot id");
    const std::string prefix = "mrlc/robot" + std::to_string(*enclave.robot) + "/";
    for (std::string_view leaf : grants->publish) publish.push_back(prefix + std::string(leaf));
    for (std::string_view leaf : grants->subscribe) subscribe.push_back(prefix + std::string(leaf));
  }
  std::string not_before, not_after;
  check_interval(options, not_before, not_after);

  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<!-- MRLC permissions of enclave " << xml_text(enclave.path())
      << ", written by mrlc_keys from the role table. -->\n"
      << "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\n"
      << "     "
         "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
         "omg_shared_ca_permissions.xsd\">\n"
      << "  <permissions>\n"
      << "    <grant name=\"" << xml_text(enclave.common_name()) << "\">\n"
      << "      <subject_name>" << xml_text(rfc2253(enclave_subject(enclave, options))) << "</subject_name>\n"
      << "      <validity>\n"
      << "        <not_before>" << not_before << "</not_before>\n"
      << "        <not_after>" << not_after << "</not_after>\n"
      << "      </validity>\n"
      << "      <allow_rule>\n"
      << domains_xml(options, "        ");
  topics_block(out, "publish", publish);
  topics_block(out, "subscribe", subscribe);
  out << "      </allow_rule>\n"
      << "      <default>DENY</default>\n"
      << "    </grant>\n"
      << "  </permissions>\n"
      << "</dds>\n";
  return out.str();
}

std::vector<fs::path> write_documents(const fs::path& out, const std::vector<Enclave>& enclaves,
                                      const DocumentOptions& options) {
  // Everything is made in memory first: a bad argument writes nothing.
  std::vector<std::pair<fs::path, std::string>> files;
  files.emplace_back(out / "governance.xml", governance_xml(options));
  for (const Enclave& enclave : enclaves) {
    const fs::path dir = out / "enclaves" / enclave.path();
    files.emplace_back(dir / "permissions.xml", permissions_xml(enclave, options));
    files.emplace_back(dir / "subject", openssl_subject(enclave_subject(enclave, options)) + "\n");
  }
  std::vector<fs::path> written;
  for (const auto& [path, text] : files) {
    fs::create_directories(path.parent_path());
    std::ofstream file(path, std::ios::binary | std::ios::trunc);
    file << text;
    file.close();
    if (!file) throw fs::filesystem_error("cannot write", path, std::make_error_code(std::errc::io_error));
    written.push_back(path);
  }
  return written;
}

}  // namespace mrlc::security
