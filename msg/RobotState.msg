# A CoBot's bookings, published (latched) by its behaviours node whenever they change or
# the task under way enters another phase.
time stamp
string robot
bool available          # no booking current or still to come
string[] task_ids       # the scheduler's bookings, by start time
string[] task_kinds     # goto | escort | tour, one per task id
string[] task_places
string active_task      # the task under way ('' when idle)
string active_kind      # its kind
string active_phase     # travelling | holding (a tour with its guide) | to_meeting | waiting | leading
