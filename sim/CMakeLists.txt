# sim: plant models behind the HAL seams.
add_library(dentibot_sim STATIC
  src/arm_plant.cpp
  src/patient_motion.cpp
  src/string_pot_adc.cpp
  src/plant.cpp
  src/sim_can.cpp
  src/ati_board.cpp
  src/canal_model.cpp
  src/file_contact.cpp
  src/file_cutting.cpp
  src/file_size.cpp
  src/sim_message_link.cpp
  src/meca500_text.cpp
  src/meca500_emulator.cpp
  src/sim_operators.cpp
  src/cia402_drive_emulator.cpp
  # The wire-level bench's transports (dentibot-plant): the plant's side of
  # the robot's real interfaces, on sockets, files and FIFOs.
  src/wire/robot_control_port.cpp
  src/wire/virtual_can_server.cpp
  src/wire/iio_tree.cpp
  src/wire/foot_switch_fifo.cpp
)
add_library(dentibot::sim ALIAS dentibot_sim)
target_include_directories(dentibot_sim PUBLIC include)
target_link_libraries(dentibot_sim PUBLIC dentibot::fsm dentibot::control dentibot::hal)
dentibot_product_target(dentibot_sim)

# The simulated micro-CT scanner (the preoperative pipeline's input, and the
# simulator's scan of a canal before and after shaping): host programs only,
# never the loop.
find_package(PNG REQUIRED)
add_library(dentibot_sim_ct STATIC src/micro_ct.cpp)
add_library(dentibot::sim_ct ALIAS dentibot_sim_ct)
target_include_directories(dentibot_sim_ct PUBLIC include)
target_link_libraries(dentibot_sim_ct PUBLIC dentibot::control PRIVATE PNG::PNG)
dentibot_host_target(dentibot_sim_ct)
