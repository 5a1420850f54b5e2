// The governance and permissions documents of a secured swarm (docs/security.md). Per topic
// and partition: robosync's state and status topics are shared by every robot, so each robot's
// writers live in a partition of its own (transport::robot_partition) and only its permissions
// grant publishing there.
#include "robosync/swarm/security.hpp"

#include "robosync/transport/ros2.hpp"
#include "robosync/transport/topics.hpp"

namespace robosync::swarm {

namespace {

using namespace transport::topics;  // NOLINT: the topic names

/// Every domain: `--domain` may move a swarm to another one, and a domain is no security boundary.
/// 230, not robosync's 232: Cyclone's governance parser refuses a larger domain id.
constexpr const char* kDomains = "<domains><id_range><min>0</min><max>230</max></id_range></domains>";

/// One <publish> or <subscribe> criterion; no partitions: the default partition only.
std::string criterion(const char* kind, const std::vector<std::string>& topics, const std::vector<std::string>& partitions) {
  std::string x = std::string("        <") + kind + ">\n          <topics>";
  for (const auto& t : topics) x += "<topic>" + t + "</topic>";
  x += "</topics>\n";
  if (!partitions.empty()) {
    x += "          <partitions>";
    for (const auto& p : partitions) x += "<partition>" + p + "</partition>";
    x += "</partitions>\n";
  }
  return x + "        </" + kind + ">\n";
}

std::string ros2_dds_topic(const std::string& ros_topic) { return transport::ros2::dds_topic(ros_topic); }

}  // namespace

std::vector<std::string> security_participants(const SwarmSpec& spec) {
  std::vector<std::string> out;
  for (const auto& r : spec.robots) out.push_back(r.id);
  out.emplace_back(kCoordinatorParticipant);
  out.emplace_back(kRos2Participant);
  return out;
}

std::string security_subject(const SwarmSpec& spec, const std::string& participant) {
  return "CN=" + participant + ",OU=" + spec.name + ",O=robosync";
}

std::string security_subject_openssl(const SwarmSpec& spec, const std::string& participant) {
  return "/O=robosync/OU=" + spec.name + "/CN=" + participant;
}

transport::DdsSecurity security_files(const std::filesystem::path& dir, const std::string& participant) {
  const std::filesystem::path d = std::filesystem::absolute(dir) / participant;
  transport::DdsSecurity s;
  s.identity_ca = (d / "identity_ca.cert.pem").string();
  s.certificate = (d / "cert.pem").string();
  s.private_key = (d / "key.pem").string();
  s.permissions_ca = (d / "permissions_ca.cert.pem").string();
  s.governance = (d / "governance.p7s").string();
  s.permissions = (d / "permissions.p7s").string();
  return s;
}

transport::DdsSecurity security_files(const SwarmSpec& spec, const std::string& participant) {
  transport::DdsSecurity s = security_files(spec.dds.security_dir, participant);
  s.must_stay_valid_s = spec.runtime.start_delay_s + spec.duration_s;
  return s;
}

std::filesystem::path security_ca_certificate(const std::filesystem::path& dir) { return dir / "ca" / "ca.cert.pem"; }
std::filesystem::path security_ca_key(const std::filesystem::path& dir) { return dir / "ca" / "ca.key.pem"; }

std::string governance_xml(SecurityProtection protection) {
  const bool all = protection == SecurityProtection::All;
  std::string x =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
      "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd\">\n"
      "  <domain_access_rules>\n"
      "    <domain_rule>\n"
      "      ";
  x += kDomains;
  x += "\n"
       "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
       "      <enable_join_access_control>true</enable_join_access_control>\n"
       "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
       "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n";
  x += std::string("      <rtps_protection_kind>") + (all ? "SIGN" : "NONE") + "</rtps_protection_kind>\n";
  x += "      <topic_access_rules>\n"
       "        <topic_rule>\n"
       "          <topic_expression>*</topic_expression>\n"
       "          <enable_discovery_protection>true</enable_discovery_protection>\n"
       "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
       "          <enable_read_access_control>true</enable_read_access_control>\n"
       "          <enable_write_access_control>true</enable_write_access_control>\n";
  x += std::string("          <metadata_protection_kind>") + (all ? "ENCRYPT" : "NONE") + "</metadata_protection_kind>\n";
  x += "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
       "        </topic_rule>\n"
       "      </topic_access_rules>\n"
       "    </domain_rule>\n"
       "  </domain_access_rules>\n"
       "</dds>\n";
  return x;
}

std::string permissions_xml(const SwarmSpec& spec, const std::string& participant, const std::string& not_before,
                            const std::string& not_after) {
  const std::string swarm = spec.name;
  std::vector<std::string> all_robots;
  for (const auto& r : spec.robots) all_robots.push_back(transport::robot_partition(swarm, r.id));
  std::string rules;
  if (participant == kCoordinatorParticipant) {
    rules += criterion("publish", {kDesired, kCommand, kClockProbe}, {swarm});
    rules += criterion("subscribe", {kStatus, kClockAnswer}, all_robots);
    rules += criterion("subscribe", {ros2_dds_topic(transport::ros2::desired_trajectory_topic(swarm))}, {});
    rules += criterion("publish", {transport::ros2::kDiscoveryInfoTopic}, {});  // its ROS 2 node in the graph
  } else if (participant == kRos2Participant) {
    std::vector<std::string> mirrors;
    for (const auto& r : spec.robots) {
      mirrors.push_back(ros2_dds_topic(transport::ros2::joint_states_topic(swarm, r.id)));
      mirrors.push_back(ros2_dds_topic(transport::ros2::robot_description_topic(swarm, r.id)));
    }
    mirrors.push_back(ros2_dds_topic(transport::ros2::kTfTopic));
    mirrors.push_back(ros2_dds_topic(transport::ros2::kTfStaticTopic));
    rules += criterion("subscribe", mirrors, {});
    rules += criterion("publish", {ros2_dds_topic(transport::ros2::desired_trajectory_topic(swarm))}, {});
    // What a ROS 2 node needs besides: the graph topic, rosout, its parameter services.
    rules += criterion("publish", {"ros_discovery_info", "rt/rosout", "rq/*", "rr/*"}, {});
    rules += criterion("subscribe", {"ros_discovery_info", "rt/rosout", "rq/*", "rr/*", "rt/parameter_events"}, {});
    rules += criterion("publish", {"rt/parameter_events"}, {});
  } else {
    const int me = spec.index_of(participant);
    if (me < 0) throw std::invalid_argument("no robot or participant '" + participant + "' in swarm '" + swarm + "'");
    std::vector<std::string> others;
    for (const auto& r : spec.robots) {
      if (r.id != participant) others.push_back(transport::robot_partition(swarm, r.id));
    }
    rules += criterion("publish", {kState, kStatus, kClockAnswer}, {transport::robot_partition(swarm, participant)});
    if (!others.empty()) rules += criterion("subscribe", {kState}, others);
    rules += criterion("subscribe", {kDesired, kCommand, kClockProbe}, {swarm});
    // Its ROS 2 mirror: the joint state, the URDF and the frames, as robot_state_publisher would.
    rules += criterion("publish",
                       {ros2_dds_topic(transport::ros2::joint_states_topic(swarm, participant)),
                        ros2_dds_topic(transport::ros2::robot_description_topic(swarm, participant)),
                        ros2_dds_topic(transport::ros2::kTfTopic), ros2_dds_topic(transport::ros2::kTfStaticTopic)},
                       {});
    rules += criterion("publish", {transport::ros2::kDiscoveryInfoTopic}, {});  // its mirror's node in the graph
  }
  std::string x =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
      "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd\">\n"
      "  <permissions>\n";
  x += "    <grant name=\"" + swarm + "." + participant + "\">\n";
  x += "      <subject_name>" + security_subject(spec, participant) + "</subject_name>\n";
  x += "      <validity><not_before>" + not_before + "</not_before><not_after>" + not_after + "</not_after></validity>\n";
  x += "      <allow_rule>\n        ";
  x += kDomains;
  x += "\n" + rules;
  x += "      </allow_rule>\n"
       "      <default>DENY</default>\n"
       "    </grant>\n"
       "  </permissions>\n"
       "</dds>\n";
  return x;
}

}  // namespace robosync::swarm
