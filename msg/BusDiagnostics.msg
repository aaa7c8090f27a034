# The team-bus counters of a robot's MRTM, published once a second on mrtm/diagnostics.
time stamp
string robot
int64 messages_sent
int64 bytes_sent
int64 messages_received
int64 bytes_received
string[] drop_reasons    # why messages were dropped (unsigned, bad_signature, replayed, ...)
int64[] drop_counts      # how many, one per reason
