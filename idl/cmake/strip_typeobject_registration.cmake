# strip_typeobject_registration.cmake -- run with cmake -P (see fastddsgen.cmake)
#
#   cmake -DFILE=<gen>/<name>.cxx -DFUNCTION=register<name>Types -P this_file
#
# fastddsgen 2.3.0 -typeobject makes the default constructor of every generated
# struct call register<name>Types(), which re-registers every TypeObject of the
# IDL file in the process-wide TypeObjectFactory. Measured on this machine:
# ~29 us per `mrlc::JointState s;`. Worse, TypeObjectFactory::add_type_identifier
# writes its maps partly outside its mutex, while every participant's discovery
# thread builds DynamicTypes from received TypeObjects in the same factory:
# constructing a sample while a remote endpoint is being discovered crashed
# (SIGSEGV in TypeIdentifier::_d(), 2 of 30 runs of the late-joiner test).
#
# This script removes that call from the constructors. The application calls
# register<name>Types() once, before creating any DomainParticipant
# (mrlc::dds::ParticipantOptions::type_object_registrars does it).
if(NOT FILE OR NOT FUNCTION)
    message(FATAL_ERROR "usage: cmake -DFILE=... -DFUNCTION=... -P ${CMAKE_CURRENT_LIST_FILE}")
endif()

file(READ "${FILE}" content)
set(pattern "    // Just to register all known types\n    ${FUNCTION}();\n")
set(replacement "    // ${FUNCTION}() call removed at build time (cmake/strip_typeobject_registration.cmake).\n")
string(REPLACE "${pattern}" "${replacement}" content "${content}")

# Any call left means the generator template changed: fail loudly.
string(FIND "${content}" "${FUNCTION}();" leftover)
if(NOT leftover EQUAL -1)
    message(FATAL_ERROR "${FILE}: unexpected ${FUNCTION}() call left; fastddsgen template changed?")
endif()
file(WRITE "${FILE}" "${content}")
