#pragma once
// Frame synchronisation of the capture rig's streams by timestamp, as the paper does after
// recording everything into one bag: the RealSense master's stamps define the frames; every
// other stream contributes its nearest message within a tolerance.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hocap::capture {

struct StreamStamps {
  std::string name;                   // topic
  std::vector<std::int64_t> stamps_ns;  // header stamps in recording order
  std::int64_t tolerance_ns = 0;      // 0: the default (see synchronize)
};

// The first message whose stamp is earlier than the one before it, if any.
std::optional<std::size_t> firstBackwardStamp(const std::vector<std::int64_t>& stamps_ns);
// Median spacing of distinct stamps (0 when fewer than two).
std::int64_t medianPeriod(const std::vector<std::int64_t>& stamps_ns);

struct SyncedFrame {
  std::size_t master = 0;       // message index in the master stream
  std::vector<long> picks;      // per other stream: message index, or -1 when none is in tolerance
  bool complete() const;
};

struct StreamSummary {
  std::string name;
  std::size_t messages = 0;
  std::int64_t tolerance_ns = 0;
  double period_ms = 0;
  std::size_t matched = 0;          // kept frames with a message of this stream
  std::size_t missing = 0;          // kept frames without one (only when gaps are kept)
  std::size_t frames_without = 0;   // master frames without one, before any is dropped
  std::size_t reused = 0;           // extra uses of a message taken by more than one frame
  std::size_t repeated_stamps = 0;  // messages with the same stamp as the one before
  std::size_t unused = 0;           // messages no kept frame took
  double offset_mean_ms = 0;        // stamp minus master stamp, over matched frames
  double offset_max_abs_ms = 0;
};

struct SyncPlan {
  std::vector<SyncedFrame> frames;       // kept frames, in time order
  std::vector<StreamSummary> streams;    // [0] the master, then the others in input order
  std::size_t dropped = 0;               // master frames dropped for a missing stream
  double fps = 0;                        // from the master's median period
};

// Stamps must not go backwards (checked by the caller, which can name the topic). A master
// message repeating the previous stamp is skipped. The default tolerance is half the master's
// frame period for a stream at its rate, and 0.6 of its own period for a slower stream (the
// HoloLens), which then gives every frame its nearest image, counted as reused. keep_gaps: frames missing a stream are kept
// with -1 picks instead of dropped.
SyncPlan synchronize(const StreamStamps& master, const std::vector<StreamStamps>& others, bool keep_gaps);

// Recomputes the summary after the caller dropped frames itself (e.g. those the HoloLens pose
// stream cannot reach; the caller counts them in plan.dropped).
void summarize(SyncPlan& plan, const StreamStamps& master, const std::vector<StreamStamps>& others);

}  // namespace hocap::capture
