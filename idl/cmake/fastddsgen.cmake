# fastddsgen.cmake -- generate Fast DDS type support from IDL at build time.
#
#   mrlc_add_idl_library(<target>
#       IDL_FILES <file.idl>...
#       [INCLUDE_SUBDIR <dir>]
#       [KEEP_CONSTRUCTOR_REGISTRATION])
#
# For every IDL file, runs
#     fastddsgen -typeobject -replace -I <idl dir> -t <tmp> -d <out> <file.idl>
# as a build step (re-run only when the IDL changes), then builds the static
# libraries <target>_types (the structs, <name>.cxx) and <target> (the rest,
# linking <target>_types) from the generated .cxx files.
#
# * Generated files live only in the build tree:
#       ${CMAKE_CURRENT_BINARY_DIR}/generated/<INCLUDE_SUBDIR>/
#   INCLUDE_SUBDIR defaults to <target>. Consumers include them as
#       #include <<INCLUDE_SUBDIR>/<name>PubSubTypes.h>
# * The include directory is exported as SYSTEM, and the generated sources are
#   compiled with warnings off: the eProsima templates do not pass
#   -Wall -Wextra -Werror and are not ours to fix.
# * -typeobject emits <name>TypeObject.{h,cxx} with register<name>Types(),
#   which puts the TypeObjects into the TypeObjectFactory (needed by
#   TopicDataType::auto_fill_type_object). fastddsgen also calls it from every
#   struct's default constructor; that call is removed after generation (slow
#   and racy, see strip_typeobject_registration.cmake) unless
#   KEEP_CONSTRUCTOR_REGISTRATION is given. Call register<name>Types() once
#   before creating participants instead.
#
# Requires fastddsgen 2.x (its output names: <name>.cxx, <name>PubSubTypes.cxx,
# <name>TypeObject.cxx). fastddsgen does not create the output directory.

find_program(FASTDDSGEN_EXECUTABLE NAMES fastddsgen
    DOC "eProsima Fast DDS-Gen (IDL to C++ code generator)")
if(NOT FASTDDSGEN_EXECUTABLE)
    message(FATAL_ERROR "fastddsgen not found (Debian package: fastddsgen)")
endif()

set(MRLC_STRIP_TYPEOBJECT_SCRIPT "${CMAKE_CURRENT_LIST_DIR}/strip_typeobject_registration.cmake")

function(mrlc_add_idl_library target)
    cmake_parse_arguments(ARG "KEEP_CONSTRUCTOR_REGISTRATION" "INCLUDE_SUBDIR" "IDL_FILES" ${ARGN})
    if(NOT ARG_IDL_FILES)
        message(FATAL_ERROR "mrlc_add_idl_library(${target}): IDL_FILES is required")
    endif()
    if(NOT ARG_INCLUDE_SUBDIR)
        set(ARG_INCLUDE_SUBDIR ${target})
    endif()

    set(gen_root "${CMAKE_CURRENT_BINARY_DIR}/generated")
    set(gen_dir "${gen_root}/${ARG_INCLUDE_SUBDIR}")

    set(struct_sources)
    set(support_sources)
    set(all_headers)
    foreach(idl IN LISTS ARG_IDL_FILES)
        get_filename_component(idl_abs "${idl}" ABSOLUTE)
        get_filename_component(idl_dir "${idl_abs}" DIRECTORY)
        get_filename_component(name "${idl_abs}" NAME_WE)

        set(sources
            "${gen_dir}/${name}.cxx"
            "${gen_dir}/${name}PubSubTypes.cxx"
            "${gen_dir}/${name}TypeObject.cxx")
        set(headers
            "${gen_dir}/${name}.h"
            "${gen_dir}/${name}PubSubTypes.h"
            "${gen_dir}/${name}TypeObject.h")

        set(post_process)
        if(NOT ARG_KEEP_CONSTRUCTOR_REGISTRATION)
            set(post_process
                COMMAND "${CMAKE_COMMAND}" "-DFILE=${gen_dir}/${name}.cxx"
                        "-DFUNCTION=register${name}Types" -P "${MRLC_STRIP_TYPEOBJECT_SCRIPT}")
        endif()

        # fastddsgen writes the preprocessed IDL to <tmp>/<name>.idl.cc; with
        # the default tmp (/tmp) two builds of the same IDL at once collide.
        set(tmp_dir "${CMAKE_CURRENT_BINARY_DIR}/fastddsgen_tmp/${name}")

        add_custom_command(
            OUTPUT ${sources} ${headers}
            COMMAND "${CMAKE_COMMAND}" -E make_directory "${gen_dir}" "${tmp_dir}"
            COMMAND "${FASTDDSGEN_EXECUTABLE}" -typeobject -replace
                    -I "${idl_dir}" -t "${tmp_dir}" -d "${gen_dir}" "${idl_abs}"
            ${post_process}
            DEPENDS "${idl_abs}" "${MRLC_STRIP_TYPEOBJECT_SCRIPT}"
            WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}"
            COMMENT "fastddsgen: generating type support for ${name}.idl"
            VERBATIM)

        list(GET sources 0 struct_source)
        list(APPEND struct_sources "${struct_source}")
        list(REMOVE_AT sources 0)
        list(APPEND support_sources ${sources})
        list(APPEND all_headers ${headers})
    endforeach()

    # <target>_types: the structs alone (<name>.cxx), for code that fills samples without DDS (the trace
    # chunks and their unit tests build without compiling the TopicDataTypes and TypeObjects). <target>: all.
    add_library(${target}_types STATIC ${struct_sources} ${all_headers})
    target_include_directories(${target}_types SYSTEM PUBLIC "${gen_root}")
    target_link_libraries(${target}_types PUBLIC fastcdr)
    add_library(${target} STATIC ${support_sources})
    target_link_libraries(${target} PUBLIC ${target}_types fastrtps fastcdr)
    foreach(library ${target}_types ${target})
        # The generated headers include each other with "name.h".
        target_include_directories(${library} PRIVATE "${gen_dir}")
        target_compile_features(${library} PUBLIC cxx_std_17)
        # Relaxed warnings for generated code only.
        target_compile_options(${library} PRIVATE -w)
        set_target_properties(${library} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    endforeach()
endfunction()
