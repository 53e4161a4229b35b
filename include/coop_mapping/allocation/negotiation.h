// Message layer of the distributed strategy (Alg. 5.3, 5.5.2 step 4): every slave computes
// the same prediction, reserves its own share and acknowledges every reservation it hears.
// "As soon as a task is reserved by any slave, it should send an acknowledgement to the other
// slaves to be taken into account when they choose their tasks."
//
// The thesis does not say how races are resolved; we use claims with a total order:
//   - a claim is (task, slave, epoch); epoch 0 is the Alg. 5.3 prediction, later claims (a
//     down slave's open tasks, tasks nobody claimed) carry 1 + the highest epoch known for
//     the task;
//   - the owner of a task is the claim with the lowest (epoch, slave name) among live slaves;
//     a DONE report is final;
//   - every RESERVE / DONE is sent to each live peer and re-sent every resend_interval until
//     that peer's ACK arrives, so lost messages and lost acks only delay convergence;
//   - idle slave (4.3.3): when a live peer has nothing left to do while this slave has the
//     most open tasks of the team, this slave hands one of its tasks that it is not working on
//     to the idle peer, chosen with assignIdleSlave (eq. 4.2 / 4.4). A HANDOVER(task, assignee,
//     epoch e) voids every claim on the task with an epoch below e and adds the claim
//     (e, assignee); e is 1 + the highest epoch known for the task, so the assignee owns it.
//     The thesis lets the master make this choice; the owner makes it here because only it
//     knows which of its tasks it is already driving to, and it needs no master round trip;
//   - balanced handover (ours, beyond the thesis; NegotiationParams::handover_rule BALANCED,
//     the default): Alg. 5.3 splits by task count, so a slave sent far away finishes long
//     after the others. Each slave estimates a finish time per slave (travel along an
//     orderRoute of its open tasks / speed + scan_time per task). (a) Early rebalancing: right
//     after the Alg. 5.3 prediction in start(), every slave runs the same deterministic local
//     search on the predicted lists (move one task from the slave with the latest estimated
//     finish to the slave where it lowers the maximum of the two estimates most; stop when no
//     move gains handover_gain s; a slave gives or receives, never both, and keeps one task
//     of its own); each slave hands over the moved tasks it owns (HANDOVER, epoch 1). (b) Idle
//     slave: when a peer is idle, the slave with the largest estimated remaining time hands it the
//     contiguous part of its remaining route that minimises the maximum of the two estimated finish
//     times, only if that lowers its own by handover_gain s; a task handed to a slave is not handed
//     on. Both use the HANDOVER claims above, so they stay conflict-free under lost messages
//     whatever the views; the Alg. 5.3 prediction itself is unchanged. Without a finite estimate
//     (an unreachable place on this slave's route) the idle handover falls back to PROSPECT, the
//     thesis' 4.3.3 choice (assignIdleSlave + handover_slack), which handover_rule PROSPECT selects
//     always;
//   - once a slave is settled (all its messages acknowledged) and nothing was heard for
//     quiet_time, tasks nobody owns are split among the live slaves with Alg. 5.3 (positions
//     from the latest messages); if the same tasks are still unowned after another quiet
//     period, the live slave with the smallest name claims them (guaranteed progress).
// Because the owner is a pure function of the claim set and the live set, all slaves that
// have heard the same messages agree, whatever order the messages arrived in.
//
// Transport-agnostic: the node maps messages onto CoordinatorClient positions; the tests drop
// messages at random.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "coop_mapping/allocation/allocation.h"

namespace coop_mapping {
namespace allocation {

struct AllocationMessage {
  enum class Type : uint8_t { RESERVE = 0, DONE = 1, ACK = 2, HANDOVER = 3 };
  Type type = Type::RESERVE;
  std::string from;
  std::string to;
  uint64_t seq = 0;    ///< sender's sequence number; an ACK carries the acknowledged one
  uint32_t epoch = 0;  ///< claim epoch (RESERVE)
  Point2 position;     ///< sender's position when sending
  std::vector<uint32_t> task_ids;
  std::string assignee;  ///< HANDOVER: the slave the tasks are handed to
};

/// A task handed from this slave to an idle peer (4.3.3) or to a peer by the early
/// rebalancing.
struct Handover {
  uint32_t task = 0;
  std::string to;
};

/// How a slave chooses what to hand to whom.
enum class HandoverRule : uint8_t {
  /// Thesis 4.3.3: the slave with the most open tasks gives an idle peer the task chosen by
  /// assignIdleSlave (prospect values, eq. 4.2 / 4.4) if the peer's travel is at most its own
  /// + handover_slack.
  PROSPECT = 0,
  /// Ours (beyond the thesis): estimated finish times (travel + scan time along the
  /// remaining route); early rebalancing at start() and the idle peer gets the route part
  /// that minimises the maximum of the two finish times.
  BALANCED = 1,
};

struct NegotiationParams {
  AllocationParams alloc;
  double resend_interval = 1.0;  ///< s between re-sends of an unacknowledged message
  double quiet_time = 2.0;       ///< s of silence before unowned tasks are claimed
  /// Strategy of the epoch-0 prediction: DISTRIBUTED (Alg. 5.3) or DISTRIBUTED_V1.
  Strategy strategy = Strategy::DISTRIBUTED;
  /// Hand tasks to idle peers (4.3.3); only after start() (in the centralized strategy the
  /// master's lists stand).
  bool idle_handover = true;
  /// A task is handed over only if the idle peer's travel cost to it is at most this slave's
  /// (via the place it is working on) plus this slack (m of travel, ~ a scan's duration).
  double handover_slack = 4.0;
  /// Which handover rule (PROSPECT = thesis 4.3.3, BALANCED = ours, see the top comment).
  HandoverRule handover_rule = HandoverRule::BALANCED;
  /// BALANCED: also rebalance the Alg. 5.3 prediction at start() (needs idle_handover).
  bool rebalance_at_start = true;
  /// BALANCED: scan time per task in the finish-time estimates (s; the thesis' RoSi scan of
  /// Table 7.3 is 30 s). Speeds are the AllocSlave speeds of the team given to start().
  double scan_time = 30.0;
  /// BALANCED: a handover must lower the estimated latest finish by more than this (s).
  double handover_gain = 5.0;
};

class Negotiator {
 public:
  Negotiator(std::string self, NegotiationParams params);

  /// @brief Starts with a task list and the team as this slave sees it (it must include
  /// `self`); predicts the assignment of the tasks not yet reported done and reserves its own
  /// share (epoch 0). A later call (the master's updated list) replaces the list and the open
  /// claims; DONE reports are kept. Returns false with *error on invalid input (nothing is
  /// reserved).
  bool start(const std::vector<AllocTask>& tasks, const std::vector<AllocSlave>& team, double now,
             std::string* error = nullptr);
  /// @brief Centralized strategy (Alg. 5.2 computed by the master): like start(), but this
  /// slave's epoch-0 claims are `my_list` as given by the master instead of a prediction.
  /// The claims are still announced to the peers so that a down slave's open tasks can be
  /// taken over without the master.
  bool startWithList(const std::vector<AllocTask>& tasks, const std::vector<AllocSlave>& team,
                     const std::vector<uint32_t>& my_list, double now,
                     std::string* error = nullptr);
  /// @brief Handles a message addressed to this slave (others are ignored).
  void receive(const AllocationMessage& message, double now);
  /// @brief Outgoing messages due now: new ones, re-sends, acks; runs the quiet-time claims.
  std::vector<AllocationMessage> poll(double now);

  /// @brief This slave scanned `id`: reports DONE to every live peer.
  void markDone(uint32_t id, double now);
  /// @brief `peer` was declared down: its open tasks are reassigned among the live slaves
  /// (reassignOpenTasks) and this slave claims its share.
  void peerDown(const std::string& peer, double now);
  /// @brief `peer` is reachable again (a down report was wrong or it restarted): it counts
  /// as live again (its claims revive) and gets this slave's claims and DONE reports anew.
  void peerUp(const std::string& peer, double now);
  /// @brief 4.3.3 idle slave: if a live peer has no task left, this slave has the most open
  /// tasks of the team (ties: smallest name) and all its messages are acknowledged, hands
  /// the idle peer one of its open tasks other than `busy_with` (the one it is driving to or
  /// scanning), chosen by assignIdleSlave and worth it (handover_slack). At most one handover
  /// per call.
  /// BALANCED rule: the slave with the largest estimated remaining time gives (not the one
  /// with the most tasks) and may give several consecutive tasks of its route at once; the
  /// handovers of one decision and those of the early rebalancing in start() are reported
  /// one per call (the first of these calls returns them before anything new is decided), so
  /// a caller counting the returned handovers counts every task it handed over.
  std::optional<Handover> handOverToIdle(const std::optional<uint32_t>& busy_with, double now);
  /// @brief BALANCED estimate of a slave's remaining time (s): travel from `from` along the
  /// orderRoute of `ids` (`first`, if set, is done first) / speed + scan_time per task.
  double estimateTime(const Point2& from, const std::vector<uint32_t>& ids,
                      const std::optional<uint32_t>& first, double speed) const;
  /// @brief True while handovers are waiting to be reported by handOverToIdle.
  bool hasUnreportedHandovers() const { return !unreported_.empty(); }
  /// @brief This slave gives up `id` for good (it owns it, has not done it and could not
  /// reach or scan it after its retries): hands it to the live peer with the lowest travel
  /// cost from its last known position, skipping the peers in `exclude` (e.g. those that gave
  /// it back already), with a HANDOVER as handOverToIdle (4.3.3 handover used as a hand-back;
  /// the thesis has no rule for an unreachable place). nullopt: no live peer to take it.
  std::optional<Handover> handBack(uint32_t id, const std::set<std::string>& exclude, double now);
  /// @brief Updates this slave's own position (sent with its messages).
  void setPosition(const Point2& p) { self_position_ = p; }
  /// @brief Latest known position of a peer (e.g. from its actual-position messages).
  void setPeerPosition(const std::string& peer, const Point2& p) { positions_[peer] = p; }
  /// @brief Whether start() / startWithList() succeeded.
  bool started() const { return started_; }

  /// @brief Tasks this slave owns and has not done, in the order they were claimed.
  std::vector<uint32_t> openTasks() const;
  /// @brief Owner of a task (done-by for finished tasks), or nullopt when nobody owns it.
  std::optional<std::string> owner(uint32_t id) const;
  /// @brief Owner of every task ("" = nobody).
  std::map<uint32_t, std::string> ownership() const;
  bool isDone(uint32_t id) const;
  /// @brief True when every message this slave sent was acknowledged by every live peer.
  bool settled() const { return outbox_.empty(); }
  const std::string& self() const { return self_; }
  const std::vector<AllocTask>& tasks() const { return tasks_; }
  const std::set<std::string>& live() const { return live_; }

 private:
  struct Claim {
    uint32_t epoch;
    std::string slave;
    bool operator<(const Claim& o) const {
      return epoch != o.epoch ? epoch < o.epoch : slave < o.slave;
    }
  };
  struct Pending {
    AllocationMessage message;
    double last_sent;
  };

  bool begin(const std::vector<AllocTask>& tasks, const std::vector<AllocSlave>& team, double now,
             std::string* error);
  void claim(const std::vector<uint32_t>& ids, uint32_t epoch, double now);
  void broadcast(AllocationMessage::Type type, const std::vector<uint32_t>& ids, uint32_t epoch,
                 double now);
  void sendTo(const std::string& peer, AllocationMessage::Type type,
              const std::vector<uint32_t>& ids, uint32_t epoch, const std::string& assignee = "");
  bool peerIdle(const std::string& peer) const;
  const AllocTask* task(uint32_t id) const;
  uint32_t nextEpoch(const std::vector<uint32_t>& ids) const;
  std::vector<uint32_t> unowned() const;
  void claimUnowned(double now);
  std::vector<AllocSlave> liveTeam() const;
  std::vector<uint32_t> route(const Point2& from, const std::vector<uint32_t>& ids,
                              const std::optional<uint32_t>& first) const;
  double routeTime(const Point2& from, const std::vector<uint32_t>& route, double speed) const;
  double speedOf(const std::string& name) const;
  /// The travel cost callback (params_.alloc.cost, Euclidean when unset).
  TravelCost travelCost() const;
  void handOver(uint32_t id, const std::string& to);
  void rebalanceAtStart();
  /// *estimable = false when this slave's remaining route has no finite estimate (an
  /// unreachable place): handOverToIdle then applies the PROSPECT rule.
  std::optional<Handover> balancedHandover(const std::optional<uint32_t>& busy_with, double now,
                                           bool* estimable);

  std::string self_;
  NegotiationParams params_;
  Point2 self_position_;
  std::vector<AllocTask> tasks_;
  std::map<uint32_t, std::set<Claim>> claims_;
  std::map<uint32_t, uint32_t> floor_;  ///< claims below this epoch are void (HANDOVER)
  std::map<std::string, std::vector<uint32_t>> predicted_;  ///< epoch-0 lists of start()
  std::vector<Handover> my_handovers_;    ///< re-sent to a peer that comes back up
  std::vector<Handover> unreported_;      ///< made, not yet returned by handOverToIdle
  std::set<uint32_t> received_;           ///< tasks handed to this slave (not handed on)
  std::map<std::string, double> speeds_;  ///< m/s per team member (from start())
  bool handover_enabled_ = false;
  std::map<uint32_t, std::string> done_by_;
  std::vector<uint32_t> my_claim_order_;
  std::set<std::string> live_;
  std::set<std::string> team_;  ///< every member named at start (live or not)
  std::map<std::string, Point2> positions_;
  std::vector<Pending> outbox_;
  std::vector<AllocationMessage> acks_;
  uint64_t next_seq_ = 1;
  double last_heard_ = 0.0;
  double last_quiet_claim_ = -1e300;
  std::vector<uint32_t> last_unowned_;
  bool started_ = false;
};

}  // namespace allocation
}  // namespace coop_mapping
