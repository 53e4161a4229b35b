// coordinator_bench: ROS measurement of the responder on loopback (scripts/bench_protocol.sh).
// Mode "bench": clients master1 and slave1 in this process, the coordinator in its own; the
// same Position payload also goes over a plain topic through a relay process, so both paths
// cross two process hops. Writes a flat JSON file (param ~out).
// Mode "relay": republishes raw_in on raw_out.
#include <ros/ros.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <mutex>
#include <thread>

#include "coop_mapping/ros/coordinator_client.h"

namespace p = coop_mapping::protocol;
using Clock = std::chrono::steady_clock;

namespace {
double ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

bool waitFor(const std::function<bool()>& pred, double seconds) {
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (ros::ok() && Clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::microseconds(50));
  }
  return pred();
}

double median(std::vector<double> v) {
  if (v.empty()) return -1;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

coop_mapping::Position payload(int i) {
  coop_mapping::Position pos;
  pos.header.frame_id = "map";
  pos.pose.x = i;
  pos.pose.y = 0.5;
  pos.pose.theta = 0.1;
  return pos;
}

/// Windowed throughput: keeps `window` messages outstanding; returns messages per second.
double throughput(int n, int window, const std::function<void(int)>& send,
                  const std::atomic<int>& received) {
  const int start = received.load();
  const auto t0 = Clock::now();
  int sent = 0;
  while (ros::ok() && received.load() - start < n) {
    const int outstanding = sent - (received.load() - start);
    if (sent < n && outstanding < window) {
      const int k = std::min(window - outstanding, n - sent);
      for (int i = 0; i < k; ++i) send(sent++);
    } else {
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
    if (ms(Clock::now() - t0) > 60000) break;
  }
  const double s = ms(Clock::now() - t0) / 1000.0;
  return (received.load() - start) / s;
}

/// One message at a time; returns the median round latency (send -> receive) in ms.
double latency(int n, const std::function<void(int)>& send, const std::atomic<int>& received) {
  std::vector<double> v;
  for (int i = 0; i < n && ros::ok(); ++i) {
    const int before = received.load();
    const auto t0 = Clock::now();
    send(i);
    if (!waitFor([&] { return received.load() > before; }, 5.0)) break;
    v.push_back(ms(Clock::now() - t0));
  }
  return median(v);
}
}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "coordinator_bench");
  ros::NodeHandle nh, pnh("~");
  const std::string mode = pnh.param<std::string>("mode", "bench");
  if (mode == "relay") {
    ros::Publisher out = nh.advertise<coop_mapping::Position>("raw_out", 10000);
    ros::Subscriber in = nh.subscribe<coop_mapping::Position>(
        "raw_in", 10000, [&](const coop_mapping::Position::ConstPtr& m) { out.publish(*m); },
        ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
    ros::spin();
    return 0;
  }
  const std::string out_path = pnh.param<std::string>("out", "bench_protocol.json");
  const int n = pnh.param("messages", 20000);
  const int window = pnh.param("window", 500);
  ros::AsyncSpinner spinner(2);
  spinner.start();

  coop_mapping::CoordinatorClient master(nh, "master1", "/team1");
  coop_mapping::CoordinatorClient slave(nh, "slave1", "/team1");
  std::atomic<int> got_pos{0}, got_raw{0}, got_scan{0}, failures{0};
  slave.onPosition(
      [&](const std::string&, p::PositionId, const coop_mapping::Position&) { ++got_pos; });
  master.onScan([&](const std::string&, const coop_mapping::ScanResult&) { ++got_scan; });
  master.onDeliveryFailed([&](const std::string&, uint64_t, const std::string& why) {
    ++failures;
    ROS_WARN_THROTTLE(1.0, "bench: delivery failed: %s", why.c_str());
  });
  slave.onDeliveryFailed([&](const std::string&, uint64_t, const std::string& why) {
    ++failures;
    ROS_WARN_THROTTLE(1.0, "bench: delivery failed: %s", why.c_str());
  });
  ros::Publisher raw_pub = nh.advertise<coop_mapping::Position>("raw_in", 10000);
  ros::Subscriber raw_sub = nh.subscribe<coop_mapping::Position>(
      "raw_out", 10000, [&](const coop_mapping::Position::ConstPtr&) { ++got_raw; },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());

  if (!waitFor([&] { return master.isUp("slave1") && master.isUp("master1"); }, 30.0) ||
      !waitFor([&] { return raw_pub.getNumSubscribers() > 0 && raw_sub.getNumPublishers() > 0; },
               30.0)) {
    ROS_FATAL("bench: coordinator or relay not reachable");
    return 1;
  }
  auto send_pos = [&](int i) {
    std::string err;
    if (!master.sendPosition("slave1", p::PositionId::ACTUAL, payload(i), &err)) {
      ROS_ERROR_THROTTLE(1.0, "bench: send refused: %s", err.c_str());
    }
  };
  auto send_raw = [&](int i) { raw_pub.publish(payload(i)); };
  // Warm up both paths (connections, allocations).
  throughput(2000, window, send_pos, got_pos);
  throughput(2000, window, send_raw, got_raw);
  const double coord_rate = throughput(n, window, send_pos, got_pos);
  const double raw_rate = throughput(n, window, send_raw, got_raw);
  const double coord_p50 = latency(2000, send_pos, got_pos);
  const double raw_p50 = latency(2000, send_raw, got_raw);

  // One 48,000-point range image slave1 -> master1, end to end.
  coop_mapping::ScanResult scan;
  scan.slave = "slave1";
  scan.scan_pose.orientation.w = 1.0;
  sensor_msgs::PointCloud2Modifier mod(scan.cloud);
  mod.setPointCloud2Fields(
      4, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1, sensor_msgs::PointField::FLOAT32, "z", 1,
      sensor_msgs::PointField::FLOAT32, "intensity", 1, sensor_msgs::PointField::FLOAT32);
  mod.resize(48000);
  {
    sensor_msgs::PointCloud2Iterator<float> x(scan.cloud, "x");
    for (int i = 0; i < 48000; ++i, ++x) *x = static_cast<float>(i) * 1e-3f;
  }
  std::vector<double> cloud_ms;
  for (int k = 0; k < 11 && ros::ok(); ++k) {
    const int before = got_scan.load();
    const auto t0 = Clock::now();
    std::string err;
    if (!slave.sendScan("master1", scan, &err)) {
      ROS_ERROR("bench: scan refused: %s", err.c_str());
      break;
    }
    const double call_ms = ms(Clock::now() - t0);
    if (!waitFor([&] { return got_scan.load() > before; }, 10.0)) break;
    if (k > 0) cloud_ms.push_back(ms(Clock::now() - t0));  // first one warms up
    ROS_DEBUG("bench: cloud %d: sendScan %.2f ms, end to end %.2f ms", k, call_ms,
              ms(Clock::now() - t0));
  }
  const double cloud = median(cloud_ms);
  spinner.stop();

  std::ofstream f(out_path);
  f << "{\n"
    << "  \"coordinator_pos_msgs_per_s\": " << coord_rate << ",\n"
    << "  \"coordinator_p50_latency_ms\": " << coord_p50 << ",\n"
    << "  \"raw_topic_msgs_per_s\": " << raw_rate << ",\n"
    << "  \"raw_topic_p50_latency_ms\": " << raw_p50 << ",\n"
    << "  \"coordinator_over_raw_ratio\": " << (raw_rate > 0 ? coord_rate / raw_rate : 0) << ",\n"
    << "  \"coordinator_cloud48k_ms\": " << cloud << ",\n"
    << "  \"coordinator_bench_failures\": " << failures.load() << "\n"
    << "}\n";
  ROS_INFO(
      "bench: coordinator %.0f msg/s (raw topic %.0f), p50 %.3f ms (raw %.3f), cloud48k %.2f ms, "
      "failures %d",
      coord_rate, raw_rate, coord_p50, raw_p50, cloud, failures.load());
  return f.good() && coord_rate > 0 && cloud > 0 && failures.load() == 0 ? 0 : 1;
}
