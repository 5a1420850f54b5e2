#include "robosync/control/coupling.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace robosync::control {
namespace {

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument(what); }

void require_gain(const Vector& gain, int dof, const char* where) {
  if (gain.size() != dof) {
    std::ostringstream os;
    os << where << ": the gain has " << gain.size() << " entries, expected dof = " << dof;
    fail(os.str());
  }
  bool coupled = false;
  for (Eigen::Index k = 0; k < gain.size(); ++k) {
    if (!(std::isfinite(gain[k]) && gain[k] >= 0.0)) {
      std::ostringstream os;
      os << where << ": gain[" << k << "] = " << gain[k]
         << " must be finite and >= 0 (K_ij must be a positive semi-definite diagonal matrix, seed A)";
      fail(os.str());
    }
    coupled = coupled || gain[k] > 0.0;
  }
  // A zero entry leaves that joint uncoupled (seed A allows it); an edge with no coupled joint
  // would be an edge in name only, and the graph's topology (who waits for whom) would lie.
  if (!coupled) {
    std::ostringstream os;
    os << where << ": every gain entry is 0: an edge needs at least one coupled joint (leave the edge out instead)";
    fail(os.str());
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// CouplingGraph

CouplingGraph::CouplingGraph(int robots, int dof) : robots_(robots), dof_(dof) {
  if (robots < 1) {
    std::ostringstream os;
    os << "CouplingGraph: robots = " << robots << " must be >= 1";
    fail(os.str());
  }
  if (dof < 1) {
    std::ostringstream os;
    os << "CouplingGraph: dof = " << dof << " must be >= 1";
    fail(os.str());
  }
}

CouplingGraph CouplingGraph::all_to_all(int robots, const Vector& gain) {
  CouplingGraph g(robots, static_cast<int>(gain.size()));
  for (int i = 0; i < robots; ++i)
    for (int j = 0; j < robots; ++j)
      if (i != j) g.add_edge(i, j, gain);
  return g;
}

CouplingGraph CouplingGraph::ring(int robots, const Vector& gain) {
  CouplingGraph g(robots, static_cast<int>(gain.size()));
  if (robots < 2) return g;
  for (int i = 0; i < robots; ++i) {
    const int next = (i + 1) % robots;
    g.add_edge(i, next, gain);  // replaces, so robots == 2 gives one edge per direction
    g.add_edge(next, i, gain);
  }
  return g;
}

CouplingGraph CouplingGraph::star(int robots, int center, const Vector& gain) {
  CouplingGraph g(robots, static_cast<int>(gain.size()));
  if (center < 0 || center >= robots) {
    std::ostringstream os;
    os << "CouplingGraph::star: center = " << center << " must be in [0, " << robots - 1 << "]";
    fail(os.str());
  }
  for (int i = 0; i < robots; ++i) {
    if (i == center) continue;
    g.add_edge(center, i, gain);
    g.add_edge(i, center, gain);
  }
  return g;
}

CouplingGraph CouplingGraph::from_matrix(const Matrix& gains, int dof) {
  if (gains.rows() != gains.cols()) {
    std::ostringstream os;
    os << "CouplingGraph::from_matrix: the gain matrix is " << gains.rows() << "x" << gains.cols()
       << ", it must be square (p x p)";
    fail(os.str());
  }
  CouplingGraph g(static_cast<int>(gains.rows()), dof);
  for (Eigen::Index i = 0; i < gains.rows(); ++i) {
    for (Eigen::Index j = 0; j < gains.cols(); ++j) {
      const double k = gains(i, j);
      if (!(std::isfinite(k) && k >= 0.0)) {
        std::ostringstream os;
        os << "CouplingGraph::from_matrix: entry (" << i << ", " << j << ") = " << k
           << " must be finite and >= 0 (0: no edge; K_ij must be positive definite, seed A)";
        fail(os.str());
      }
      if (k == 0.0) continue;
      if (i == j) {
        std::ostringstream os;
        os << "CouplingGraph::from_matrix: diagonal entry (" << i << ", " << j << ") = " << k
           << " must be 0 (a robot is not coupled to itself)";
        fail(os.str());
      }
      g.add_edge(static_cast<int>(i), static_cast<int>(j), Vector::Constant(dof, k));
    }
  }
  return g;
}

void CouplingGraph::add_edge(int robot, int peer, const Vector& gain) {
  std::ostringstream where;
  where << "CouplingGraph::add_edge(" << robot << ", " << peer << ")";
  const std::string w = where.str();
  if (robot < 0 || robot >= robots_ || peer < 0 || peer >= robots_) {
    std::ostringstream os;
    os << w << ": robot indices must be in [0, " << robots_ - 1 << "]";
    fail(os.str());
  }
  if (robot == peer) fail(w + ": a robot cannot be coupled to itself");
  require_gain(gain, dof_, w.c_str());
  for (auto& e : edges_) {
    if (e.robot == robot && e.peer == peer) {
      e.gain = gain;
      return;
    }
  }
  edges_.push_back(CouplingEdge{robot, peer, gain});
}

std::vector<int> CouplingGraph::peers_of(int robot) const {
  std::vector<int> out;
  for (const auto& e : edges_)
    if (e.robot == robot) out.push_back(e.peer);
  std::sort(out.begin(), out.end());
  return out;
}

const Vector* CouplingGraph::gain(int robot, int peer) const noexcept {
  for (const auto& e : edges_)
    if (e.robot == robot && e.peer == peer) return &e.gain;
  return nullptr;
}

Matrix CouplingGraph::coupling_matrix() const {
  const Eigen::Index n = dof_;
  const Eigen::Index N = static_cast<Eigen::Index>(robots_) * n;
  Matrix Mc = Matrix::Identity(N, N);
  for (const auto& e : edges_) {
    const Eigen::Index bi = e.robot * n;
    const Eigen::Index bj = e.peer * n;
    for (Eigen::Index k = 0; k < n; ++k) {
      Mc(bi + k, bi + k) += e.gain[k];
      Mc(bi + k, bj + k) -= e.gain[k];
    }
  }
  return Mc;
}

double CouplingGraph::condition_number() const {
  // With diagonal K_ij, M_c is, after grouping the rows/columns by joint, block diagonal with
  // p×p blocks A_k = I_p + L_k, L_k the weighted (directed) Laplacian of joint k. Its singular
  // values are the union of the blocks', so cond(M_c) = max σ / min σ over all blocks.
  const Eigen::Index p = robots_;
  double sigma_max = 0.0;
  double sigma_min = std::numeric_limits<double>::infinity();
  Matrix A(p, p);
  for (int k = 0; k < dof_; ++k) {
    // A joint whose gains equal an earlier joint's on every edge has that joint's block: its
    // singular values are known (the usual case, one gain for all joints, halves a large swarm's check).
    const auto same_block = [&](int earlier) {
      return std::all_of(edges_.begin(), edges_.end(), [&](const auto& e) { return e.gain[k] == e.gain[earlier]; });
    };
    bool known = false;
    for (int earlier = 0; earlier < k && !known; ++earlier) known = same_block(earlier);
    if (known) continue;
    A.setIdentity();
    for (const auto& e : edges_) {
      A(e.robot, e.robot) += e.gain[k];
      A(e.robot, e.peer) -= e.gain[k];
    }
    // Divide and conquer, singular values only: Jacobi's O(p³) with its large constant took ~15 s
    // per joint for a ring of 1,000 robots; BDCSVD uses Jacobi itself below 16×16.
    const Eigen::BDCSVD<Matrix> svd(A);
    const auto& sv = svd.singularValues();
    sigma_max = std::max(sigma_max, sv.maxCoeff());
    sigma_min = std::min(sigma_min, sv.minCoeff());
  }
  if (!(sigma_min > 0.0)) return std::numeric_limits<double>::infinity();
  return sigma_max / sigma_min;
}

void CouplingGraph::validate(double max_condition) const {
  const double cond = condition_number();
  if (!(std::isfinite(cond) && cond <= max_condition)) {
    std::ostringstream os;
    os.precision(4);
    os << "CouplingGraph::validate: the coupling matrix M_c (seed A lemma) has condition number " << cond
       << (std::isfinite(cond) ? "" : " (singular)") << ", above the limit " << max_condition
       << "; reduce the coupling gains";
    fail(os.str());
  }
}

// ---------------------------------------------------------------------------------------------
// CoupledReference

CoupledReference::CoupledReference(int dof)
    : q(Vector::Zero(dof)),
      qd(Vector::Zero(dof)),
      qdd_base(Vector::Zero(dof)),
      own_accel_gain(Vector::Zero(dof)),
      qdd(Vector::Zero(dof)) {
  if (dof < 1) {
    std::ostringstream os;
    os << "CoupledReference: dof = " << dof << " must be >= 1";
    fail(os.str());
  }
}

void CoupledReference::resolve_acceleration(const Vector& own_qdd) noexcept {
  qdd.array() = qdd_base.array() - own_accel_gain.array() * own_qdd.array();
}

// ---------------------------------------------------------------------------------------------
// CoupledReferenceBuilder

CoupledReferenceBuilder::CoupledReferenceBuilder(int dof, std::vector<Vector> gains, MissingPeerPolicy policy)
    : dof_(dof), gains_(std::move(gains)), policy_(policy) {
  if (dof < 1) {
    std::ostringstream os;
    os << "CoupledReferenceBuilder: dof = " << dof << " must be >= 1";
    fail(os.str());
  }
  total_gain_ = Vector::Zero(dof);
  for (std::size_t s = 0; s < gains_.size(); ++s) {
    std::ostringstream where;
    where << "CoupledReferenceBuilder: slot " << s;
    require_gain(gains_[s], dof, where.str().c_str());
    total_gain_ += gains_[s];
  }
  present_gain_ = Vector::Zero(dof);
  scale_ = Vector::Ones(dof);
}

void CoupledReferenceBuilder::compute(const Vector& desired_q, const Vector& desired_qd,
                                      const Vector& desired_qdd, const Vector& own_q, const Vector& own_qd,
                                      std::span<const PeerInput> peers, CoupledReference& out) noexcept {
  const std::size_t m = std::min(peers.size(), gains_.size());
  const auto present = [&](std::size_t s) {
    const PeerInput& p = peers[s];
    return p.weight > 0.0 && p.q != nullptr && p.qd != nullptr && p.qdd != nullptr;  // NaN weight: absent
  };

  // Per-joint scale of the configured gains. Drop: 1. PreserveTotal: Σ_all K / Σ_present K,
  // using the configured (unweighted) gains of the present slots; weights multiply afterwards.
  scale_.setOnes();
  if (policy_ == MissingPeerPolicy::PreserveTotal) {
    present_gain_.setZero();
    for (std::size_t s = 0; s < m; ++s)
      if (present(s)) present_gain_ += gains_[s];
    for (Eigen::Index k = 0; k < scale_.size(); ++k)
      scale_[k] = present_gain_[k] > 0.0 ? total_gain_[k] / present_gain_[k] : 1.0;
  }

  out.q = desired_q;
  out.qd = desired_qd;
  out.qdd_base = desired_qdd;
  out.own_accel_gain.setZero();
  for (std::size_t s = 0; s < m; ++s) {
    if (!present(s)) continue;
    const PeerInput& p = peers[s];
    const double w = std::min(p.weight, 1.0);
    // k_j = w_j · scale ⊙ K_ij (an expression, evaluated per use: no temporary is allocated).
    const auto k = w * scale_.array() * gains_[s].array();
    out.q.array() -= k * (own_q.array() - p.q->array());
    out.qd.array() -= k * (own_qd.array() - p.qd->array());
    out.qdd_base.array() += k * p.qdd->array();
    out.own_accel_gain.array() += k;
  }
  out.qdd = out.qdd_base;
}

}  // namespace robosync::control
