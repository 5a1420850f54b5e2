// The RIHS01 type hashes ROS 2 (Iron and later) announces for a type in its endpoints' USER_DATA
// QoS ("typehash=RIHS01_<hex>;"), computed as rosidl_generator_type_description does (REP 2011):
// SHA-256 of a canonical JSON of the type's description and of the types it references (sorted
// by name), field by field with rosidl's FieldType ids, default values left out.
#include <openssl/evp.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "robosync/transport/ros2.hpp"

namespace robosync::transport::ros2 {
namespace {

// type_description_interfaces/msg/FieldType: scalars, + 48 for a fixed array of them, + 144 for
// an unbounded sequence.
constexpr int kNested = 1;
constexpr int kUint8 = 3;
constexpr int kInt32 = 6;
constexpr int kUint32 = 7;
constexpr int kFloat64 = 11;
constexpr int kString = 17;
constexpr int kBoundedString = 21;
constexpr int kArray = 48;
constexpr int kUnboundedSequence = 144;

struct Field {
  const char* name;
  int type_id;
  const char* nested = "";
  int capacity = 0;         // of an array
  int string_capacity = 0;  // of a bounded string
};
struct Type {
  const char* name;
  std::vector<Field> fields;
};

/// The description of every type in idl/ros2/ (the same fields, in the same order; a change there
/// must be made here too: Ros2TypeHash.* checks against the hashes ROS 2 publishes).
const std::map<std::string, Type>& types() {
  static const std::map<std::string, Type> t = {
      {"builtin_interfaces/msg/Time", {"builtin_interfaces/msg/Time", {{"sec", kInt32}, {"nanosec", kUint32}}}},
      {"builtin_interfaces/msg/Duration", {"builtin_interfaces/msg/Duration", {{"sec", kInt32}, {"nanosec", kUint32}}}},
      {"std_msgs/msg/Header",
       {"std_msgs/msg/Header", {{"stamp", kNested, "builtin_interfaces/msg/Time"}, {"frame_id", kString}}}},
      {"sensor_msgs/msg/JointState",
       {"sensor_msgs/msg/JointState",
        {{"header", kNested, "std_msgs/msg/Header"},
         {"name", kString + kUnboundedSequence},
         {"position", kFloat64 + kUnboundedSequence},
         {"velocity", kFloat64 + kUnboundedSequence},
         {"effort", kFloat64 + kUnboundedSequence}}}},
      {"trajectory_msgs/msg/JointTrajectoryPoint",
       {"trajectory_msgs/msg/JointTrajectoryPoint",
        {{"positions", kFloat64 + kUnboundedSequence},
         {"velocities", kFloat64 + kUnboundedSequence},
         {"accelerations", kFloat64 + kUnboundedSequence},
         {"effort", kFloat64 + kUnboundedSequence},
         {"time_from_start", kNested, "builtin_interfaces/msg/Duration"}}}},
      {"trajectory_msgs/msg/JointTrajectory",
       {"trajectory_msgs/msg/JointTrajectory",
        {{"header", kNested, "std_msgs/msg/Header"},
         {"joint_names", kString + kUnboundedSequence},
         {"points", kNested + kUnboundedSequence, "trajectory_msgs/msg/JointTrajectoryPoint"}}}},
      // The ROS graph (ros_discovery_info); a .msg char is a uint8 to rosidl.
      {"rmw_dds_common/msg/Gid", {"rmw_dds_common/msg/Gid", {{"data", kUint8 + kArray, "", 16}}}},
      {"rmw_dds_common/msg/NodeEntitiesInfo",
       {"rmw_dds_common/msg/NodeEntitiesInfo",
        {{"node_namespace", kBoundedString, "", 0, 256},
         {"node_name", kBoundedString, "", 0, 256},
         {"reader_gid_seq", kNested + kUnboundedSequence, "rmw_dds_common/msg/Gid"},
         {"writer_gid_seq", kNested + kUnboundedSequence, "rmw_dds_common/msg/Gid"}}}},
      {"rmw_dds_common/msg/ParticipantEntitiesInfo",
       {"rmw_dds_common/msg/ParticipantEntitiesInfo",
        {{"gid", kNested, "rmw_dds_common/msg/Gid"},
         {"node_entities_info_seq", kNested + kUnboundedSequence, "rmw_dds_common/msg/NodeEntitiesInfo"}}}},
      {"std_msgs/msg/String", {"std_msgs/msg/String", {{"data", kString}}}},
      {"geometry_msgs/msg/Vector3", {"geometry_msgs/msg/Vector3", {{"x", kFloat64}, {"y", kFloat64}, {"z", kFloat64}}}},
      {"geometry_msgs/msg/Quaternion",
       {"geometry_msgs/msg/Quaternion", {{"x", kFloat64}, {"y", kFloat64}, {"z", kFloat64}, {"w", kFloat64}}}},
      {"geometry_msgs/msg/Transform",
       {"geometry_msgs/msg/Transform",
        {{"translation", kNested, "geometry_msgs/msg/Vector3"}, {"rotation", kNested, "geometry_msgs/msg/Quaternion"}}}},
      {"geometry_msgs/msg/TransformStamped",
       {"geometry_msgs/msg/TransformStamped",
        {{"header", kNested, "std_msgs/msg/Header"},
         {"child_frame_id", kString},
         {"transform", kNested, "geometry_msgs/msg/Transform"}}}},
      {"tf2_msgs/msg/TFMessage",
       {"tf2_msgs/msg/TFMessage", {{"transforms", kNested + kUnboundedSequence, "geometry_msgs/msg/TransformStamped"}}}},
      // ros2_control's forward command controllers (the `ros2_control` hardware's commands).
      {"std_msgs/msg/MultiArrayDimension",
       {"std_msgs/msg/MultiArrayDimension", {{"label", kString}, {"size", kUint32}, {"stride", kUint32}}}},
      {"std_msgs/msg/MultiArrayLayout",
       {"std_msgs/msg/MultiArrayLayout",
        {{"dim", kNested + kUnboundedSequence, "std_msgs/msg/MultiArrayDimension"}, {"data_offset", kUint32}}}},
      {"std_msgs/msg/Float64MultiArray",
       {"std_msgs/msg/Float64MultiArray",
        {{"layout", kNested, "std_msgs/msg/MultiArrayLayout"}, {"data", kFloat64 + kUnboundedSequence}}}},
  };
  return t;
}

/// Every type `name` refers to, directly or not.
void referenced(const std::string& name, std::map<std::string, const Type*>& out) {
  for (const auto& f : types().at(name).fields) {
    if (*f.nested == '\0' || out.count(f.nested) > 0) continue;
    out[f.nested] = &types().at(f.nested);
    referenced(f.nested, out);
  }
}

/// Python's json.dumps(..., separators=(', ', ': ')) of one type description, as rosidl hashes it
/// (rosidl_generator_type_description: ', ' between items, ': ' after keys; the names are plain
/// ASCII, nothing to escape). An earlier version wrote ',' between items: every hash differed
/// from ROS 2's (Ros2TypeHash.* now checks against the hashes rosidl generated).
std::string json(const Type& t) {
  std::string s = "{\"type_name\": \"" + std::string(t.name) + "\", \"fields\": [";
  for (std::size_t i = 0; i < t.fields.size(); ++i) {
    const auto& f = t.fields[i];
    s += (i > 0 ? ", " : "") + std::string("{\"name\": \"") + f.name + "\", \"type\": {\"type_id\": " +
         std::to_string(f.type_id) + ", \"capacity\": " + std::to_string(f.capacity) + ", \"string_capacity\": " +
         std::to_string(f.string_capacity) + ", \"nested_type_name\": \"" + f.nested + "\"}}";
  }
  return s + "]}";
}

}  // namespace

std::string type_hash(const std::string& type_name) {
  if (types().count(type_name) == 0) throw std::invalid_argument("no description of ROS 2 type '" + type_name + "'");
  std::map<std::string, const Type*> refs;  // sorted by name, as rosidl sorts them
  referenced(type_name, refs);
  std::string repr = "{\"type_description\": " + json(types().at(type_name)) + ", \"referenced_type_descriptions\": [";
  bool first = true;
  for (const auto& [name, t] : refs) {
    repr += (first ? "" : ", ") + json(*t);
    first = false;
  }
  repr += "]}";
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int size = 0;
  if (EVP_Digest(repr.data(), repr.size(), digest.data(), &size, EVP_sha256(), nullptr) != 1 || size != 32) {
    throw std::runtime_error("SHA-256 failed");
  }
  std::string hex = "RIHS01_";
  for (unsigned int i = 0; i < size; ++i) {
    char b[3];
    std::snprintf(b, sizeof b, "%02x", digest[i]);
    hex += b;
  }
  return hex;
}

std::string type_hash_user_data(const std::string& type_name) { return "typehash=" + type_hash(type_name) + ";"; }

}  // namespace robosync::transport::ros2
