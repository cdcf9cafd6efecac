#include "dynamic_value.h"

#include <cstdio>
#include <map>

#include <fastrtps/types/DynamicType.h>
#include <fastrtps/types/DynamicTypeBuilder.h>
#include <fastrtps/types/DynamicTypeBuilderFactory.h>
#include <fastrtps/types/DynamicTypeMember.h>
#include <fastrtps/types/MemberDescriptor.h>
#include <fastrtps/types/TypeDescriptor.h>

namespace mrlc::topic_tool {

namespace types = eprosima::fastrtps::types;

namespace {

Value unsupported(types::TypeKind kind) {
  char text[40];
  std::snprintf(text, sizeof text, "<unsupported kind 0x%02x>", static_cast<unsigned>(kind));
  return Value::of_text(text);
}

/// Aliases read as the type they stand for.
types::DynamicType_ptr resolve_alias(types::DynamicType_ptr type) {
  while (type && type->get_kind() == types::TK_ALIAS) type = type->get_descriptor()->get_base_type();
  return type;
}

Value struct_value(types::DynamicData& data, const types::DynamicType_ptr& type);

/// Member (or element) `id` of `data`, whose type is `type`.
Value member_value(types::DynamicData& data, types::MemberId id, types::DynamicType_ptr type) {
  type = resolve_alias(type);
  if (!type) return Value::of_text("<no type>");
  switch (type->get_kind()) {
    case types::TK_BOOLEAN:
      return Value::of_bool(data.get_bool_value(id));
    case types::TK_BYTE:
      return Value::of_uint(data.get_byte_value(id));
    case types::TK_INT16:
      return Value::of_int(data.get_int16_value(id));
    case types::TK_INT32:
      return Value::of_int(data.get_int32_value(id));
    case types::TK_INT64:
      return Value::of_int(data.get_int64_value(id));
    case types::TK_UINT16:
      return Value::of_uint(data.get_uint16_value(id));
    case types::TK_UINT32:
      return Value::of_uint(data.get_uint32_value(id));
    case types::TK_UINT64:
      return Value::of_uint(data.get_uint64_value(id));
    case types::TK_FLOAT32:
      return Value::of_real(static_cast<double>(data.get_float32_value(id)));
    case types::TK_FLOAT64:
      return Value::of_real(data.get_float64_value(id));
    case types::TK_FLOAT128:
      return Value::of_real(static_cast<double>(data.get_float128_value(id)));
    case types::TK_CHAR8:
      return Value::of_text(std::string(1, data.get_char8_value(id)));
    case types::TK_STRING8:
      return Value::of_text(data.get_string_value(id));
    case types::TK_ENUM:
      return Value::of_text(data.get_enum_value(id));
    case types::TK_STRUCTURE:
    case types::TK_ARRAY:
    case types::TK_SEQUENCE: {
      types::DynamicData* nested = data.loan_value(id);
      if (nested == nullptr) return Value::of_text("<unreadable>");
      Value out;
      if (type->get_kind() == types::TK_STRUCTURE) {
        out = struct_value(*nested, type);
      } else {
        out = Value::list();
        const types::DynamicType_ptr element = type->get_descriptor()->get_element_type();
        const std::uint32_t count = nested->get_item_count();
        out.items.reserve(count);
        for (std::uint32_t i = 0; i < count; ++i) out.items.push_back(member_value(*nested, i, element));
      }
      data.return_loaned_value(nested);
      return out;
    }
    default:
      return unsupported(type->get_kind());
  }
}

Value struct_value(types::DynamicData& data, const types::DynamicType_ptr& type) {
  Value out = Value::map();
  std::map<types::MemberId, types::DynamicTypeMember*> members;  // ordered by id: declaration order
  type->get_all_members(members);
  out.fields.reserve(members.size());
  for (const auto& [id, member] : members) {
    out.fields.emplace_back(member->get_name(), member_value(data, id, member->get_descriptor()->get_type()));
  }
  return out;
}

}  // namespace

types::DynamicType_ptr leading_members(const types::DynamicType_ptr& full,
                                       const std::vector<std::string>& member_names) {
  if (!full || member_names.empty()) return types::DynamicType_ptr();
  std::map<std::string, types::DynamicTypeMember*> by_name;
  full->get_all_members_by_name(by_name);
  types::DynamicTypeBuilderFactory* factory = types::DynamicTypeBuilderFactory::get_instance();
  types::DynamicTypeBuilder* builder = factory->create_struct_builder();
  types::DynamicType_ptr out;
  bool complete = builder != nullptr && builder->set_name(full->get_name()) == types::ReturnCode_t::RETCODE_OK;
  for (std::size_t i = 0; complete && i < member_names.size(); ++i) {
    const auto it = by_name.find(member_names[i]);
    complete = it != by_name.end() &&
               builder->add_member(static_cast<types::MemberId>(i), member_names[i],
                                   it->second->get_descriptor()->get_type()) == types::ReturnCode_t::RETCODE_OK;
  }
  if (complete) out = builder->build();
  if (builder != nullptr) factory->delete_builder(builder);
  return out;
}

Value to_value(types::DynamicData& data, const types::DynamicType_ptr& sample_type) {
  const types::DynamicType_ptr type = resolve_alias(sample_type);
  if (!type) return Value::of_text("<no type>");
  if (type->get_kind() != types::TK_STRUCTURE) return member_value(data, 0, type);
  return struct_value(data, type);
}

}  // namespace mrlc::topic_tool
