#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

namespace robosync::control {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;

/// One directed coupling: robot `robot` uses the state of robot `peer` with the diagonal gain
/// K_ij = diag(gain) (seed A: K_ij is n×n, positive semi-definite, diagonal: a zero entry leaves
/// that joint uncoupled; an edge has at least one entry > 0).
struct CouplingEdge {
  int robot = 0;
  int peer = 0;
  Vector gain;
};

/// The coupling graph of a swarm of p robots with n joints each. Edges are directed (K_ij and
/// K_ji may differ); the named topologies add both directions with the same gain.
class CouplingGraph {
 public:
  /// Throws std::invalid_argument when robots < 1 or dof < 1.
  CouplingGraph(int robots, int dof);

  [[nodiscard]] static CouplingGraph all_to_all(int robots, const Vector& gain);
  /// Each robot coupled to its two neighbours (one for robots == 2).
  [[nodiscard]] static CouplingGraph ring(int robots, const Vector& gain);
  /// Every robot coupled with `center` (both directions).
  [[nodiscard]] static CouplingGraph star(int robots, int center, const Vector& gain);
  /// gains(i, j) ≥ 0 is the scalar gain robot i applies to robot j (0: no edge); every joint gets it.
  [[nodiscard]] static CouplingGraph from_matrix(const Matrix& gains, int dof);

  /// Throws std::invalid_argument naming the edge when i == j, an index is out of range, the
  /// gain has the wrong size, an entry is not finite and >= 0, or every entry is 0. Replaces an
  /// existing edge.
  void add_edge(int robot, int peer, const Vector& gain);

  [[nodiscard]] int robots() const noexcept { return robots_; }
  [[nodiscard]] int dof() const noexcept { return dof_; }
  [[nodiscard]] const std::vector<CouplingEdge>& edges() const noexcept { return edges_; }
  /// Indices j of the peers robot i is coupled to, in increasing order.
  [[nodiscard]] std::vector<int> peers_of(int robot) const;
  /// K_ij, or nullptr without an edge.
  [[nodiscard]] const Vector* gain(int robot, int peer) const noexcept;

  /// The (p n)×(p n) matrix of seed A's lemma: I_n + Σ_{j≠i} K_ij on the diagonal blocks,
  /// −K_ij off the diagonal.
  [[nodiscard]] Matrix coupling_matrix() const;
  /// 2-norm condition number of coupling_matrix() (computed joint by joint: with diagonal gains
  /// it is block diagonal after a permutation).
  [[nodiscard]] double condition_number() const;
  /// Throws std::invalid_argument with the condition number when coupling_matrix() is singular
  /// or its condition number exceeds max_condition.
  void validate(double max_condition = 1e8) const;

 private:
  int robots_;
  int dof_;
  std::vector<CouplingEdge> edges_;
};

/// How the coupling gains of the peers that are present are rescaled when some are missing.
enum class MissingPeerPolicy {
  /// The missing peer's term leaves the sum; the other gains stay as configured.
  Drop,
  /// The missing peer's term leaves the sum and the remaining gains are scaled, per joint, so
  /// that Σ_j K_ij keeps its configured value.
  PreserveTotal,
};

/// One peer's contribution to a coupled reference: its state and a weight w ∈ [0, 1] that the
/// agent ramps when the peer (re)joins (w = 0: absent).
struct PeerInput {
  const Vector* q = nullptr;
  const Vector* qd = nullptr;
  const Vector* qdd = nullptr;
  double weight = 0.0;
};

/// The coupled reference of seed A for one robot i. Because q̈_ri depends on the robot's own
/// acceleration q̈_i (which the torque being computed decides), it is kept affine in q̈_i:
///
///   q_ri  = q_d  − Σ_j w_j K_ij (q_i  − q_j)
///   q̇_ri  = q̇_d  − Σ_j w_j K_ij (q̇_i  − q̇_j)
///   q̈_ri  = qdd_base − own_accel_gain ⊙ q̈_i,   qdd_base = q̈_d + Σ_j w_j K_ij q̈_j,
///                                              own_accel_gain = Σ_j w_j K_ij
///
/// (the w_j K_ij after the missing-peer policy). A controller resolves q̈_i; `qdd` holds the
/// value it used.
struct CoupledReference {
  explicit CoupledReference(int dof);
  Vector q;
  Vector qd;
  Vector qdd_base;
  Vector own_accel_gain;
  Vector qdd;

  /// Sets qdd = qdd_base − own_accel_gain ⊙ own_qdd.
  void resolve_acceleration(const Vector& own_qdd) noexcept;
};

/// Forms robot i's coupled reference from whichever peers are present. Preallocates everything
/// at construction; compute() never allocates.
class CoupledReferenceBuilder {
 public:
  /// `gains[k]` is K_ij of the k-th peer slot. Throws std::invalid_argument on wrong sizes.
  CoupledReferenceBuilder(int dof, std::vector<Vector> gains, MissingPeerPolicy policy);

  [[nodiscard]] int dof() const noexcept { return dof_; }
  [[nodiscard]] std::size_t slots() const noexcept { return gains_.size(); }
  [[nodiscard]] MissingPeerPolicy policy() const noexcept { return policy_; }

  /// `peers` has one entry per slot (same order as the gains); entries with weight 0 or null
  /// pointers are absent. `desired_*` is q_d, q̇_d, q̈_d.
  void compute(const Vector& desired_q, const Vector& desired_qd, const Vector& desired_qdd,
               const Vector& own_q, const Vector& own_qd, std::span<const PeerInput> peers,
               CoupledReference& out) noexcept;

 private:
  int dof_;
  std::vector<Vector> gains_;
  MissingPeerPolicy policy_;
  Vector total_gain_;
  Vector present_gain_;
  Vector scale_;
};

}  // namespace robosync::control
