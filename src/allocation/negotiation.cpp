// Reservation / acknowledgement layer of the distributed strategy (Alg. 5.3, 5.5.2 step 4).
#include "coop_mapping/allocation/negotiation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace coop_mapping {
namespace allocation {

Negotiator::Negotiator(std::string self, NegotiationParams params)
    : self_(std::move(self)), params_(std::move(params)) {}

bool Negotiator::begin(const std::vector<AllocTask>& tasks, const std::vector<AllocSlave>& team,
                       double now, std::string* error) {
  if (auto err = validateInstance(tasks, team)) {
    if (error) *error = *err;
    return false;
  }
  auto me =
      std::find_if(team.begin(), team.end(), [&](const AllocSlave& s) { return s.name == self_; });
  if (me == team.end()) {
    if (error) *error = "slave " + self_ + " is not in its own team list";
    return false;
  }
  // A new list from the master replaces the open claims (everyone re-predicts from the same
  // list); DONE reports stay. Before the first start, claims already heard from a faster peer
  // are kept: they name tasks of this list.
  if (started_) {
    for (auto it = claims_.begin(); it != claims_.end();)
      it = done_by_.count(it->first) ? std::next(it) : claims_.erase(it);
    for (auto it = floor_.begin(); it != floor_.end();)
      it = done_by_.count(it->first) ? std::next(it) : floor_.erase(it);
    my_claim_order_.clear();
    my_handovers_.clear();
    received_.clear();
  }
  predicted_.clear();
  handover_enabled_ = false;
  tasks_ = tasks;
  live_.clear();
  team_.clear();
  for (const auto& s : team) {
    live_.insert(s.name);
    team_.insert(s.name);
    positions_[s.name] = s.position;
    speeds_[s.name] = s.speed;
  }
  self_position_ = me->position;
  started_ = true;
  last_heard_ = now;
  last_unowned_.clear();
  return true;
}

bool Negotiator::start(const std::vector<AllocTask>& tasks, const std::vector<AllocSlave>& team,
                       double now, std::string* error) {
  if (!begin(tasks, team, now, error)) return false;
  // Epoch 0: the prediction every slave computes identically (Alg. 5.3 lines 1-40).
  const Strategy s = params_.strategy == Strategy::DISTRIBUTED_V1 ? Strategy::DISTRIBUTED_V1
                                                                  : Strategy::DISTRIBUTED;
  std::vector<AllocTask> open;  // tasks already reported done are not shared out again
  for (const auto& t : tasks_)
    if (!done_by_.count(t.id)) open.push_back(t);
  const Assignment a = allocate(s, open, team, params_.alloc);
  for (size_t i = 0; i < team.size(); ++i) {
    predicted_[team[i].name] = a.lists[i];
    if (team[i].name == self_) claim(a.lists[i], 0, now);
  }
  handover_enabled_ = params_.idle_handover;
  if (handover_enabled_ && params_.handover_rule == HandoverRule::BALANCED &&
      params_.rebalance_at_start)
    rebalanceAtStart();
  return true;
}

bool Negotiator::startWithList(const std::vector<AllocTask>& tasks,
                               const std::vector<AllocSlave>& team,
                               const std::vector<uint32_t>& my_list, double now,
                               std::string* error) {
  if (!begin(tasks, team, now, error)) return false;
  std::vector<uint32_t> mine;
  for (uint32_t id : my_list)
    if (std::any_of(tasks_.begin(), tasks_.end(), [&](const AllocTask& t) { return t.id == id; }))
      mine.push_back(id);
  claim(mine, 0, now);
  return true;
}

void Negotiator::claim(const std::vector<uint32_t>& ids, uint32_t epoch, double now) {
  if (ids.empty()) return;
  for (uint32_t id : ids) {
    claims_[id].insert(Claim{epoch, self_});
    if (std::find(my_claim_order_.begin(), my_claim_order_.end(), id) == my_claim_order_.end())
      my_claim_order_.push_back(id);
  }
  broadcast(AllocationMessage::Type::RESERVE, ids, epoch, now);
  last_heard_ = now;
}

void Negotiator::broadcast(AllocationMessage::Type type, const std::vector<uint32_t>& ids,
                           uint32_t epoch, double now) {
  for (const std::string& peer : live_)
    if (peer != self_) sendTo(peer, type, ids, epoch);
  (void)now;
}

void Negotiator::sendTo(const std::string& peer, AllocationMessage::Type type,
                        const std::vector<uint32_t>& ids, uint32_t epoch,
                        const std::string& assignee) {
  AllocationMessage m;
  m.type = type;
  m.from = self_;
  m.to = peer;
  m.seq = next_seq_++;
  m.epoch = epoch;
  m.position = self_position_;
  m.task_ids = ids;
  m.assignee = assignee;
  outbox_.push_back(Pending{m, -std::numeric_limits<double>::infinity()});
}

void Negotiator::peerUp(const std::string& peer, double now) {
  if (peer == self_ || !team_.count(peer) || live_.count(peer)) return;
  live_.insert(peer);
  // Messages to it were dropped while it was down: send this slave's state again.
  std::map<uint32_t, std::vector<uint32_t>> by_epoch;
  for (const auto& kv : claims_)
    for (const Claim& c : kv.second)
      if (c.slave == self_) by_epoch[c.epoch].push_back(kv.first);
  for (const auto& kv : by_epoch)
    sendTo(peer, AllocationMessage::Type::RESERVE, kv.second, kv.first);
  std::vector<uint32_t> done;
  for (const auto& kv : done_by_)
    if (kv.second == self_) done.push_back(kv.first);
  if (!done.empty()) sendTo(peer, AllocationMessage::Type::DONE, done, 0);
  for (const Handover& h : my_handovers_) {
    const auto f = floor_.find(h.task);
    sendTo(peer, AllocationMessage::Type::HANDOVER, {h.task}, f != floor_.end() ? f->second : 0,
           h.to);
  }
  last_heard_ = now;
}

void Negotiator::receive(const AllocationMessage& m, double now) {
  if (m.to != self_ || m.from == self_) return;
  if (m.type == AllocationMessage::Type::ACK) {
    outbox_.erase(std::remove_if(outbox_.begin(), outbox_.end(),
                                 [&](const Pending& p) {
                                   return p.message.to == m.from && p.message.seq == m.seq;
                                 }),
                  outbox_.end());
    return;
  }
  // RESERVE / DONE: idempotent, always acknowledged (the ack may have been the lost part).
  if (std::isfinite(m.position.x) && std::isfinite(m.position.y)) positions_[m.from] = m.position;
  for (uint32_t id : m.task_ids) {
    if (m.type == AllocationMessage::Type::RESERVE) {
      claims_[id].insert(Claim{m.epoch, m.from});
    } else if (m.type == AllocationMessage::Type::HANDOVER) {
      if (m.assignee.empty()) continue;
      uint32_t& f = floor_[id];
      f = std::max(f, m.epoch);
      claims_[id].insert(Claim{m.epoch, m.assignee});
      if (m.assignee == self_) received_.insert(id);
      if (m.assignee == self_ &&
          std::find(my_claim_order_.begin(), my_claim_order_.end(), id) == my_claim_order_.end())
        my_claim_order_.push_back(id);
    } else if (!done_by_.count(id)) {
      done_by_[id] = m.from;
    }
  }
  AllocationMessage ack;
  ack.type = AllocationMessage::Type::ACK;
  ack.from = self_;
  ack.to = m.from;
  ack.seq = m.seq;
  ack.position = self_position_;
  acks_.push_back(ack);
  last_heard_ = now;
}

std::vector<AllocationMessage> Negotiator::poll(double now) {
  if (started_ && settled() && now - last_heard_ >= params_.quiet_time &&
      now - last_quiet_claim_ >= params_.quiet_time)
    claimUnowned(now);
  std::vector<AllocationMessage> out;
  out.swap(acks_);
  for (Pending& p : outbox_) {
    if (now - p.last_sent >= params_.resend_interval) {
      p.last_sent = now;
      p.message.position = self_position_;
      out.push_back(p.message);
    }
  }
  return out;
}

void Negotiator::claimUnowned(double now) {
  const std::vector<uint32_t> u = unowned();
  if (u.empty()) {
    last_unowned_.clear();
    return;
  }
  last_quiet_claim_ = now;
  const uint32_t epoch = nextEpoch(u);
  if (u == last_unowned_) {
    // No progress over a whole quiet period (the views of the positions differ): the live
    // slave with the smallest name takes them all; names and the live set agree everywhere.
    if (!live_.empty() && *live_.begin() == self_) claim(u, epoch, now);
    last_unowned_.clear();
    return;
  }
  last_unowned_ = u;
  std::vector<AllocTask> open;
  for (const auto& t : tasks_)
    if (std::find(u.begin(), u.end(), t.id) != u.end()) open.push_back(t);
  const std::vector<AllocSlave> team = liveTeam();
  const Assignment a = reassignOpenTasks(open, team, params_.alloc);
  if (!a.ok()) return;
  for (size_t i = 0; i < team.size(); ++i)
    if (team[i].name == self_) claim(a.lists[i], epoch, now);
}

void Negotiator::markDone(uint32_t id, double now) {
  if (done_by_.count(id)) return;
  done_by_[id] = self_;
  broadcast(AllocationMessage::Type::DONE, {id}, 0, now);
}

void Negotiator::peerDown(const std::string& peer, double now) {
  if (peer == self_ || !live_.count(peer)) return;
  std::vector<uint32_t> open;
  for (const auto& t : tasks_) {
    const auto o = owner(t.id);
    if (o && *o == peer && !isDone(t.id)) open.push_back(t.id);
  }
  live_.erase(peer);
  outbox_.erase(std::remove_if(outbox_.begin(), outbox_.end(),
                               [&](const Pending& p) { return p.message.to == peer; }),
                outbox_.end());
  if (open.empty()) return;
  std::vector<AllocTask> open_tasks;
  for (const auto& t : tasks_)
    if (std::find(open.begin(), open.end(), t.id) != open.end()) open_tasks.push_back(t);
  const std::vector<AllocSlave> team = liveTeam();
  const Assignment a = reassignOpenTasks(open_tasks, team, params_.alloc);
  if (!a.ok()) return;
  const uint32_t epoch = nextEpoch(open);
  for (size_t i = 0; i < team.size(); ++i)
    if (team[i].name == self_) claim(a.lists[i], epoch, now);
}

const AllocTask* Negotiator::task(uint32_t id) const {
  for (const auto& t : tasks_)
    if (t.id == id) return &t;
  return nullptr;
}

bool Negotiator::peerIdle(const std::string& peer) const {
  // Idle: it owns no open task, and every task predicted for it at epoch 0 is done or owned
  // by someone (an unowned predicted task may be one whose RESERVE has not arrived yet).
  for (const auto& t : tasks_) {
    if (isDone(t.id)) continue;
    const auto o = owner(t.id);
    if (o && *o == peer) return false;
  }
  const auto p = predicted_.find(peer);
  if (p != predicted_.end())
    for (uint32_t id : p->second)
      if (!isDone(id) && !owner(id)) return false;
  return true;
}

std::optional<Handover> Negotiator::handOverToIdle(const std::optional<uint32_t>& busy_with,
                                                   double now) {
  if (!started_) return std::nullopt;
  if (!unreported_.empty()) {  // made earlier (rebalancing, a multi-task decision)
    const Handover h = unreported_.front();
    unreported_.erase(unreported_.begin());
    return h;
  }
  if (!handover_enabled_ || !settled()) return std::nullopt;
  if (params_.handover_rule == HandoverRule::BALANCED) {
    bool estimable = true;  // an unreachable place (infinite cost) leaves no finish estimate
    if (auto h = balancedHandover(busy_with, now, &estimable)) return h;
    if (estimable) return std::nullopt;
    // then the thesis' rule below decides
  }
  // Thesis 4.3.3 (PROSPECT). Open tasks per live slave; this slave must have the most (ties:
  // smallest name), so that one slave at a time gives work to an idle peer.
  std::map<std::string, size_t> load;
  for (const std::string& s : live_) load[s] = 0;
  for (const auto& t : tasks_) {
    if (isDone(t.id)) continue;
    const auto o = owner(t.id);
    if (o && load.count(*o)) ++load[*o];
  }
  for (const auto& kv : load)
    if (kv.second > load[self_] || (kv.second == load[self_] && kv.first < self_))
      return std::nullopt;
  std::vector<AllocTask> candidates;
  for (uint32_t id : openTasks())
    if (!busy_with || id != *busy_with)
      if (const AllocTask* t = task(id)) candidates.push_back(*t);
  if (candidates.empty()) return std::nullopt;
  const AllocTask* busy = busy_with ? task(*busy_with) : nullptr;
  const Point2 work_place = busy ? busy->place : self_position_;
  const TravelCost cost = travelCost();
  const double to_work = busy ? cost(self_position_, busy->place) : 0.0;
  for (const std::string& peer : live_) {
    if (peer == self_ || !positions_.count(peer) || !peerIdle(peer)) continue;
    AllocSlave idle;
    idle.name = peer;
    idle.position = positions_.at(peer);
    std::vector<AllocSlave> others;
    for (const AllocSlave& s : liveTeam())
      if (s.name != peer) others.push_back(s);
    const std::vector<Point2> targets =
        busy ? std::vector<Point2>{busy->place} : std::vector<Point2>{};
    const auto id = assignIdleSlave(idle, candidates, others, targets, params_.alloc);
    if (!id) continue;
    const AllocTask* t = task(*id);
    // Worth it only if the idle peer gets there about as soon as this slave would after its
    // current place (travel costs in metres; the slack stands for the scan there).
    if (!(cost(idle.position, t->place) <=
          to_work + cost(work_place, t->place) + params_.handover_slack))
      continue;
    handOver(*id, peer);
    last_heard_ = now;
    return Handover{*id, peer};
  }
  return std::nullopt;
}

void Negotiator::handOver(uint32_t id, const std::string& to) {
  // HANDOVER(task, assignee, e): claims below e are void everywhere, (e, assignee) owns it.
  const uint32_t epoch = nextEpoch({id});
  floor_[id] = epoch;
  claims_[id].insert(Claim{epoch, to});
  my_handovers_.push_back(Handover{id, to});
  for (const std::string& p : live_)
    if (p != self_) sendTo(p, AllocationMessage::Type::HANDOVER, {id}, epoch, to);
}

// ---------------------------------------------------------------- BALANCED rule (ours)
// Not in the thesis: Alg. 5.3 (and Alg. 5.2) split by task count (ThresholdTask), which on
// a ring sends one slave far away with as many tasks as the near ones. The estimates below
// turn the 4.3.3 handover into a makespan-aware one; the Alg. 5.3 prediction is untouched.

TravelCost Negotiator::travelCost() const {
  return params_.alloc.cost ? params_.alloc.cost : TravelCost(euclidean);
}

double Negotiator::speedOf(const std::string& name) const {
  const auto it = speeds_.find(name);
  return it != speeds_.end() && it->second > 0.0 && std::isfinite(it->second) ? it->second : 0.5;
}

std::vector<uint32_t> Negotiator::route(const Point2& from, const std::vector<uint32_t>& ids,
                                        const std::optional<uint32_t>& first) const {
  const TravelCost cost = travelCost();
  const AllocTask* f = first ? task(*first) : nullptr;
  if (!f || std::find(ids.begin(), ids.end(), *first) == ids.end())
    return orderRoute(from, tasks_, ids, cost);
  std::vector<uint32_t> rest;
  for (uint32_t id : ids)
    if (id != *first) rest.push_back(id);
  std::vector<uint32_t> out{*first};
  for (uint32_t id : orderRoute(f->place, tasks_, rest, cost)) out.push_back(id);
  return out;
}

double Negotiator::routeTime(const Point2& from, const std::vector<uint32_t>& r,
                             double speed) const {
  const TravelCost cost = travelCost();
  double travel = 0.0;
  Point2 at = from;
  for (uint32_t id : r) {
    const AllocTask* t = task(id);
    if (!t) continue;
    travel += cost(at, t->place);
    at = t->place;
  }
  return travel / speed + params_.scan_time * static_cast<double>(r.size());
}

double Negotiator::estimateTime(const Point2& from, const std::vector<uint32_t>& ids,
                                const std::optional<uint32_t>& first, double speed) const {
  if (ids.empty()) return 0.0;
  return routeTime(from, route(from, ids, first), speed > 0.0 ? speed : 0.5);
}

namespace {

/// Memoised travel cost between points (the callback may run a distance transform).
class CostMemo {
 public:
  explicit CostMemo(TravelCost c) : cost_(std::move(c)) {}
  double operator()(const Point2& a, const Point2& b) {
    const std::array<double, 4> k{a.x, a.y, b.x, b.y};
    auto it = memo_.find(k);
    if (it != memo_.end()) return it->second;
    const double v = cost_(a, b);
    memo_.emplace(k, v);
    return v;
  }

 private:
  TravelCost cost_;
  std::map<std::array<double, 4>, double> memo_;
};

}  // namespace

void Negotiator::rebalanceAtStart() {
  // Every slave runs this with the same inputs (task list, team positions and speeds, the
  // Alg. 5.3 prediction), so all compute the same moves; each hands over only the tasks it
  // owns by the prediction (views that differ only change who gets what, never make two
  // owners: the HANDOVER claims decide).
  CostMemo cost(travelCost());
  std::vector<std::string> names;
  std::map<std::string, Point2> pos;
  std::map<std::string, std::vector<uint32_t>> rt;
  std::map<std::string, double> T;
  std::map<uint32_t, std::string> original;
  size_t n_tasks = 0;
  for (const auto& kv : predicted_) {
    if (!live_.count(kv.first)) continue;
    names.push_back(kv.first);
    pos[kv.first] = kv.first == self_ ? self_position_ : positions_[kv.first];
    rt[kv.first] = route(pos[kv.first], kv.second, std::nullopt);
    T[kv.first] = routeTime(pos[kv.first], rt[kv.first], speedOf(kv.first));
    for (uint32_t id : kv.second) original[id] = kv.first;
    n_tasks += kv.second.size();
    if (!std::isfinite(T[kv.first])) return;  // unreachable places: leave the prediction
  }
  if (names.size() < 2) return;
  auto place = [&](uint32_t id) { return task(id)->place; };
  // A slave either gives or receives, never both, and keeps at least one task of its own:
  // no task travels twice and every slave still scans one of its predicted places.
  std::set<std::string> gave, got;
  for (size_t iter = 0; iter < 2 * n_tasks; ++iter) {
    std::string m = names.front();  // latest estimated finish (ties: smallest name)
    for (const auto& n : names)
      if (T[n] > T[m]) m = n;
    const std::vector<uint32_t>& rm = rt[m];
    if (rm.size() <= 1 || got.count(m)) break;
    const double vm = speedOf(m);
    double best = std::numeric_limits<double>::infinity();
    size_t best_i = 0;
    std::string best_r;
    for (size_t i = 0; i < rm.size(); ++i) {
      const Point2 prev = i == 0 ? pos[m] : place(rm[i - 1]);
      const Point2 x = place(rm[i]);
      double saved = cost(prev, x);
      if (i + 1 < rm.size()) saved += cost(x, place(rm[i + 1])) - cost(prev, place(rm[i + 1]));
      const double tm = T[m] - saved / vm - params_.scan_time;
      for (const auto& r : names) {
        if (r == m || gave.count(r)) continue;
        const std::vector<uint32_t>& rr = rt[r];
        double ins = std::numeric_limits<double>::infinity();  // cheapest insertion
        for (size_t k = 0; k <= rr.size(); ++k) {
          const Point2 a = k == 0 ? pos[r] : place(rr[k - 1]);
          double d = cost(a, x);
          if (k < rr.size()) d += cost(x, place(rr[k])) - cost(a, place(rr[k]));
          ins = std::min(ins, d);
        }
        const double tr = T[r] + ins / speedOf(r) + params_.scan_time;
        const double v = std::max(tm, tr);
        if (v < best) {
          best = v;
          best_i = i;
          best_r = r;
        }
      }
    }
    if (!(best < T[m] - params_.handover_gain)) break;
    // Apply with fresh routes; keep it only if the real estimates agree that it gains.
    const uint32_t id = rm[best_i];
    std::vector<uint32_t> lm = rm, lr = rt[best_r];
    lm.erase(lm.begin() + static_cast<long>(best_i));
    lr.push_back(id);
    std::vector<uint32_t> nm = route(pos[m], lm, std::nullopt);
    std::vector<uint32_t> nr = route(pos[best_r], lr, std::nullopt);
    const double tm = routeTime(pos[m], nm, vm), tr = routeTime(pos[best_r], nr, speedOf(best_r));
    if (!(std::max(tm, tr) < T[m] - params_.handover_gain)) break;
    rt[m] = nm;
    rt[best_r] = nr;
    T[m] = tm;
    T[best_r] = tr;
    gave.insert(m);
    got.insert(best_r);
  }
  for (const auto& kv : rt)
    for (uint32_t id : kv.second)
      if (original[id] == self_ && kv.first != self_) {
        handOver(id, kv.first);
        unreported_.push_back(Handover{id, kv.first});
      }
}

std::optional<Handover> Negotiator::balancedHandover(const std::optional<uint32_t>& busy_with,
                                                     double now, bool* estimable) {
  std::vector<std::string> idle;
  for (const std::string& peer : live_)
    if (peer != self_ && positions_.count(peer) && peerIdle(peer)) idle.push_back(peer);
  if (idle.empty()) return std::nullopt;
  const std::vector<uint32_t> open = openTasks();
  if (open.empty()) return std::nullopt;
  const bool busy = busy_with && std::find(open.begin(), open.end(), *busy_with) != open.end();
  const std::vector<uint32_t> r = route(self_position_, open, busy ? busy_with : std::nullopt);
  // A task handed to this slave is not handed on (no task travels twice).
  auto givable = [&](size_t k) { return !received_.count(r[k]); };
  const double v_self = speedOf(self_);
  const double t_self = routeTime(self_position_, r, v_self);
  if (!std::isfinite(t_self)) {
    *estimable = false;
    return std::nullopt;
  }
  // Only the slave with the largest estimated remaining time gives (ties: smallest name).
  std::map<std::string, std::vector<uint32_t>> others;
  for (const auto& t : tasks_) {
    if (isDone(t.id)) continue;
    const auto o = owner(t.id);
    if (o && *o != self_ && live_.count(*o)) others[*o].push_back(t.id);
  }
  for (const auto& kv : others) {
    const auto p = positions_.find(kv.first);
    if (p == positions_.end()) continue;
    const double t = estimateTime(p->second, kv.second, std::nullopt, speedOf(kv.first));
    if (t > t_self || (t == t_self && kv.first < self_)) return std::nullopt;
  }
  // The contiguous part [i, j] of the remaining route (never the task it works on; without
  // one it keeps at least one task) that minimises max(own finish, idle peer's finish).
  CostMemo cost(travelCost());
  const size_t n = r.size();
  std::vector<Point2> pl(n);
  for (size_t k = 0; k < n; ++k) pl[k] = task(r[k])->place;
  std::vector<double> leg(n);  // leg[k]: travel to r[k] from the previous stop
  for (size_t k = 0; k < n; ++k) leg[k] = cost(k == 0 ? self_position_ : pl[k - 1], pl[k]);
  double best = std::numeric_limits<double>::infinity();
  size_t bi = 0, bj = 0;
  std::string bq;
  for (size_t i = busy ? 1 : 0; i < n; ++i) {
    double internal = 0.0;
    for (size_t j = i; j < n; ++j) {
      if (!givable(j)) break;
      if (j > i) internal += leg[j];
      if (!busy && i == 0 && j + 1 == n) break;  // keeps at least one task
      const Point2 prev = i == 0 ? self_position_ : pl[i - 1];
      double removed = leg[i] + internal;
      if (j + 1 < n) removed += leg[j + 1] - cost(prev, pl[j + 1]);
      const double k = static_cast<double>(j - i + 1);
      const double own = t_self - removed / v_self - k * params_.scan_time;
      for (const std::string& q : idle) {
        const Point2& at = positions_.at(q);
        const double reach = std::min(cost(at, pl[i]), cost(at, pl[j]));
        const double theirs = (reach + internal) / speedOf(q) + k * params_.scan_time;
        const double v = std::max(own, theirs);
        if (v < best) {
          best = v;
          bi = i;
          bj = j;
          bq = q;
        }
      }
    }
  }
  if (!(best < t_self - params_.handover_gain)) return std::nullopt;
  for (size_t k = bi; k <= bj; ++k) {
    handOver(r[k], bq);
    unreported_.push_back(Handover{r[k], bq});
  }
  last_heard_ = now;
  const Handover h = unreported_.front();
  unreported_.erase(unreported_.begin());
  return h;
}

std::optional<Handover> Negotiator::handBack(uint32_t id, const std::set<std::string>& exclude,
                                             double now) {
  if (!started_ || isDone(id) || !task(id)) return std::nullopt;
  const auto o = owner(id);
  if (!o || *o != self_) return std::nullopt;
  const TravelCost cost = travelCost();
  const Point2 place = task(id)->place;
  std::optional<std::string> best;
  double best_cost = 0.0;
  for (const std::string& peer : live_) {  // ordered: ties go to the smallest name
    if (peer == self_ || exclude.count(peer)) continue;
    const auto pos = positions_.find(peer);
    const double c = pos != positions_.end() ? cost(pos->second, place) : 1e9;
    if (!best || c < best_cost) {
      best = peer;
      best_cost = c;
    }
  }
  if (!best) return std::nullopt;
  const uint32_t epoch = nextEpoch({id});
  floor_[id] = epoch;
  claims_[id].insert(Claim{epoch, *best});
  my_handovers_.push_back(Handover{id, *best});
  for (const std::string& p : live_)
    if (p != self_) sendTo(p, AllocationMessage::Type::HANDOVER, {id}, epoch, *best);
  last_heard_ = now;
  return Handover{id, *best};
}

uint32_t Negotiator::nextEpoch(const std::vector<uint32_t>& ids) const {
  uint32_t e = 0;
  for (uint32_t id : ids) {
    auto it = claims_.find(id);
    if (it == claims_.end()) continue;
    for (const Claim& c : it->second) e = std::max(e, c.epoch);
  }
  return e + 1;
}

std::optional<std::string> Negotiator::owner(uint32_t id) const {
  auto d = done_by_.find(id);
  if (d != done_by_.end()) return d->second;
  auto it = claims_.find(id);
  if (it == claims_.end()) return std::nullopt;
  const auto f = floor_.find(id);
  const uint32_t floor = f != floor_.end() ? f->second : 0;
  for (const Claim& c : it->second)  // ordered by (epoch, name)
    if (c.epoch >= floor && live_.count(c.slave)) return c.slave;
  return std::nullopt;
}

bool Negotiator::isDone(uint32_t id) const { return done_by_.count(id) > 0; }

std::vector<uint32_t> Negotiator::openTasks() const {
  std::vector<uint32_t> out;
  for (uint32_t id : my_claim_order_) {
    if (isDone(id)) continue;
    if (std::none_of(tasks_.begin(), tasks_.end(), [&](const AllocTask& t) { return t.id == id; }))
      continue;
    const auto o = owner(id);
    if (o && *o == self_) out.push_back(id);
  }
  return out;
}

std::map<uint32_t, std::string> Negotiator::ownership() const {
  std::map<uint32_t, std::string> out;
  for (const auto& t : tasks_) out[t.id] = owner(t.id).value_or("");
  return out;
}

std::vector<uint32_t> Negotiator::unowned() const {
  std::vector<uint32_t> out;
  for (const auto& t : tasks_)
    if (!owner(t.id)) out.push_back(t.id);
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<AllocSlave> Negotiator::liveTeam() const {
  std::vector<AllocSlave> team;
  for (const std::string& name : live_) {
    AllocSlave s;
    s.name = name;
    if (name == self_) {
      s.position = self_position_;
    } else {
      auto it = positions_.find(name);
      if (it != positions_.end()) s.position = it->second;
    }
    team.push_back(s);
  }
  return team;
}

}  // namespace allocation
}  // namespace coop_mapping
