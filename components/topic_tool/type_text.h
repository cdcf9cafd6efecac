// The type a writer announces (its complete TypeObject) as IDL-like text, and whether mrlc_topic can
// decode it.
//
// A TypeObject describes one type; the types it uses are referred to by their TypeObject hash. Those
// are known only through TypeInformation and the TypeLookup service, which the MRLC writers do not
// offer (Cyclone DDS 0.10 refuses TypeInformation): a member of an enum or nested-struct type stays
// unresolved, and such a type cannot be decoded. Primitives, strings and arrays or sequences of them
// are described in place, so types made of those (JointState, ...) decode fully.
#pragma once

#include <string>
#include <vector>

#include <fastrtps/types/TypeObject.h>

namespace mrlc::topic_tool {

struct TypeDescription {
  std::string idl;  ///< "module a {\n@final\nstruct B {\n    uint32 x;\n};\n};  // module a\n"
  std::vector<std::string> unresolved_members;  ///< members whose type is only a hash
  bool is_struct = false;
  std::vector<std::string> member_names;  ///< in declaration order
  std::size_t first_unresolved = 0;       ///< index of the first unresolved member (or member count)
};

/// Describes the complete TypeObject of `type_name` (nullptr or a minimal one: only the name is known).
TypeDescription describe_type(const std::string& type_name, const eprosima::fastrtps::types::TypeObject* type_object);

}  // namespace mrlc::topic_tool
