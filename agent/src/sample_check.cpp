#include "robosync/agent/sample_check.hpp"

namespace robosync::agent {

namespace {

bool within(const Eigen::VectorXd& v, double bound) noexcept {
  // NaN fails every comparison: checked separately before, so this sees finite values only.
  return v.size() == 0 || v.cwiseAbs().maxCoeff() <= bound;
}

}  // namespace

const char* to_string(SampleVerdict v) noexcept {
  switch (v) {
    case SampleVerdict::Ok: return "ok";
    case SampleVerdict::WrongId: return "wrong_id";
    case SampleVerdict::Dimension: return "dimension";
    case SampleVerdict::NonFinite: return "nonfinite";
    case SampleVerdict::OutOfRange: return "out_of_range";
    case SampleVerdict::Future: return "future";
    case SampleVerdict::Stale: return "stale";
  }
  return "?";
}

SampleVerdict check_sample(const transport::StateMessage& m, const SampleRules& r, transport::TimeNs now) noexcept {
  if (m.robot_id != r.expected_id) return SampleVerdict::WrongId;
  if (r.space == control::CouplingSpace::Joint) {
    if (m.q.size() != r.dof || m.qd.size() != r.dof || m.qdd.size() != r.dof) return SampleVerdict::Dimension;
  } else {
    // Task space: the coupling needs the peer's x, ẋ, ẍ; its joints may be any number, but a
    // sample whose own joint vectors disagree in size is malformed.
    if (m.x.size() != r.dim || m.xd.size() != r.dim || m.xdd.size() != r.dim || m.qd.size() != m.q.size() ||
        m.qdd.size() != m.q.size()) {
      return SampleVerdict::Dimension;
    }
  }
  for (const auto* v : {&m.q, &m.qd, &m.qdd, &m.x, &m.xd, &m.xdd}) {
    if (!v->allFinite()) return SampleVerdict::NonFinite;
  }
  const SampleBounds& b = r.bounds;
  if (!within(m.q, b.position) || !within(m.x, b.position) || !within(m.qd, b.velocity) || !within(m.xd, b.velocity) ||
      !within(m.qdd, b.acceleration) || !within(m.xdd, b.acceleration)) {
    return SampleVerdict::OutOfRange;
  }
  // Differences, not sums: a forged stamp near INT64_MIN/MAX must not overflow.
  const auto ahead = static_cast<long double>(m.source_time) - static_cast<long double>(now);
  if (ahead > static_cast<long double>(r.future_tolerance)) return SampleVerdict::Future;
  if (-ahead > static_cast<long double>(r.max_age)) return SampleVerdict::Stale;
  return SampleVerdict::Ok;
}

}  // namespace robosync::agent
