# The Debian package (deploy/package over this build tree, already built: no second build): lintian without
# errors, every expected file in it, and the installed programs run from a scratch root with neither the
# checkout nor the build tree visible (a mount namespace as root; exit 77 elsewhere). DDS domain 213.
add_test(NAME package.deb
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} 213)
set_tests_properties(package.deb PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
