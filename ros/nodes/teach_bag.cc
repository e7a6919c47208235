// robohop_teach_bag: the simulator's teach run of a seed written as a ROS 1
// bag of sensor_msgs/Image (bgr8), one message per teach pose, stamped
// --start + i * --dt seconds: a recorded drive for `robohop map --bag`
// (used by the tests and ros/scripts/ros_closed_loop.py).
//   robohop_teach_bag --seed 1 -o teach1.bag [--topic /camera/image] [--dt 0.2] [--start 1000]
#include <cstdio>
#include <cstdlib>
#include <string>

#include <rosbag/bag.h>
#include <sensor_msgs/Image.h>

#include "bridge/sim_bridge.h"
#include "nodes/node_common.h"

int main(int argc, char** argv) {
  std::string out, topic = "/camera/image";
  long seed = 1;
  double dt = 0.2, start = 1000;
  auto usage = [&](const char* why) {
    std::fprintf(stderr, "robohop_teach_bag: %s\nusage: robohop_teach_bag --seed S -o FILE.bag [--topic T] [--dt S] [--start S]\n", why);
    return 2;
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return usage(("missing value after " + a).c_str());
    const std::string v = argv[++i];
    char* end = nullptr;
    if (a == "--seed") seed = std::strtol(v.c_str(), &end, 10);
    else if (a == "-o" || a == "--output") out = v;
    else if (a == "--topic") topic = v;
    else if (a == "--dt") dt = std::strtod(v.c_str(), &end);
    else if (a == "--start") start = std::strtod(v.c_str(), &end);
    else return usage(("unknown option " + a).c_str());
    if (end != nullptr && *end != '\0') return usage(("not a number: " + a + " " + v).c_str());
  }
  if (out.empty()) return usage("-o FILE.bag is required");
  if (seed < 0 || seed > 0xffffffffL) return usage("--seed must be in [0, 2^32)");
  if (!(dt > 0) || !(start > 0)) return usage("--dt and --start must be > 0");
  try {
    robohop::ros_bridge::SimBridgeOptions o;
    o.options["seed"] = static_cast<double>(seed);
    robohop::ros_bridge::SimBridge sim(o);
    rosbag::Bag bag(out, rosbag::bagmode::Write);
    const auto& poses = sim.teach_poses();
    for (std::size_t i = 0; i < poses.size(); ++i) {
      sim.Reset(poses[i]);
      const cv::Mat& bgr = sim.Render();
      sensor_msgs::Image img =
          robohop::ros_nodes::BgrImageMsg(bgr, ros::Time(start + dt * static_cast<double>(i)), "camera");
      img.header.seq = static_cast<std::uint32_t>(i);
      bag.write(topic, img.header.stamp, img);
    }
    bag.close();
    std::printf("%s: %zu images on %s (seed %ld)\n", out.c_str(), poses.size(), topic.c_str(), seed);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "robohop_teach_bag: %s: %s\n", out.c_str(), e.what());
    return 1;
  }
  return 0;
}
