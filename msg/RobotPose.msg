# Where a CoBot is in the building graph, published by its behaviours node (from the
# base's pose: the nearest place).
time stamp
string robot
string place      # nearest place (office, elevator area) in the building graph
int32 floor
float64 x         # metres, on the floor plan
float64 y
bool moving
