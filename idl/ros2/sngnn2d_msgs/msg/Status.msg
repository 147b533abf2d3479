# sngnn2d_node's counters since it started (wire type sngnn2d_msgs::msg::dds_::Status_).
std_msgs/Header header
string node_name
uint64 received                  # scenes taken from the readers
uint64 published                 # maps published
uint64 dropped_stale             # replaced by a newer scene of the same robot before inference
uint64 dropped_expired           # older than the expiry age when their turn came
uint64 rejected_invalid          # failed conversion or validation
string last_error                # text of the last rejection ("" if none)
string last_error_robot_id
uint32 robots                    # robots holding a queue slot now (at most max_robots)
uint32 incompatible_qos          # incompatible-QoS events on the node's readers and writers
uint32 matched_scene_writers
uint32 matched_map_readers
float64 latency_p50_us           # [us] scene reception to map publication
float64 latency_p90_us
float64 latency_p99_us
float64 latency_max_us
float64 inference_p50_us         # [us] engine time only
float64 inference_p99_us
uint64 write_failed              # answered scenes whose map a writer refused (not in published)
