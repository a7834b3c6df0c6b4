# hal: one small interface per device class, with its data types. No OS.
add_library(dentibot_hal STATIC src/hal_names.cpp)
add_library(dentibot::hal ALIAS dentibot_hal)
target_include_directories(dentibot_hal PUBLIC include)
dentibot_product_target(dentibot_hal)
