# Type support generated from mrlc.idl at build time (into the build tree).
#   #include <mrlc_idl/mrlc.h>             -- the C++ structs
#   #include <mrlc_idl/mrlcPubSubTypes.h>  -- the Fast DDS TopicDataTypes
mrlc_add_idl_library(mrlc_idl
    IDL_FILES "${CMAKE_CURRENT_SOURCE_DIR}/mrlc.idl"
    INCLUDE_SUBDIR mrlc_idl)
