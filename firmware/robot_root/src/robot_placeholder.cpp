namespace dentibot::firmware::robot {}
