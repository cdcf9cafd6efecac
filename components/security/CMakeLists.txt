# DDS Security documents of a deployment (governance, per-enclave permissions) from the role table
# (mrlc/dds/roles.h, header-only: no Fast DDS here), and mrlc_keys, which writes them for deploy/keys.
add_library(mrlc_security_documents STATIC src/documents.cc)
target_include_directories(mrlc_security_documents
  PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include"
  PRIVATE "${PROJECT_SOURCE_DIR}/components/dds/include")
target_link_libraries(mrlc_security_documents PRIVATE mrlc_warnings)

add_executable(mrlc_keys src/keys_main.cc)
target_include_directories(mrlc_keys PRIVATE "${PROJECT_SOURCE_DIR}/components/dds/include")
# mrlc_launcher: --deployment reads the roles with mrlc_launch's own loader and validation.
target_link_libraries(mrlc_keys PRIVATE mrlc_security_documents mrlc_launcher CLI11::CLI11 mrlc_warnings)
