add_test(NAME cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_tests.sh
                          ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
                          ${PROJECT_VERSION})
set_tests_properties(cli PROPERTIES LABELS integration TIMEOUT 300)

# The command-line reader in process (label unit).
cov_unit_test(test_cli SOURCES test_cli.c LIBS cov_files)

# Fields never seen: training on random fields, zero-shot evaluation on
# field files, the refusals, resume across the forgotten maps.
add_test(NAME zeroshot COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/zeroshot.sh
                               ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
set_tests_properties(zeroshot PROPERTIES LABELS integration TIMEOUT 300)
