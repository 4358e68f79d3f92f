# libssm_cell.so: the cell-file loader for C and Python callers (ssm/cell.h,
# REQ-CLI-012). Outside the certified boundary. It links the kernel's shared
# library (one kernel in a process that also loads libssm_kernel.so) and the
# configuration adapter statically (position-independent, see ../CMakeLists.txt);
# only the ssm_cell_* names are exported (hidden visibility, version script).
add_library(ssm_cell SHARED src/cell.cpp)
add_library(ssm::cell ALIAS ssm_cell)
target_include_directories(ssm_cell PUBLIC include)
# The kernel's shared library first: every ssm_* symbol the adapters use then
# resolves to it, and no member of the static kernel archive is linked in.
target_link_libraries(ssm_cell PUBLIC ssm::kernel_shared PRIVATE ssm::adapter_config)
set_target_properties(ssm_cell PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${SSM_SOVERSION}
  C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ssm_cell.map)
target_link_options(ssm_cell PRIVATE -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/ssm_cell.map)
ssm_adapter_warnings(ssm_cell)

include(GNUInstallDirs)
install(FILES include/ssm/cell.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ssm COMPONENT cell)
install(TARGETS ssm_cell LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT cell NAMELINK_COMPONENT cell)
set(_ssm_pcdir ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
file(RELATIVE_PATH SSM_PC_TO_PREFIX /p/${_ssm_pcdir} /p)
configure_file(ssm_cell.pc.in ${CMAKE_CURRENT_BINARY_DIR}/ssm_cell.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ssm_cell.pc DESTINATION ${_ssm_pcdir} COMPONENT cell)
