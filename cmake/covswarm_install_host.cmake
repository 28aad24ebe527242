# The host build's part of `cmake --install BUILD --prefix P` (included from
# the top CMakeLists.txt after the programs), beside the cores' package
# (cmake/covswarm_install.cmake):
#
#   P/bin/covsim, covtrain, covagent, covrun, covbridge, covlog, covce
#                                the programs (and covpil-m4.elf, covrun
#                                --pil's firmware, where the build made it)
#   P/lib/libcovswarm_c.so       the C API the Python package covswarm loads
#   P/lib/liblcm.so.1            the patched LCM the programs link
#   P/share/covswarm/python/cov/ the generated LCM Python types (covtools)
#
# The installed programs and libcovswarm_c.so find liblcm.so.1 through
# their run path, relative to their own place ($ORIGIN/../lib, $ORIGIN), so
# the prefix works wherever it is installed or moved to. The binaries are
# copied as built and only the installed copies' run path is rewritten
# (cov_install_runpath.cmake): the build tree's binaries stay exactly as
# they are (an install(TARGETS) rule would pad their run path with an empty
# entry, the working directory, for CMake's own rewriting). The Python
# package (pip install tools/) finds the prefix as $COV_PREFIX
# (tools/README.md).
set(COV_PROGRAMS covsim covtrain covagent covrun covbridge covlog covce)
file(RELATIVE_PATH cov_bin_to_lib /cov/${CMAKE_INSTALL_BINDIR} /cov/${CMAKE_INSTALL_LIBDIR})
set(cov_runpath_files)
foreach(p ${COV_PROGRAMS})
  install(PROGRAMS $<TARGET_FILE:${p}> DESTINATION ${CMAKE_INSTALL_BINDIR})
  list(APPEND cov_runpath_files "${CMAKE_INSTALL_BINDIR}/${p}=${cov_bin_to_lib}")
endforeach()
if(DEFINED COV_PIL_FIRMWARE AND TARGET covpil_firmware)
  install(FILES ${COV_PIL_FIRMWARE} DESTINATION ${CMAKE_INSTALL_BINDIR} OPTIONAL)
endif()

# the patched LCM under its soname (the prefix's liblcm.so.1 is a link)
file(REAL_PATH "${COV_LCM_PREFIX}/lib/liblcm.so.1" cov_lcm_real)
install(FILES ${cov_lcm_real} DESTINATION ${CMAKE_INSTALL_LIBDIR} RENAME liblcm.so.1)

if(TARGET covswarm_c)
  install(FILES $<TARGET_FILE:covswarm_c> DESTINATION ${CMAKE_INSTALL_LIBDIR})
  list(APPEND cov_runpath_files "${CMAKE_INSTALL_LIBDIR}/$<TARGET_FILE_NAME:covswarm_c>=.")
endif()
install(DIRECTORY ${CMAKE_BINARY_DIR}/python/cov DESTINATION ${CMAKE_INSTALL_DATADIR}/covswarm/python
        FILES_MATCHING PATTERN "*.py")

install(CODE "set(COV_RUNPATH_FILES \"${cov_runpath_files}\")
include(\"${CMAKE_CURRENT_LIST_DIR}/cov_install_runpath.cmake\")")
