// `robosync security init`'s outputs and the loader's dds.security key: credentials that the
// OpenSSL checks every participant runs at start (transport::check_security) accept, and the
// refusals, each with the reason a user needs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "unit/swarm/loader_refusal.hpp"
#include "robosync/deploy/security_init.hpp"
#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::deploy {

using namespace swarm;
namespace {

namespace fs = std::filesystem;
using test_support::BadCase;

const std::string kSwarm = R"(name: sec-swarm
control_period: 0.002
duration: 1.0
defaults:
  plant: {type: planar, plane: horizontal, links: [{length: 0.5, mass: 2.0}, {length: 0.4, mass: 1.5}]}
  controller: {type: pdplus, kp: [100, 100], kd: 20}
robots:
  - id: arm1
    initial: {q: [0.1, 0.2]}
  - id: arm2
    initial: {q: [0.0, 0.0]}
  - id: arm3
    initial: {q: [0.2, 0.0]}
coupling: {topology: all-to-all, gain: 1.0}
trajectory: {type: sinusoid, amplitude: [0.5, 0.3], frequency: 0.25}
dds:
  domain: 170
  security: {dir: creds}
)";

fs::path fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("robosync-security-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The refusal message of check_security, or "" when it accepts.
std::string refusal_of(const transport::DdsSecurity& s) {
  try {
    transport::check_security(s);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

/// The <publish> or <subscribe> criteria of a permissions document that name `topic`.
std::vector<std::string> criteria(const std::string& xml, const std::string& kind, const std::string& topic) {
  std::vector<std::string> out;
  for (std::size_t at = xml.find("<" + kind + ">"); at != std::string::npos; at = xml.find("<" + kind + ">", at + 1)) {
    const std::string c = xml.substr(at, xml.find("</" + kind + ">", at) - at);
    if (c.find("<topic>" + topic + "</topic>") != std::string::npos) out.push_back(c);
  }
  return out;
}

class SecurityInit : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fresh(::testing::UnitTest::GetInstance()->current_test_info()->name());
    spec = load_swarm_text(kSwarm, (dir / "swarm.yaml").string());
  }
  fs::path dir;
  SwarmSpec spec;
};

TEST_F(SecurityInit, WritesCredentialsThatCheckOutForEveryParticipant) {
  const auto r = security_init(spec, dir / "creds", {});
  EXPECT_TRUE(r.new_ca);
  EXPECT_EQ(r.participants, (std::vector<std::string>{"arm1", "arm2", "arm3", "coordinator", "ros2"}));
  for (const auto& p : r.participants) {
    const auto files = security_files(dir / "creds", p);
    EXPECT_EQ(refusal_of(files), "") << p;
    EXPECT_EQ(fs::status(files.private_key).permissions() & fs::perms::group_all, fs::perms::none) << "a key is its owner's only";
  }
  EXPECT_TRUE(fs::exists(security_ca_key(dir / "creds")));
  EXPECT_EQ(spec.dds.security_dir, dir / "creds") << "dds.security.dir is relative to the swarm file";
}

TEST_F(SecurityInit, ReusesTheCaOfAnEarlierRunSoOldAndNewIdentitiesMatch) {
  (void)security_init(spec, dir / "creds", {});
  const std::string ca = slurp(security_ca_certificate(dir / "creds"));
  const std::string old_arm1 = slurp(security_files(dir / "creds", "arm1").certificate);
  const auto again = security_init(spec, dir / "creds", {});
  EXPECT_FALSE(again.new_ca);
  EXPECT_EQ(slurp(security_ca_certificate(dir / "creds")), ca);
  EXPECT_NE(slurp(security_files(dir / "creds", "arm1").certificate), old_arm1) << "identities are re-issued";
  EXPECT_EQ(refusal_of(security_files(dir / "creds", "arm1")), "");
}

TEST_F(SecurityInit, ARobotMayPublishItsStateOnlyInItsOwnPartition) {
  (void)security_init(spec, dir / "creds", {});
  const std::string arm1 = slurp(dir / "creds/arm1/permissions.xml");
  const auto pub = criteria(arm1, "publish", "robosync_state");
  ASSERT_EQ(pub.size(), 1U) << arm1;
  EXPECT_NE(pub[0].find("<partition>sec-swarm.arm1</partition>"), std::string::npos) << pub[0];
  EXPECT_EQ(pub[0].find("arm2"), std::string::npos) << pub[0];
  EXPECT_NE(pub[0].find("<topic>robosync_status</topic>"), std::string::npos) << "its status too";
  const auto sub = criteria(arm1, "subscribe", "robosync_state");
  ASSERT_EQ(sub.size(), 1U);
  EXPECT_NE(sub[0].find("sec-swarm.arm2"), std::string::npos);
  EXPECT_NE(sub[0].find("sec-swarm.arm3"), std::string::npos);
  EXPECT_NE(arm1.find("<subject_name>CN=arm1,OU=sec-swarm,O=robosync</subject_name>"), std::string::npos);
  EXPECT_NE(arm1.find("<default>DENY</default>"), std::string::npos);
  EXPECT_EQ(criteria(arm1, "publish", "rt/sec_swarm/arm1/joint_states").size(), 1U) << "its ROS 2 mirror";
  for (const char* t : {"rt/sec_swarm/arm1/robot_description", "rt/tf", "rt/tf_static"}) {
    EXPECT_EQ(criteria(arm1, "publish", t).size(), 1U) << t << ": the mirror's URDF and frames";
  }
}

TEST_F(SecurityInit, OnlyTheCoordinatorMayPublishTheDesiredStreamAndTheCommands) {
  (void)security_init(spec, dir / "creds", {});
  for (const char* topic : {"robosync_desired", "robosync_command"}) {
    EXPECT_EQ(criteria(slurp(dir / "creds/coordinator/permissions.xml"), "publish", topic).size(), 1U) << topic;
    for (const char* p : {"arm1", "arm2", "arm3", "ros2"}) {
      EXPECT_TRUE(criteria(slurp(dir / "creds" / p / "permissions.xml"), "publish", topic).empty()) << p << " " << topic;
    }
  }
  const auto status = criteria(slurp(dir / "creds/coordinator/permissions.xml"), "subscribe", "robosync_status");
  ASSERT_EQ(status.size(), 1U);
  for (const char* p : {"arm1", "arm2", "arm3"}) EXPECT_NE(status[0].find(std::string("sec-swarm.") + p), std::string::npos);
}

TEST_F(SecurityInit, TheGovernanceAdmitsNoUnauthenticatedParticipantAndEncryptsPayloads) {
  const std::string data = governance_xml(SecurityProtection::Data);
  EXPECT_NE(data.find("<allow_unauthenticated_participants>false<"), std::string::npos);
  EXPECT_NE(data.find("<data_protection_kind>ENCRYPT<"), std::string::npos);
  EXPECT_NE(data.find("<metadata_protection_kind>NONE<"), std::string::npos);
  const std::string all = governance_xml(SecurityProtection::All);
  EXPECT_NE(all.find("<metadata_protection_kind>ENCRYPT<"), std::string::npos);
  EXPECT_NE(all.find("<rtps_protection_kind>SIGN<"), std::string::npos);
}

TEST_F(SecurityInit, AnExpiredCertificateIsRefusedNamingItsEndDate) {
  SecurityInitOptions o;
  o.not_before = *parse_utc("2020-01-01");
  o.not_after = *parse_utc("2020-01-02");
  (void)security_init(spec, dir / "creds", o);
  const std::string why = refusal_of(security_files(dir / "creds", "arm1"));
  EXPECT_NE(why.find("certificate has expired"), std::string::npos) << why;
  EXPECT_NE(why.find("Jan  2 00:00:00 2020"), std::string::npos) << why;
  EXPECT_NE(why.find("arm1/cert.pem"), std::string::npos) << why;
}

TEST_F(SecurityInit, ACertificateOfAnotherCaIsRefusedNamingBothCas) {
  (void)security_init(spec, dir / "creds", {});
  (void)security_init(spec, dir / "foreign", {});
  auto files = security_files(dir / "creds", "arm1");
  const auto foreign = security_files(dir / "foreign", "arm1");
  files.certificate = foreign.certificate;
  files.private_key = foreign.private_key;
  const std::string why = refusal_of(files);
  EXPECT_NE(why.find("not by the identity CA"), std::string::npos) << why;
  EXPECT_NE(why.find("robosync CA"), std::string::npos) << why;
}

TEST_F(SecurityInit, AKeyOfAnotherParticipantIsRefused) {
  (void)security_init(spec, dir / "creds", {});
  auto files = security_files(dir / "creds", "arm1");
  files.private_key = security_files(dir / "creds", "arm2").private_key;
  EXPECT_NE(refusal_of(files).find("does not belong to the certificate"), std::string::npos) << refusal_of(files);
}

TEST_F(SecurityInit, PermissionsOfAnotherParticipantAreRefused) {
  (void)security_init(spec, dir / "creds", {});
  auto files = security_files(dir / "creds", "arm1");
  files.permissions = security_files(dir / "creds", "arm2").permissions;
  EXPECT_NE(refusal_of(files).find("grant nothing to this participant's certificate subject 'CN=arm1"), std::string::npos)
      << refusal_of(files);
}

TEST_F(SecurityInit, AnEditedPermissionsDocumentNoLongerVerifies) {
  (void)security_init(spec, dir / "creds", {});
  const auto files = security_files(dir / "creds", "arm1");
  std::string signed_doc = slurp(files.permissions);
  const auto at = signed_doc.find("sec-swarm.arm1");
  ASSERT_NE(at, std::string::npos);
  signed_doc.replace(at, 14, "sec-swarm.arm2");  // arm1 grants itself arm2's partition
  std::ofstream(files.permissions) << signed_doc;
  EXPECT_NE(refusal_of(files).find("signature does not verify"), std::string::npos) << refusal_of(files);
}

TEST_F(SecurityInit, AMissingFileIsNamed) {
  auto files = security_files(dir / "nothing-here", "arm1");
  EXPECT_NE(refusal_of(files).find("nothing-here/arm1/identity_ca.cert.pem: cannot read the file"), std::string::npos)
      << refusal_of(files);
}

TEST_F(SecurityInit, AnIdentityThatExpiresWithinTheRunIsRefusedWithItsDate) {
  SecurityInitOptions o;
  o.valid_for_s = 3600;
  const auto r = security_init(spec, dir / "creds", o);
  auto files = security_files(dir / "creds", "arm1");
  files.must_stay_valid_s = 600;  // a ten-minute run: fits in the hour
  EXPECT_EQ(refusal_of(files), "");
  files.must_stay_valid_s = 7200;  // a two-hour run does not
  const std::string why = refusal_of(files);
  EXPECT_NE(why.find("arm1/cert.pem: valid until " + format_utc(r.not_after) + " UTC, before the end of the run"),
            std::string::npos)
      << why;
  EXPECT_NE(why.find("robosync security renew"), std::string::npos) << why;
}

TEST_F(SecurityInit, ASwarmsCredentialsMustLastItsStartDelayAndDuration) {
  const auto files = security_files(spec, "arm2");
  EXPECT_DOUBLE_EQ(files.must_stay_valid_s, spec.runtime.start_delay_s + spec.duration_s);
  EXPECT_EQ(files.certificate, security_files(spec.dds.security_dir, "arm2").certificate);
}

TEST_F(SecurityInit, PermissionsThatEndBeforeTheCertificateAreRefusedToo) {
  // A grant's end is the permissions document's, not the certificate's: checked on its own.
  const std::string xml = permissions_xml(spec, "arm1", "2020-01-01T00:00:00", "2020-06-01T12:00:00");
  EXPECT_EQ(transport::permissions_not_after(xml, security_subject(spec, "arm1")), *parse_utc("2020-06-01T12:00:00"));
  EXPECT_FALSE(transport::permissions_not_after(xml, security_subject(spec, "arm2")).has_value()) << "no grant to arm2 here";
  EXPECT_FALSE(transport::permissions_not_after("<subject_name>x</subject_name><not_after>soon</not_after>", "x").has_value());
}

TEST_F(SecurityInit, RenewReissuesTheNamedParticipantsWithTheSameCaAndLeavesTheOthers) {
  SecurityInitOptions short_lived;
  short_lived.valid_for_s = 600;
  (void)security_init(spec, dir / "creds", short_lived);
  const std::string arm2_cert = slurp(security_files(dir / "creds", "arm2").certificate);
  const std::string arm1_key = slurp(security_files(dir / "creds", "arm1").private_key);
  const std::string ca = slurp(security_ca_certificate(dir / "creds"));
  SecurityInitOptions week;
  week.valid_for_s = 7 * 86400;
  const auto r = security_renew(spec, dir / "creds", {"arm1"}, week);
  EXPECT_EQ(r.participants, std::vector<std::string>{"arm1"});
  auto arm1 = security_files(dir / "creds", "arm1");
  arm1.must_stay_valid_s = 3 * 86400;  // beyond the first ten minutes: the renewed validity counts
  EXPECT_EQ(refusal_of(arm1), "");
  EXPECT_NE(slurp(arm1.private_key), arm1_key) << "a renewal rotates the key";
  EXPECT_EQ(slurp(security_files(dir / "creds", "arm2").certificate), arm2_cert) << "arm2 was not to be renewed";
  EXPECT_EQ(slurp(security_ca_certificate(dir / "creds")), ca);
  auto arm2 = security_files(dir / "creds", "arm2");
  arm2.must_stay_valid_s = 3 * 86400;
  EXPECT_NE(refusal_of(arm2).find("before the end of the run"), std::string::npos) << refusal_of(arm2);
  // Renewed and not renewed identities are of one CA: they still authenticate each other.
  EXPECT_EQ(slurp(arm1.identity_ca), slurp(arm2.identity_ca));
}

TEST_F(SecurityInit, RenewRefusesADirectoryWithoutACaAndAnUnknownParticipant) {
  try {
    (void)security_renew(spec, dir / "empty", {}, {});
    ADD_FAILURE() << "renewed without a CA";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no CA in"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("security init first"), std::string::npos) << e.what();
  }
  (void)security_init(spec, dir / "creds", {});
  try {
    (void)security_renew(spec, dir / "creds", {"arm9"}, {});
    ADD_FAILURE() << "renewed a participant the swarm does not have";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no participant 'arm9' in swarm 'sec-swarm'"), std::string::npos) << e.what();
  }
}

TEST(SecurityTime, ParsesDatesAndDateTimesInUtcAndRefusesTheRest) {
  EXPECT_EQ(parse_utc("1970-01-02"), 86400);
  EXPECT_EQ(parse_utc("2020-01-01T00:00:10"), 1577836810);
  EXPECT_EQ(format_utc(1577836810), "2020-01-01T00:00:10");
  for (const char* bad : {"", "2020-13-01", "2020-01-01T25:00:00", "yesterday", "2020-01-01 junk"}) {
    EXPECT_FALSE(parse_utc(bad).has_value()) << bad;
  }
}

TEST(SecurityLoader, AnUnsecuredSwarmHasNoSecurityDirectory) {
  std::string text = kSwarm;
  text.erase(text.find("  security:"));
  EXPECT_FALSE(load_swarm_text(text, "plain.yaml").dds.secured());
}

class SecurityLoaderRefusal : public ::testing::TestWithParam<BadCase> {};

TEST_P(SecurityLoaderRefusal, NamesFileLineAndKey) {
  const BadCase& c = GetParam();
  std::string text = kSwarm;
  const auto at = text.find(c.from);
  ASSERT_NE(at, std::string::npos) << c.from;
  text.replace(at, c.from.size(), c.to);
  test_support::expect_refused_as(text, c);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, SecurityLoaderRefusal,
    ::testing::Values(
        BadCase{"UnknownKey", "{dir: creds}", "{directory: creds}", 18, "dds.security.directory", "unknown key"},
        BadCase{"NoDir", "{dir: creds}", "{}", 18, "dds.security.dir", "missing required key"},
        BadCase{"EmptyDir", "{dir: creds}", "{dir: ''}", 18, "dds.security.dir", "expected a directory"},
        BadCase{"NotAMap", "{dir: creds}", "creds", 18, "dds.security", "expected a mapping"},
        BadCase{"LaunchStartedDiscoveryServer", "  domain: 170\n", "  domain: 170\n  discovery: {mode: server}\n", 19,
                "dds.security", "discovery server (fast-discovery-server) is not secured"},
        BadCase{"MixedVendors", "  - id: arm3\n", "  - id: arm3\n    middleware: cyclonedds\n", 19, "dds.security",
                "must run on one DDS implementation"},
        BadCase{"DomainAboveCyclonesLimit", "  domain: 170\n", "  domain: 231\n", 18, "dds.security", "domains 0-230"},
        BadCase{"RobotNamedRos2", "id: arm3", "id: ros2", 18, "dds.security", "reserve"}),
    [](const auto& param_info) { return param_info.param.name; });

}  // namespace
}  // namespace robosync::deploy
