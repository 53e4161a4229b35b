# Published by the coordinator: liveness of every registered robot.
Header header
string coordinator
RobotLiveness[] robots
