# drivers: protocol codecs and Linux transports of the real devices.
add_library(dentibot_drivers STATIC
  src/string_pot_driver.cpp
  src/ati_netcan_codec.cpp
  src/ati_netcan_driver.cpp
  src/meca500_protocol.cpp
  src/meca500_driver.cpp
  src/tcp_message_channel.cpp
  src/can_error_frame.cpp
  src/socketcan_bus.cpp
  src/cia402_codec.cpp
  src/cia402_handpiece.cpp
  src/iio_adc.cpp
  src/evdev_input.cpp
  src/string_pot_calibration.cpp
  src/candump_log.cpp
  src/udp_sender.cpp
)
add_library(dentibot::drivers ALIAS dentibot_drivers)
target_include_directories(dentibot_drivers PUBLIC include)
target_link_libraries(dentibot_drivers PUBLIC dentibot::hal)
dentibot_product_target(dentibot_drivers)
