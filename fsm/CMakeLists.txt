# fsm: the procedure state machine and the safety supervisor (pure, like control/).
