# The drone protocol core: portable (no malloc, no stdio, no globals, no OS
# headers): the drone's side of the protocol (dronecore.c), the messages'
# wire format (msgs.c), the serial link's framing (frame.c) and its delta
# frames (delta.c), and the firmware's boot message (pilboot.c). covagent (host/node/dronenode.c) and
# the PIL firmware (port/pil/) both run it.
add_library(cov_proto STATIC core/dronecore.c core/msgs.c core/frame.c core/delta.c
            core/pilboot.c)
target_include_directories(cov_proto PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                    $<INSTALL_INTERFACE:include>)
target_link_libraries(cov_proto PUBLIC cov_agent cov_common)
