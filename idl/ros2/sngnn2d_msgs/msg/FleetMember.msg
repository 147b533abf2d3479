# A member of a fleet of nodes (sngnn2d_node --fleet NAME), docs/fleet.md. On the native topic
# sngnn2d/fleet it is keyed by node_name (ROS 2 messages carry no keys).
string<=31 node_name
string<=63 fleet                     # only members of the same fleet count
builtin_interfaces/Time started      # when the node started (wall clock)
float64 lease_s                      # [s] its liveliness lease
