#include "type_text.h"

#include <cstdio>

#include <fastrtps/types/TypeIdentifier.h>

namespace mrlc::topic_tool {

namespace types = eprosima::fastrtps::types;

namespace {

std::string primitive_name(types::octet kind) {
  switch (kind) {
    case types::TK_BOOLEAN:
      return "boolean";
    case types::TK_BYTE:
      return "octet";
    case types::TK_INT16:
      return "int16";
    case types::TK_INT32:
      return "int32";
    case types::TK_INT64:
      return "int64";
    case types::TK_UINT16:
      return "uint16";
    case types::TK_UINT32:
      return "uint32";
    case types::TK_UINT64:
      return "uint64";
    case types::TK_FLOAT32:
      return "float";
    case types::TK_FLOAT64:
      return "double";
    case types::TK_FLOAT128:
      return "long double";
    case types::TK_CHAR8:
      return "char";
    case types::TK_CHAR16:
      return "wchar";
    default:
      return {};
  }
}

std::string hash_text(const types::TypeIdentifier& id) {
  std::string out = "0x";
  const types::octet* hash = id.equivalence_hash();
  for (int i = 0; i < 14; ++i) {
    char byte[3];
    std::snprintf(byte, sizeof byte, "%02x", static_cast<unsigned>(hash[i]));
    out += byte;
  }
  return out;
}

std::string bound_text(std::uint32_t bound) { return bound == 0 ? std::string() : ", " + std::to_string(bound); }

/// The type part of a declaration ("sequence<double, 8>") and the part after the name ("[3]").
/// Sets `resolved` false when the type, or an element type, is only a hash.
std::string type_text(const types::TypeIdentifier& id, std::string& after_name, bool& resolved) {
  const types::octet kind = id._d();
  if (const std::string name = primitive_name(kind); !name.empty()) return name;
  switch (kind) {
    case types::TI_STRING8_SMALL:
      return id.string_sdefn().bound() == 0 ? "string" : "string<" + std::to_string(id.string_sdefn().bound()) + ">";
    case types::TI_STRING8_LARGE:
      return id.string_ldefn().bound() == 0 ? "string" : "string<" + std::to_string(id.string_ldefn().bound()) + ">";
    case types::TI_STRING16_SMALL:
      return id.string_sdefn().bound() == 0 ? "wstring" : "wstring<" + std::to_string(id.string_sdefn().bound()) + ">";
    case types::TI_STRING16_LARGE:
      return id.string_ldefn().bound() == 0 ? "wstring" : "wstring<" + std::to_string(id.string_ldefn().bound()) + ">";
    case types::TI_PLAIN_SEQUENCE_SMALL: {
      std::string inner_after;
      const std::string inner = type_text(*id.seq_sdefn().element_identifier(), inner_after, resolved);
      return "sequence<" + inner + inner_after + bound_text(id.seq_sdefn().bound()) + ">";
    }
    case types::TI_PLAIN_SEQUENCE_LARGE: {
      std::string inner_after;
      const std::string inner = type_text(*id.seq_ldefn().element_identifier(), inner_after, resolved);
      return "sequence<" + inner + inner_after + bound_text(id.seq_ldefn().bound()) + ">";
    }
    case types::TI_PLAIN_ARRAY_SMALL: {
      for (const types::SBound b : id.array_sdefn().array_bound_seq()) after_name += "[" + std::to_string(b) + "]";
      std::string inner_after;
      return type_text(*id.array_sdefn().element_identifier(), inner_after, resolved) + inner_after;
    }
    case types::TI_PLAIN_ARRAY_LARGE: {
      for (const types::LBound b : id.array_ldefn().array_bound_seq()) after_name += "[" + std::to_string(b) + "]";
      std::string inner_after;
      return type_text(*id.array_ldefn().element_identifier(), inner_after, resolved) + inner_after;
    }
    case types::EK_COMPLETE:
    case types::EK_MINIMAL:
      resolved = false;
      return "/* type not announced, TypeObject hash " + hash_text(id) + " */";
    default:
      resolved = false;
      char text[48];
      std::snprintf(text, sizeof text, "/* unsupported type identifier 0x%02x */", static_cast<unsigned>(kind));
      return text;
  }
}

}  // namespace

TypeDescription describe_type(const std::string& type_name, const types::TypeObject* type_object) {
  TypeDescription out;
  if (type_object == nullptr || type_object->_d() != types::EK_COMPLETE) {
    out.idl = "// " + type_name + ": the writers announce no complete TypeObject\n";
    return out;
  }
  const types::CompleteTypeObject& complete = type_object->complete();
  if (complete._d() != types::TK_STRUCTURE) {
    char text[96];
    std::snprintf(text, sizeof text, ": a type of kind 0x%02x, not a struct (not shown)\n",
                  static_cast<unsigned>(complete._d()));
    out.idl = "// " + type_name + text;
    return out;
  }
  out.is_struct = true;
  // IDL declares a scoped name inside its modules: mrlc::msg::JointState is struct JointState in module msg
  // of module mrlc (what IDL parsers, Foxglove's among them, accept).
  std::vector<std::string> scopes;
  std::string leaf = type_name;
  for (std::size_t at; (at = leaf.find("::")) != std::string::npos;) {
    scopes.push_back(leaf.substr(0, at));
    leaf = leaf.substr(at + 2);
  }
  for (const std::string& scope : scopes) out.idl += "module " + scope + " {\n";
  bool base_unresolved = false;
  const types::CompleteStructType& structure = complete.struct_type();
  const types::StructTypeFlag& flags = structure.struct_flags();
  if (flags.IS_FINAL()) out.idl += "@final\n";
  if (flags.IS_APPENDABLE()) out.idl += "@appendable\n";
  if (flags.IS_MUTABLE()) out.idl += "@mutable\n";
  out.idl += "struct " + leaf;
  if (structure.header().base_type()._d() != 0) {
    bool resolved = true;
    std::string after;
    out.idl += " : " + type_text(structure.header().base_type(), after, resolved);
    if (!resolved) {
      out.unresolved_members.push_back("(base type)");
      out.first_unresolved = 0;  // the base type's members come first: nothing can be decoded
      base_unresolved = true;
    }
  }
  out.idl += " {\n";
  for (const types::CompleteStructMember& member : structure.member_seq()) {
    bool resolved = true;
    std::string after_name;
    const std::string type = type_text(member.common().member_type_id(), after_name, resolved);
    out.idl += "    ";
    if (member.common().member_flags().IS_KEY()) out.idl += "@key ";
    if (member.common().member_flags().IS_OPTIONAL()) out.idl += "@optional ";
    out.idl += type + " " + member.detail().name() + after_name + ";\n";
    if (!resolved) out.unresolved_members.push_back(member.detail().name());
    if (resolved && !base_unresolved && out.first_unresolved == out.member_names.size()) ++out.first_unresolved;
    out.member_names.push_back(member.detail().name());
  }
  out.idl += "};\n";
  for (std::size_t i = scopes.size(); i-- > 0;) out.idl += "};  // module " + scopes[i] + "\n";
  return out;
}

}  // namespace mrlc::topic_tool
