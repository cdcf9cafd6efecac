// One DynamicData sample (a type learnt at run time) as a Value tree.
#pragma once

#include <fastrtps/types/DynamicData.h>
#include <fastrtps/types/DynamicTypePtr.h>

#include "value.h"

namespace mrlc::topic_tool {

/// `type` is the type `data` was created with. Structs become Maps (members in declaration order), arrays and sequences Lists (multi-dimensional
/// arrays flattened), enums their label, strings Text. A member of a kind it cannot read becomes Text
/// "<unsupported kind 0x..>".
Value to_value(eprosima::fastrtps::types::DynamicData& data, const eprosima::fastrtps::types::DynamicType_ptr& type);

}  // namespace mrlc::topic_tool
