#include "daemon/server/stream_hub.hpp"

#include <chrono>
#include <cmath>
#include <vector>

#include "common/clock.hpp"
#include "daemon/server/tick_grid.hpp"
#include "protocol/field_frame.hpp"

namespace windlog::daemon::server {

using Clock = std::chrono::steady_clock;

GroupKey group_key(const protocol::Subscription& sub) {
  GroupKey k;
  k.grid = sub.grid;
  k.rate_hz = sub.rate_hz;
  k.height_m = sub.height_m;
  k.components = static_cast<std::uint8_t>((sub.u ? protocol::kComponentU : 0) |
                                           (sub.v ? protocol::kComponentV : 0));
  k.encoding = sub.encoding;
  return k;
}

struct StreamHub::Group {
  Group(boost::asio::io_context& io, GroupKey k) : key(k), timer(io) {}
  GroupKey key;
  boost::asio::steady_timer timer;
  std::vector<const Subscriber*> members;
  std::uint64_t seq = 0;
  Clock::time_point start;       // wall time of seq 0
  std::uint64_t first_tick = 0;  // grid index of seq 0 (tick_grid.hpp)
};

StreamHub::StreamHub(boost::asio::io_context& io, FrameSource& source) : io_(io), source_(source) {}

StreamHub::~StreamHub() {
  stop();
}

void StreamHub::stop() {
  stopped_ = true;
  for (auto& [key, group] : groups_) group->timer.cancel();
  groups_.clear();
  clients_.clear();
}

void StreamHub::add_client(const std::shared_ptr<Subscriber>& who) {
  if (stopped_) return;
  auto& c = clients_[who.get()];
  c.who = who;
}

void StreamHub::remove_client(const Subscriber* who) {
  const auto it = clients_.find(who);
  if (it == clients_.end()) return;
  leave_group(who, it->second);
  clients_.erase(it);
}

void StreamHub::leave_group(const Subscriber* who, Client& client) {
  Group* g = client.group;
  if (!g) return;
  client.group = nullptr;
  std::erase(g->members, who);
  if (g->members.empty()) {
    // Destroying the group cancels its timer; the pending handler sees operation_aborted and
    // never touches the group (tick() is reached only through a lookup by key).
    const GroupKey key = g->key;
    groups_.erase(key);
  }
}

void StreamHub::subscribe(const std::shared_ptr<Subscriber>& who,
                          const protocol::Subscription& sub) {
  if (stopped_) return;
  add_client(who);
  Client& c = clients_[who.get()];
  c.samples = sub.samples;
  c.fits = sub.fits;
  const GroupKey key = group_key(sub);
  if (c.group && c.group->key == key) return;
  leave_group(who.get(), c);
  auto& slot = groups_[key];
  if (!slot) {
    slot = std::make_unique<Group>(io_, key);
    // Seq 0 is the next instant of the common grid, less than a period away.
    const double now_s = source_.field_time_s();
    slot->first_tick = first_tick_index(now_s, key.rate_hz);
    const std::chrono::duration<double> wait(tick_time_s(slot->first_tick, key.rate_hz) - now_s);
    slot->start = Clock::now() + std::chrono::duration_cast<Clock::duration>(wait);
    schedule(*slot);
  }
  slot->members.push_back(who.get());
  c.group = slot.get();
}

void StreamHub::unsubscribe(const Subscriber* who) {
  const auto it = clients_.find(who);
  if (it == clients_.end()) return;
  leave_group(who, it->second);
  it->second.samples = it->second.fits = false;
}

std::size_t StreamHub::subscriber_count() const {
  std::size_t n = 0;
  for (const auto& [key, g] : groups_) n += g->members.size();
  return n;
}

void StreamHub::schedule(Group& group) {
  const auto period = std::chrono::duration<double>(1.0 / group.key.rate_hz);
  const auto due = group.start + std::chrono::duration_cast<Clock::duration>(
                                     period * static_cast<double>(group.seq));
  group.timer.expires_at(due);
  const GroupKey key = group.key;
  group.timer.async_wait([this, key](const boost::system::error_code& ec) {
    if (ec) return;  // cancelled: the group is gone
    const auto it = groups_.find(key);
    if (it != groups_.end()) tick(*it->second);
  });
}

void StreamHub::tick(Group& group) {
  const double period_s = 1.0 / group.key.rate_hz;
  // A loop that fell behind by more than one period does not burst: late ticks are skipped,
  // so every frame still carries its nominal field time.
  const double behind_s = elapsed_s(group.start) - period_s * group.seq;
  if (behind_s > period_s) {
    const auto skip = static_cast<std::uint64_t>(std::floor(behind_s / period_s));
    group.seq += skip;
    counters_.ticks_skipped += skip;
  }
  const double t_s = tick_time_s(group.first_tick + group.seq, group.key.rate_hz);
  if (SharedFrame frame = source_.render(group.key, group.seq, t_s)) {
    ++counters_.frames_rendered;
    // Snapshot: delivering may not re-enter the hub, but a dead member is pruned afterwards.
    std::vector<const Subscriber*> dead;
    for (const Subscriber* m : group.members) {
      const auto it = clients_.find(m);
      auto who = it == clients_.end() ? nullptr : it->second.who.lock();
      if (!who) {
        dead.push_back(m);
        continue;
      }
      who->deliver_frame(frame);
      ++counters_.frames_delivered;
    }
    for (const Subscriber* m : dead) {
      std::erase(group.members, m);
      clients_.erase(m);
    }
  }
  ++group.seq;
  if (group.members.empty()) {
    const GroupKey key = group.key;
    groups_.erase(key);
    return;
  }
  schedule(group);
}

void StreamHub::publish_event(const std::string& json) {
  const auto text = std::make_shared<const std::string>(json);
  for (auto& [ptr, c] : clients_) {
    if (auto who = c.who.lock()) who->deliver_text(text);
  }
}

void StreamHub::publish_channel(Channel channel, const std::string& json) {
  SharedText text;
  for (auto& [ptr, c] : clients_) {
    if ((channel == Channel::kSamples && !c.samples) || (channel == Channel::kFits && !c.fits)) {
      continue;
    }
    if (auto who = c.who.lock()) {
      if (!text) text = std::make_shared<const std::string>(json);
      who->deliver_text(text);
    }
  }
}

}  // namespace windlog::daemon::server
