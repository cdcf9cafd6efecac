// One DynamicData sample (a type learnt at run time) as a Value tree.
#pragma once

#include <fastrtps/types/DynamicData.h>
#include <fastrtps/types/DynamicTypePtr.h>

#include <string>
#include <vector>

#include "value.h"

namespace mrlc::topic_tool {

/// A struct of the same name with the members `member_names` (a leading part of the type's members),
/// taken from `full`: deserializing with it reads those and ignores the rest of the sample, whose
/// layout before them is the same. Used when the type of a later member is unknown. Null when one of
/// the names is not in `full`.
eprosima::fastrtps::types::DynamicType_ptr leading_members(const eprosima::fastrtps::types::DynamicType_ptr& full,
                                                           const std::vector<std::string>& member_names);

/// `type` is the type `data` was created with. Structs become Maps (members in declaration order), arrays and sequences
/// Lists (multi-dimensional arrays flattened), enums their label, strings Text. A member of a kind it cannot read
/// becomes Text
/// "<unsupported kind 0x..>".
Value to_value(eprosima::fastrtps::types::DynamicData& data, const eprosima::fastrtps::types::DynamicType_ptr& type);

}  // namespace mrlc::topic_tool
