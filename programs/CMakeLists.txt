# The programs a user runs, thin front ends over the libraries below them.
#   covsim    check a configuration; `covsim run` is the simulator node
#   covtrain  the in-process trainer
#   covagent  one drone's node
#   covrun    the launcher: simulator, drones and recorder on this host
#   covbridge a drone as firmware under QEMU, its UART bridged to LCM (covrun --pil)
#   covlog    the recorder of an LCM network into a log
#   covce     one stage game's correlated equilibrium (the agent's LP)
foreach(prog covsim covtrain covagent covbridge)
  add_executable(${prog} ${prog}.c)
  target_link_libraries(${prog} PRIVATE cov_node)
endforeach()
# covrun's rooms (programs/covrun/covrun.h)
add_executable(covrun covrun/main.c covrun/options.c covrun/runfiles.c covrun/launch.c
               covrun/pil.c covrun/supervisor.c covrun/summary.c covrun/journal.c)
target_link_libraries(covrun PRIVATE cov_node)
# covlog takes cov_node for the hot-path buses' URLs, covce cov_files for the
# command-line reader (cov/cli.h).
add_executable(covlog covlog.c)
target_link_libraries(covlog PRIVATE cov_node cov_files cov_lcm)
add_executable(covce covce.c covce_game.c)
target_link_libraries(covce PRIVATE cov_files cov_agent)
# covrun --pil's firmware, cross-built next to the programs (port/pil/).
include(${PROJECT_SOURCE_DIR}/port/pil/firmware.cmake)
