#!/usr/bin/env bash
# The main job on its embedded default: installs what is missing, builds, then runs the DDS
# component on loopback for a few seconds:
#   sngnn2d_node (with models/sngnn2d.model)  <-- Scene --  scene_player (examples/scenes/demo.jsonl)
#        \-- CostMap --> costmap_viewer (PNG heat maps in out/demo/dds/, one latency line a map)
# then a simulated ROS 2 robot (examples/ros2_robot: map, TF, people_msgs/People only) drives
#   sngnn2d_node --ros2-namespace robot1 --ros2-inputs, whose maps follow the robot
#   (out/demo/ros2/, docs/ros2.md);
# and finally renders each example scene's cost map with the scene drawn on top into
# out/demo/scenes/ with `sngnn2d infer`, printing the per-map latency.
# Without a trained model in models/ it makes a seeded random one and says so loudly.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bash "$root/scripts/install-deps.sh"
export SNGNN2D_BUILD_DIR="${SNGNN2D_BUILD_DIR:-$root/build}"
# Only what the demo runs (not the tests), in the tree and configuration scripts/test.sh uses.
bash "$root/scripts/build.sh" sngnn2d sngnn2d_node scene_player costmap_viewer ros2_robot
b="$SNGNN2D_BUILD_DIR"
model="$root/models/sngnn2d.model"
if [ ! -f "$model" ]; then
  echo "demo: no trained model in models/; using an UNTRAINED seeded random model"
  model="$b/untrained-demo.model"
  "$b/tools/sngnn2d" init-model --seed 1 --out "$model"
fi
out="$root/out/demo"
mkdir -p "$out/dds" "$out/scenes"
scenes="$root/examples/scenes/demo.jsonl"
count=$(grep -c . "$scenes")
domain="${SNGNN2D_DEMO_DOMAIN:-57}"
profile=sngnn2d_participant_localhost  # keeps every packet on 127.0.0.1
cfg="$out/node.yaml"
echo "qos: {participant: $profile}" > "$cfg"

if [ -x "$b/component/sngnn2d_node" ]; then
  fastdds shm clean > /dev/null 2>&1 || true
  echo "== DDS loop on domain $domain (loopback only)"
  "$b/component/sngnn2d_node" --model "$model" --config "$cfg" --domain "$domain" &
  node=$!
  trap 'kill $node 2>/dev/null || true' EXIT
  "$b/examples/costmap_viewer" --domain "$domain" --profile "$profile" --out "$out/dds" \
    --count "$count" &
  viewer=$!
  # The player waits for the node's reader; give the viewer's reader the same chance to be
  # discovered by the node's writer, or the first map has nobody to go to.
  sleep 2
  "$b/examples/scene_player" --scenes "$scenes" --domain "$domain" --profile "$profile" \
    --rate 2 --robot-id robot1 --wait 10
  # The viewer stops by itself after $count maps; do not wait forever if one is lost.
  for _ in $(seq 1 100); do kill -0 $viewer 2>/dev/null || break; sleep 0.1; done
  kill $viewer 2>/dev/null || true
  kill -INT $node 2>/dev/null || true
  wait $node 2>/dev/null || true
  trap - EXIT
fi

if [ -x "$b/component/sngnn2d_node" ] && [ -x "$b/examples/ros2_robot" ]; then
  mkdir -p "$out/ros2"
  fastdds shm clean > /dev/null 2>&1 || true
  echo "== a simulated ROS 2 robot (map, TF, people) on domain $domain, node with --ros2-inputs"
  "$b/component/sngnn2d_node" --model "$model" --config "$cfg" --domain "$domain" \
    --ros2-namespace robot1 --ros2-inputs &
  node=$!
  trap 'kill $node 2>/dev/null || true' EXIT
  "$b/examples/costmap_viewer" --domain "$domain" --profile "$profile" --out "$out/ros2" \
    --ros2-namespace robot1 --count 30 &
  viewer=$!
  sleep 2
  "$b/examples/ros2_robot" --domain "$domain" --profile "$profile" --namespace robot1 \
    --duration 6
  for _ in $(seq 1 50); do kill -0 $viewer 2>/dev/null || break; sleep 0.1; done
  kill $viewer 2>/dev/null || true
  kill -INT $node 2>/dev/null || true
  wait $node 2>/dev/null || true
  trap - EXIT
fi

echo "== cost maps with the scenes drawn on top"
"$b/tools/sngnn2d" infer --model "$model" --scenes "$scenes" --out "$out/scenes" --format png
echo "demo: PNGs in $out/dds/ (as received over DDS), $out/ros2/ (the simulated ROS 2 robot's" \
  "maps) and $out/scenes/ (with the scene drawn)"
