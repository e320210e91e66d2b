// When a chunked policy decides, and which chunk each frame executes (receding horizon, receding_horizon.h).
// A decision is due every execute_steps frames. Two ways to make it:
//   inline  the frame that makes it due waits for the network (deterministic: the evaluator, the rollout
//           tool, tests);
//   worker  the frame hands the observation to a worker thread and goes on executing the current chunk past
//           execute_steps, so no frame waits for the network and pose extraction overlaps the decision. The
//           new chunk replaces the old one at the first frame after it is ready, entered at the step for the
//           frames that passed since its observation (its first steps are already in the past). A frame waits
//           only when the current chunk has no step left: before the first chunk, or when a decision took
//           longer than horizon - execute_steps frames.
// The decision function runs on the worker thread only (never two at once), so a policy need not be
// thread-safe as long as nothing else calls it meanwhile.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "diffusion_facilitator/core/policy/facilitator_policy.h"
#include "diffusion_facilitator/core/policy/receding_horizon.h"

namespace diffusion_facilitator {

enum class DecisionThread { kInline, kWorker };

// "inline" | "worker"; throws ConfigError naming `what` otherwise.
DecisionThread parseDecisionThread(const std::string& name, const std::string& what);
std::string decisionThreadName(DecisionThread thread);

// One frame of execution.
struct ScheduledStep {
  PolicyPrediction remaining;  // the rest of the chunk executed now, re-based to now (row 0: this frame's step)
  bool decided = false;        // a new chunk was entered at this frame
  int lag_frames = 0;          // for a new chunk: frames between its observation and now (0 inline)
  double decision_ms = 0.0;    // for a new chunk: how long its decision took
  bool waited = false;         // this frame waited for a decision (no step of a chunk was left)
};

class ChunkScheduler {
 public:
  using Decide = std::function<PolicyPrediction(const PolicyObservation&)>;

  // Throws ConfigError unless execute_steps >= 1. The worker thread (if any) starts here.
  ChunkScheduler(Decide decide, int execute_steps, DecisionThread thread);
  // Waits for a decision in flight, then stops the worker.
  ~ChunkScheduler();
  ChunkScheduler(const ChunkScheduler&) = delete;
  ChunkScheduler& operator=(const ChunkScheduler&) = delete;

  // One frame. `observe` makes the observation from the frames so far; it is called (on this thread) only at
  // frames where a decision is due. What the decision throws is rethrown at the frame that collects it; the
  // chunk being executed stays, and the next frame asks again.
  ScheduledStep step(const std::function<PolicyObservation()>& observe);
  // Drops the chunk; a decision in flight is discarded when it completes.
  void reset();

  DecisionThread thread() const { return thread_; }

 private:
  struct Result {
    std::uint64_t generation = 0;
    std::int64_t frame = 0;  // the frame whose observation it was decided from
    double ms = 0.0;
    std::optional<PolicyPrediction> chunk;
    std::exception_ptr error;
  };
  struct Job {
    std::uint64_t generation = 0;
    std::int64_t frame = 0;
    PolicyObservation observation;
  };

  Result run(Job job);
  void submit(PolicyObservation observation);
  // Takes the finished decision of this generation, if any; waits for it when `wait`. Stale ones are dropped.
  std::optional<Result> collect(bool wait);
  void enter(Result result, ScheduledStep& out);
  void workerLoop();

  Decide decide_;
  DecisionThread thread_;
  RecedingHorizon horizon_;
  std::int64_t frame_ = 0;  // frames stepped since the last reset
  bool in_flight_ = false;  // a decision of this generation is queued or running (this thread's view)

  std::mutex mutex_;  // guards the fields below, shared with the worker
  std::condition_variable wake_;
  std::optional<Job> job_;
  std::optional<Result> result_;
  std::uint64_t generation_ = 0;
  bool stop_ = false;
  std::thread worker_;  // last: started after, and joined before, everything above
};

}  // namespace diffusion_facilitator
