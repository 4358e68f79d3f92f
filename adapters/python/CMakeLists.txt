# The Python package ssm_kernel (REQ-CLI-013): ctypes over libssm_kernel.so and
# libssm_cell.so, installed as component python next to the libraries:
#   PREFIX/LIBDIR/python3/dist-packages/ssm_kernel  (PYTHONPATH=PREFIX/LIBDIR/python3/dist-packages)
# It finds the libraries relative to itself, so the installed tree may move.
include(GNUInstallDirs)
set(SSM_PY_DEST ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages)
file(RELATIVE_PATH SSM_PY_TO_LIBDIR /p/${SSM_PY_DEST}/ssm_kernel /p/${CMAKE_INSTALL_LIBDIR})
configure_file(ssm_kernel/_location.py.in ${CMAKE_CURRENT_BINARY_DIR}/_location.py @ONLY)
install(FILES ssm_kernel/__init__.py ssm_kernel/_structs.py ${CMAKE_CURRENT_BINARY_DIR}/_location.py
  DESTINATION ${SSM_PY_DEST}/ssm_kernel COMPONENT python)
