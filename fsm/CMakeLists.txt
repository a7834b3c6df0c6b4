# fsm: the procedure state machine and the safety supervisor (pure, like control/).
add_library(dentibot_fsm STATIC
  src/procedure_state_machine.cpp
  src/safety_supervisor.cpp
)
add_library(dentibot::fsm ALIAS dentibot_fsm)
target_include_directories(dentibot_fsm PUBLIC include)
dentibot_product_target(dentibot_fsm)
