// Fair, latest-wins scheduling of render work across clients, with no threads or locks in it
// (the render service guards it with its mutex), so the policy can be unit-tested directly.
//
// - Each client key holds at most ONE pending job: submitting again replaces it (latest wins),
//   keeping the key's place in line, so a client sending 60 updates a second never gets more
//   than one render queued and never builds a backlog.
// - Keys are served first-come first-served; a key that was served goes to the back when it
//   submits again, which is round robin across everyone with pending work.
// - A key is "busy" from next() until finish(): its previous frame is still being encoded
//   from the render target, so it must not render again yet; busy keys are skipped, not lost.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <unordered_map>
#include <unordered_set>
#include <utility>

namespace sss::server {

template <class Job>
class FairScheduler {
 public:
  using Key = uint64_t;

  // Returns the job that was replaced, if any (the caller decides what superseded means).
  std::optional<Job> submit(Key key, Job job) {
    auto it = pending_.find(key);
    if (it != pending_.end()) {
      std::optional<Job> old(std::move(it->second));
      it->second = std::move(job);
      return old;
    }
    pending_.emplace(key, std::move(job));
    order_.push_back(key);
    return std::nullopt;
  }

  // The next runnable job in round-robin order; marks its key busy.
  std::optional<std::pair<Key, Job>> next() {
    for (auto it = order_.begin(); it != order_.end(); ++it) {
      const Key key = *it;
      if (busy_.count(key)) continue;
      order_.erase(it);
      auto node = pending_.extract(key);
      busy_.insert(key);
      return std::pair<Key, Job>{key, std::move(node.mapped())};
    }
    return std::nullopt;
  }

  void finish(Key key) { busy_.erase(key); }

  // Drops the key's pending job (client gone); returns it so it is destroyed outside locks.
  std::optional<Job> remove(Key key) {
    auto node = pending_.extract(key);
    if (node.empty()) return std::nullopt;
    for (auto it = order_.begin(); it != order_.end(); ++it)
      if (*it == key) {
        order_.erase(it);
        break;
      }
    return std::optional<Job>(std::move(node.mapped()));
  }

  bool hasRunnable() const {
    for (Key key : order_)
      if (!busy_.count(key)) return true;
    return false;
  }
  bool isBusy(Key key) const { return busy_.count(key) != 0; }
  bool hasPending(Key key) const { return pending_.count(key) != 0; }
  size_t pendingCount() const { return pending_.size(); }
  size_t busyCount() const { return busy_.size(); }
  bool idle() const { return pending_.empty() && busy_.empty(); }

 private:
  std::deque<Key> order_;
  std::unordered_map<Key, Job> pending_;
  std::unordered_set<Key> busy_;
};

}  // namespace sss::server
