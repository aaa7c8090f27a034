# A CoBot's bookings, published (latched) by its behaviours node whenever they change.
time stamp
string robot
bool available          # no booking current or still to come
string[] task_ids       # the scheduler's bookings, by start time
string[] task_kinds     # goto | escort | tour, one per task id
string[] task_places
