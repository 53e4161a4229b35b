# A batch of responder messages (thesis 5.2.2) from one hop sender (a robot's client or a
# responder) to one hop receiver. Frames produced in one callback travel together.
string sender
ProtocolMessage[] messages
