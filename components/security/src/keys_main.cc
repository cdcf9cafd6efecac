// mrlc_keys: the DDS Security documents of an MRLC deployment, from the role table (mrlc/dds/roles.h).
//
//   mrlc_keys documents --out DIR --robots N [--roles plant,servo,... | --deployment FILE] [--domain D]
//                       --not-before YYYY-MM-DDTHH:MM:SS --not-after YYYY-MM-DDTHH:MM:SS [--subject-base O=MRLC]
//
// writes the unsigned XML (governance.xml, enclaves/<enclave>/permissions.xml) and each enclave's certificate
// subject (enclaves/<enclave>/subject); deploy/keys makes the keys and certificates and signs the documents.
// --deployment: the roles are the `roles:` of a deployment file, read and validated by mrlc_launch's own
// loader (components/launcher/deployment.h: a refused file is "<file>: <key.path>: <reason>"); a role that
// is not a DDS participant (discovery_server) gets no enclave, with a note on stdout.
// It touches no key. Exit status: 0 written, 1 a file could not be written, 2 bad command line or file.

#include <cstdint>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "deployment.h"
#include "mrlc/dds/roles.h"
#include "mrlc/security/documents.h"

namespace {

std::vector<std::string> table_roles() {
  std::vector<std::string> roles;
  for (const auto& grants : mrlc::dds::role_grants()) roles.emplace_back(grants.role);
  return roles;
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : ",") + item;
  return out;
}

/// The roles of a deployment file that get an enclave, in file order. Throws mrlc::launch::DeploymentError
/// for a file the launcher refuses, a role that is not in the role table, or no role left.
std::vector<std::string> deployment_roles(const std::string& file) {
  const mrlc::launch::Deployment deployment = mrlc::launch::load_deployment(file);
  std::vector<std::string> roles;
  for (const mrlc::launch::RoleSpec& role : deployment.roles) {
    if (role.name == mrlc::launch::kDiscoveryServerRole) {
      std::cout << "mrlc_keys: note: role '" << role.name << "' of " << file
                << " is not a participant of the role table: no enclave\n";
      continue;
    }
    if (mrlc::dds::find_role(role.name) == nullptr)
      throw mrlc::launch::DeploymentError(file, "roles." + role.name,
                                          "not a role of the role table (" + joined(table_roles()) + ")");
    roles.push_back(role.name);
  }
  if (roles.empty()) throw mrlc::launch::DeploymentError(file, "roles", "no role that is a DDS participant");
  return roles;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "mrlc_keys: the DDS Security documents (governance, per-enclave permissions) of an MRLC deployment, "
      "from the role table. Signing, keys and certificates: deploy/keys."};
  app.require_subcommand(1);

  std::string out;
  std::uint32_t robots = 1;
  std::vector<std::string> roles = table_roles();
  std::optional<std::uint32_t> domain;
  std::string not_before, not_after, subject_base = "O=MRLC";
  bool payload_encryption = false;

  CLI::App* documents = app.add_subcommand(
      "documents",
      "Write DIR/governance.xml, and DIR/enclaves/robot<R>/<role>/{permissions.xml,subject} for every robot and "
      "role, and DIR/enclaves/observer/{permissions.xml,subject} (reads mrlc/*, writes nothing). Existing "
      "documents are replaced.");
  documents->add_option("--out", out, "Directory of the documents (made if missing)")->required();
  documents->add_option("--robots", robots, "Robots 0..N-1")->check(CLI::Range(1u, 1000u));
  std::string deployment_file;
  CLI::Option* roles_option =
      documents
          ->add_option("--roles", roles,
                       "Comma-separated roles of the table (default: all: " + joined(table_roles()) + ")")
          ->delimiter(',');
  documents
      ->add_option("--deployment", deployment_file,
                   "The roles of this deployment file's roles: instead (read and validated as mrlc_launch reads "
                   "it; discovery_server gets no enclave)")
      ->excludes(roles_option);
  documents
      ->add_option("--domain", domain,
                   "The one DDS domain the documents allow (default: every domain, 0.." +
                       std::to_string(mrlc::security::kMaxDomainId) + ")")
      ->check(CLI::Range(0u, mrlc::security::kMaxDomainId));
  documents->add_option("--not-before", not_before, "Start of the permissions' validity, UTC, YYYY-MM-DDTHH:MM:SS")
      ->required();
  documents->add_option("--not-after", not_after, "End of the permissions' validity, UTC, YYYY-MM-DDTHH:MM:SS")
      ->required();
  documents
      ->add_option("--subject-base", subject_base,
                   "Subject attributes before each enclave's CN=robot<R>.<role> (or CN=observer), most general "
                   "first, comma-separated: C, ST, L, O, OU")
      ->capture_default_str();
  documents->add_flag("--payload-encryption", payload_encryption,
                      "Encrypt every sample's payload and submessages end to end too (data and metadata "
                      "protection ENCRYPT), beside every RTPS message (about 1.8x the secured round trip)");
  documents->footer(
      "Fast DDS 2.9.1 reads the validity times in the local time zone of the participant's host (mktime); run "
      "hosts on UTC or allow for the offset.");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int status = app.exit(e);
    return status == 0 ? 0 : 2;
  }

  if (!deployment_file.empty()) {
    try {
      roles = deployment_roles(deployment_file);
    } catch (const mrlc::launch::DeploymentError& e) {
      std::cerr << "mrlc_keys: " << e.what() << '\n';
      return 2;
    }
  }

  mrlc::security::DocumentOptions options;
  std::vector<mrlc::security::Enclave> enclaves;
  try {
    options.domain = domain;
    options.not_before = not_before;
    options.not_after = not_after;
    options.subject_base = mrlc::security::parse_subject_base(subject_base);
    options.payload_encryption = payload_encryption;
    enclaves = mrlc::security::deployment_enclaves(robots, roles);
    (void)mrlc::security::permissions_xml(enclaves.front(), options);  // dates checked before anything is written
  } catch (const mrlc::security::DocumentError& e) {
    std::cerr << "mrlc_keys: " << e.what() << '\n';
    return 2;
  }
  try {
    const auto written = mrlc::security::write_documents(out, enclaves, options);
    std::cout << "mrlc_keys: " << enclaves.size() << " enclaves (" << robots << " robot" << (robots == 1 ? "" : "s")
              << " x " << roles.size() << " roles, and the observer), " << written.size() << " files in " << out
              << '\n';
  } catch (const std::exception& e) {
    std::cerr << "mrlc_keys: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
