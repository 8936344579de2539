#include "capture/stream_sync.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace hocap::capture {

bool SyncedFrame::complete() const {
  return std::all_of(picks.begin(), picks.end(), [](long p) { return p >= 0; });
}

std::optional<std::size_t> firstBackwardStamp(const std::vector<std::int64_t>& s) {
  for (std::size_t i = 1; i < s.size(); ++i)
    if (s[i] < s[i - 1]) return i;
  return std::nullopt;
}

std::int64_t medianPeriod(const std::vector<std::int64_t>& s) {
  std::vector<std::int64_t> d;
  for (std::size_t i = 1; i < s.size(); ++i)
    if (s[i] > s[i - 1]) d.push_back(s[i] - s[i - 1]);
  if (d.empty()) return 0;
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

namespace {

// Nearest message to `t` among sorted stamps; the first of equal stamps wins.
long nearest(const std::vector<std::int64_t>& s, std::int64_t t, std::int64_t tolerance) {
  if (s.empty()) return -1;
  const auto it = std::lower_bound(s.begin(), s.end(), t);
  long best = -1;
  std::int64_t bestDist = 0;
  auto consider = [&](std::vector<std::int64_t>::const_iterator c) {
    if (c == s.end()) return;
    c = std::lower_bound(s.begin(), c, *c);  // first of a run of equal stamps
    const std::int64_t dist = std::llabs(*c - t);
    if (best < 0 || dist < bestDist) best = static_cast<long>(c - s.begin()), bestDist = dist;
  };
  consider(it);
  if (it != s.begin()) consider(std::prev(it));
  return best >= 0 && bestDist <= tolerance ? best : -1;
}

std::int64_t toleranceOf(const StreamStamps& stream, std::int64_t masterPeriod) {
  if (stream.tolerance_ns > 0) return stream.tolerance_ns;
  const std::int64_t own = medianPeriod(stream.stamps_ns);
  // A stream at the master's rate: half a frame. A slower one: a frame between two of its
  // messages is up to half its period from both, plus their jitter, so 0.6 of its period.
  if (own <= masterPeriod + masterPeriod / 10) return masterPeriod / 2;
  return own * 6 / 10;
}

std::size_t repeatedStamps(const std::vector<std::int64_t>& s) {
  std::size_t n = 0;
  for (std::size_t i = 1; i < s.size(); ++i) n += s[i] == s[i - 1];
  return n;
}

}  // namespace

void summarize(SyncPlan& plan, const StreamStamps& master, const std::vector<StreamStamps>& others) {
  const std::int64_t masterPeriod = medianPeriod(master.stamps_ns);
  std::vector<std::size_t> without(others.size(), 0);
  for (std::size_t k = 0; k < plan.streams.size() && k < others.size() + 1; ++k)
    if (k > 0) without[k - 1] = plan.streams[k].frames_without;
  plan.streams.clear();
  StreamSummary m;
  m.name = master.name;
  m.messages = master.stamps_ns.size();
  m.period_ms = static_cast<double>(masterPeriod) * 1e-6;
  m.matched = plan.frames.size();
  m.repeated_stamps = repeatedStamps(master.stamps_ns);
  m.unused = m.messages - plan.frames.size();
  plan.streams.push_back(m);
  for (std::size_t k = 0; k < others.size(); ++k) {
    const auto& o = others[k];
    StreamSummary s;
    s.name = o.name;
    s.messages = o.stamps_ns.size();
    s.tolerance_ns = toleranceOf(o, masterPeriod);
    s.period_ms = static_cast<double>(medianPeriod(o.stamps_ns)) * 1e-6;
    s.repeated_stamps = repeatedStamps(o.stamps_ns);
    s.frames_without = without[k];
    std::vector<int> uses(o.stamps_ns.size(), 0);
    double sum = 0;
    for (const auto& f : plan.frames) {
      const long p = f.picks[k];
      if (p < 0) {
        ++s.missing;
        continue;
      }
      ++s.matched;
      ++uses[static_cast<std::size_t>(p)];
      const double off = static_cast<double>(o.stamps_ns[static_cast<std::size_t>(p)] - master.stamps_ns[f.master]) * 1e-6;
      sum += off;
      s.offset_max_abs_ms = std::max(s.offset_max_abs_ms, std::abs(off));
    }
    for (int u : uses) {
      if (u == 0) ++s.unused;
      if (u > 1) s.reused += static_cast<std::size_t>(u - 1);
    }
    s.offset_mean_ms = s.matched ? sum / static_cast<double>(s.matched) : 0;
    plan.streams.push_back(s);
  }
}

SyncPlan synchronize(const StreamStamps& master, const std::vector<StreamStamps>& others, bool keep_gaps) {
  SyncPlan plan;
  const std::int64_t masterPeriod = medianPeriod(master.stamps_ns);
  plan.fps = masterPeriod > 0 ? 1e9 / static_cast<double>(masterPeriod) : 0;
  std::vector<std::int64_t> tolerance;
  for (const auto& o : others) tolerance.push_back(toleranceOf(o, masterPeriod));
  std::vector<std::size_t> without(others.size(), 0);
  for (std::size_t i = 0; i < master.stamps_ns.size(); ++i) {
    if (i > 0 && master.stamps_ns[i] == master.stamps_ns[i - 1]) continue;  // a repeated frame
    SyncedFrame f;
    f.master = i;
    for (std::size_t k = 0; k < others.size(); ++k) {
      f.picks.push_back(nearest(others[k].stamps_ns, master.stamps_ns[i], tolerance[k]));
      if (f.picks.back() < 0) ++without[k];
    }
    if (keep_gaps || f.complete())
      plan.frames.push_back(std::move(f));
    else
      ++plan.dropped;
  }
  plan.streams.resize(others.size() + 1);
  for (std::size_t k = 0; k < others.size(); ++k) plan.streams[k + 1].frames_without = without[k];
  summarize(plan, master, others);
  return plan;
}

}  // namespace hocap::capture
