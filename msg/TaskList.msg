Header header
string master
# centralized | distributed
string strategy
Task[] tasks
