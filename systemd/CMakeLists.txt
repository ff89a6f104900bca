# Installs the systemd unit, tmpfiles/sysusers snippets and example configuration; CPack .deb.
install(FILES vcalibd@.service DESTINATION lib/systemd/system OPTIONAL)
install(FILES vcalib.sysusers.conf DESTINATION lib/sysusers.d RENAME vcalib.conf OPTIONAL)
install(FILES vcalib.tmpfiles.conf DESTINATION lib/tmpfiles.d RENAME vcalib.conf OPTIONAL)
file(GLOB _examples CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/examples/*)
install(FILES ${_examples} DESTINATION ${CMAKE_INSTALL_DATADIR}/vcalib/examples)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME vcalib)
set(CPACK_PACKAGE_CONTACT "vcalib maintainers <vcalib@localhost>")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
include(CPack)
